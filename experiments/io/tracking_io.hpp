// Result files of closed-loop runs: time series (CSV) and metrics (JSON).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "solvers/tracking.hpp"

namespace pkmlab {

// The columns of a closed-loop time series of a machine with the task space `space` and nq
// actuated joints, in order:
//   t (s);
//   xd_<c>, then x_<c>: the desired and the true pose, each coordinate c as files give it
//     (m; R^3 x SO(3): x, y, z, then roll, pitch, yaw in deg);
//   e_<v>, then edot_<v>: e = x_d (-) x and e_dot for each coordinate v of the velocity (SI: m,
//     m/s; R^3 x SO(3): x, y, z, then rx, ry, rz, the rotation about the world's axes, rad, rad/s);
//   f1..f<nq>: the actuator forces (N, or N m on a revolute joint).
// For the translational machines (R^3): t, xd_x..z, x_x..z, e_x..z, edot_x..z, f1..f3.
std::vector<std::string> tracking_csv_header(const TaskSpace& space, int nq);

// The run's samples under tracking_csv_header(space, nq), atomically; for a machine, its space
// and joints.
void write_timeseries_csv(const std::string& path, const SimulationResult& r,
                          const TaskSpace& space, int nq);
inline void write_timeseries_csv(const std::string& path, const SimulationResult& r,
                                 const Machine& machine) {
  write_timeseries_csv(path, r, machine.task_space(), machine.nq());
}

// {"status": "ok" | "failed", "failure": {...} | null, "settled": bool, "t_s": s | null,
//  "e_max_mm", "e_tol_mm", "edot_max_mm_s", "edot_tol_mm_s", "peak_force_N", "solver": {...}}.
// No wall-clock time: the same inputs give the same bytes.
nlohmann::json outcome_json(const TrackingOutcome& o);
// A controller's parameters into a run's record: "parameters" {name: value} and
// "parameter_units" {name: unit} for those whose unit it declares (neither key without any).
void add_controller_parameters(nlohmann::json& j, const Controller& c);

// The Table-2 metrics in report units: {"settled", "t_s" (s or null), "e_max_mm", "e_tol_mm",
// "edot_max_mm_s", "edot_tol_mm_s", "e_max_run_mm" (max |e| over the whole run)}, all of the
// translations; with rotations also "rotation": {"e_max_mrad", "e_tol_mrad", "edot_max_mrad_s",
// "edot_tol_mrad_s", "e_max_run_mrad"}.
nlohmann::json table2_json(const Table2Metrics& m);
// 1e3 x a metric (m to mm), nullopt without metrics.
std::optional<double> metric_mm(const std::optional<Table2Metrics>& m,
                                double Table2Metrics::*field);

// The Table-2 metrics as six CSV cells,
// "t_s,e_max_mm,e_tol_mm,edot_max_mm_s,edot_tol_mm_s,e_max_run_mm" (shortest round-trip text;
// t_s empty when not settled), all six empty without metrics.
std::string table2_csv_cells(const std::optional<Table2Metrics>& m);
// The rotations' metrics as five CSV cells (mrad, mrad/s; all empty without them), for a machine
// with orientation; kRotationCsvColumns names them.
inline constexpr const char* kRotationCsvColumns =
    "e_max_mrad,e_tol_mrad,edot_max_mrad_s,edot_tol_mrad_s,e_max_run_mrad";
std::string rotation_csv_cells(const std::optional<Table2Metrics>& m);
// The cells "status,failure" of a run's row: "ok," or "failed,<kind: message>" (CSV-quoted), so
// that a failed run's empty metrics are not read as a run that did not settle.
std::string run_status_csv_cells(const TrackingOutcome& o);

// The stability verdict (analysis/stability.hpp): {"verdict", "reason", "window_s": [a, b],
// "amplitude_mm", "amplitude_first_third_mm", "threshold_mm", "frequency_hz" (a limit cycle's,
// else null), "command_amplitude", "command_level", "command_ratio", "saturated_in_window_s"}.
nlohmann::json stability_json(const StabilityVerdict& v);
// Its four CSV cells, "verdict,osc_frequency_hz,osc_amplitude_mm,osc_command_percent" (the
// frequency empty unless a limit cycle; the error's oscillation amplitude and the commands'
// oscillation in percent of their level empty for a run that failed). kStabilityCsvColumns names
// them.
inline constexpr const char* kStabilityCsvColumns =
    "verdict,osc_frequency_hz,osc_amplitude_mm,osc_command_percent";
std::string stability_csv_cells(const StabilityVerdict& v, bool run_ok);

// The sampled-data margin computed before the run (solvers/sampled_margin.hpp): {"predicted":
// "stable" | "unstable", "spectral_radius", "frequency_hz", "damping_ratio", "t_s", "dimension",
// "note"}, or null when none was computed (continuous control).
nlohmann::json margin_json(const SampledMargin& m);
// Its two CSV cells, "margin_radius,margin_frequency_hz" (empty when none was computed).
inline constexpr const char* kMarginCsvColumns = "margin_radius,margin_frequency_hz";
std::string margin_csv_cells(const SampledMargin& m);
// A run's margin (its "margin" object) as a table cell: "0.9740", "**1.0590** (80.3 Hz)" when
// predicted unstable, "-" without one.
std::string margin_cell(const nlohmann::json& run);

// A run's verdict (its "stability" object, as outcome_json writes it) as a table cell:
// "stable", "**limit cycle** 95.1 Hz", "**diverged**", "undetermined"; "-" without one.
std::string verdict_cell(const nlohmann::json& run);
// Whether the run's verdict is a limit cycle or a divergence.
bool unstable(const nlohmann::json& run);

// Largest |f_i| over the run's samples (N).
double peak_force(const SimulationResult& r);

}  // namespace pkmlab
