// Whether a study's numbers are converged in the integrator's tolerance (`--convergence`): each
// closed loop is run again with rtol and atol ten times tighter, and every Table-2 metric's
// change is set against its limit (docs/MODEL.md section 7.7): e_max and e_tol within 1 um,
// edot_max and edot_tol within 1 % or 0.01 mm/s (the larger), t_s within one output sample (and
// settled at both tolerances or at neither). A loop that is not a stable one (a limit cycle,
// diverged, undetermined) or whose metrics move by more is reported as not converged, with the
// spread its metrics show across the two tolerances, instead of as a converged number.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solvers/tracking.hpp"

namespace pkmlab {

struct ConvergenceLimits {
  double e_m = 1e-6;             // e_max, e_tol (m)
  double edot_fraction = 0.01;   // edot_max, edot_tol: of the value at the configured tolerance
  double edot_floor_m_s = 1e-5;  // ... or this (m/s), the larger
  double t_s_samples = 1.0;      // output samples
  double tighten = 10.0;         // rtol and atol divided by this for the second run
};

struct MetricChange {
  std::string name, unit;                              // as in table2.json (e_max_mm, mm)
  double value = 0, tight = 0, change = 0, limit = 0;  // in `unit`
  bool within = true;
};

struct ConvergenceResult {
  bool converged = false;
  // "converged"; or why not: "limit_cycle", "diverged", "undetermined" (the verdict at either
  // tolerance), "failed" (a run failed at either tolerance), "metrics_moved" (a stable loop whose
  // metrics moved by more than their limits, e.g. chattering at the encoder's resolution).
  std::string status;
  std::vector<MetricChange> changes;
  std::string summary;  // one line: the largest changes against their limits
};

// The options of the tighter run.
SimulationOptions tightened(const SimulationOptions& options, const ConvergenceLimits& limits);
// Compares the outcome at the configured tolerance with the one at the tighter tolerance.
ConvergenceResult compare_convergence(const TrackingOutcome& base, const TrackingOutcome& tight,
                                      double output_rate_hz, const ConvergenceLimits& limits);
nlohmann::json convergence_json(const ConvergenceResult& r);

// A study's checked loops: convergence.json (one object per loop) and convergence.md (a table of
// every metric's change against its limit, the loops that are not converged named with the
// spread of their metrics, and the largest change over the loops stable at both tolerances).
struct ConvergenceRow {
  std::string label;  // the controller's
  std::string which;  // the loop's case: an uncertainty factor, a trial
  nlohmann::json id;  // merged into the loop's object in convergence.json
  ConvergenceResult result;
};
nlohmann::json convergence_rows_json(const std::vector<ConvergenceRow>& rows);
// `which` names the column of ConvergenceRow::which ("factor", "trial").
std::string convergence_markdown(const std::vector<ConvergenceRow>& rows, const std::string& which,
                                 const SimulationOptions& options, const ConvergenceLimits& limits);

}  // namespace pkmlab
