// A tracking experiment as Table 2 measures it: the run from the desired state at t = 0, the
// loop's forced response (the same loop started forced_lead_s before t = 0), and the metrics.
#pragma once

#include <optional>
#include <string>

#include "core/metrics.hpp"
#include "solvers/closed_loop.hpp"

namespace pkmlab {

struct TrackingOutcome {
  SimulationResult run;
  std::optional<SimulationResult> forced;
  std::optional<Table2Metrics> metrics;  // absent when the run or the forced response failed
  bool ok() const { return run.ok && forced && forced->ok && metrics.has_value(); }
  // The first failure's kind and message ("" when ok).
  std::string failure_kind() const;
  std::string failure_message() const;
};

ErrorSeries error_series(const SimulationResult& r);

// With forced_lead_s <= 0 no forced response is run and no metrics are computed.
TrackingOutcome run_tracking(ClosedLoopSimulator& sim, const Plant& plant, Controller& controller,
                             const Trajectory& trajectory, const SimulationOptions& options,
                             double forced_lead_s, const MetricsOptions& metrics = {});

}  // namespace pkmlab
