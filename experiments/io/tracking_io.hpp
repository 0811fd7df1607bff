// Result files of closed-loop runs: time series (CSV) and metrics (JSON).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "solvers/tracking.hpp"

namespace pkmlab {

// t, xd_x..z, x_x..z, e_x..z, edot_x..z, f1..f3 (SI units), atomically.
void write_timeseries_csv(const std::string& path, const SimulationResult& r);

// {"status": "ok" | "failed", "failure": {...} | null, "settled": bool, "t_s": s | null,
//  "e_max_mm", "e_tol_mm", "edot_max_mm_s", "edot_tol_mm_s", "peak_force_N", "solver": {...}}.
// No wall-clock time: the same inputs give the same bytes.
nlohmann::json outcome_json(const TrackingOutcome& o);
// A controller's parameters into a run's record: "parameters" {name: value} and
// "parameter_units" {name: unit} for those whose unit it declares (neither key without any).
void add_controller_parameters(nlohmann::json& j, const Controller& c);

// The Table-2 metrics in report units: {"settled", "t_s" (s or null), "e_max_mm", "e_tol_mm",
// "edot_max_mm_s", "edot_tol_mm_s", "e_max_run_mm" (max |e| over the whole run)}.
nlohmann::json table2_json(const Table2Metrics& m);
// 1e3 x a metric (m to mm), nullopt without metrics.
std::optional<double> metric_mm(const std::optional<Table2Metrics>& m,
                                double Table2Metrics::*field);

// The Table-2 metrics as six CSV cells,
// "t_s,e_max_mm,e_tol_mm,edot_max_mm_s,edot_tol_mm_s,e_max_run_mm" (shortest round-trip text;
// t_s empty when not settled), all six empty without metrics.
std::string table2_csv_cells(const std::optional<Table2Metrics>& m);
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
