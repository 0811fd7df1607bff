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

// The Table-2 metrics in report units: {"settled", "t_s" (s or null), "e_max_mm", "e_tol_mm",
// "edot_max_mm_s", "edot_tol_mm_s"}.
nlohmann::json table2_json(const Table2Metrics& m);
// 1e3 x a metric (m to mm), nullopt without metrics.
std::optional<double> metric_mm(const std::optional<Table2Metrics>& m,
                                double Table2Metrics::*field);

// The Table-2 metrics as five CSV cells, "t_s,e_max_mm,e_tol_mm,edot_max_mm_s,edot_tol_mm_s"
// (shortest round-trip text; t_s empty when not settled), all five empty without metrics.
std::string table2_csv_cells(const std::optional<Table2Metrics>& m);

// Largest |f_i| over the run's samples (N).
double peak_force(const SimulationResult& r);

}  // namespace pkmlab
