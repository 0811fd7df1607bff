#include "experiments/studies/table2.hpp"

#include <fmt/core.h>

#include <filesystem>
#include <sstream>

#include "experiments/io/tracking_io.hpp"
#include "experiments/studies/table2_paper.hpp"

namespace pkmlab {

Table2Study::Table2Study(const TomlTable& root, const SimulationConfig& cfg) : scenario_(cfg) {
  const TomlTable t2 = root.sub("table2");
  const std::vector<std::string> rows = t2.string_set(
      "rows", std::vector<std::string>{"idc", "ridc1", "ridc2", "pbrc", "ridc_bounds", "pd"});
  const std::vector<double> factors =
      read_uncertainty_factors(t2, "uncertainty_factors", std::vector<double>{0.8, 1.2});
  for (const std::string& key : rows)
    if (!is_file_name(key)) throw t2.error("rows", "'" + key + "' " + kFileNameRule);
  add_rows(root, rows, factors);
}

Table2Study::Table2Study(const TomlTable& root, const SimulationConfig& cfg,
                         const std::vector<std::string>& rows, const std::vector<double>& factors)
    : scenario_(cfg) {
  add_rows(root, rows, factors);
}

void Table2Study::add_rows(const TomlTable& root, const std::vector<std::string>& rows,
                           const std::vector<double>& factors) {
  const TomlTable ctrls = root.sub("controllers");
  for (const std::string& key : rows) {
    const TomlTable sec = ctrls.sub(key);
    if (!sec.present()) throw ConfigError::missing(root.file(), "controllers." + key);
    const std::string label = sec.string("label", key);
    const ControllerSpec spec = read_controller(sec);
    for (double f : factors) jobs_.push_back({key, label, f, scenario_.controller(sec, spec, f)});
  }
}

int Table2Study::run(const std::string& out_dir, const RunInfo& info,
                     std::vector<TrackingOutcome>* outcomes,
                     const ConvergenceLimits* convergence) const {
  namespace fs = std::filesystem;
  const Plant& plant = scenario_.plant();
  const fs::path dir(out_dir);
  ClosedLoopSimulator sim;
  std::ostringstream csv;
  const bool saturation = plant_saturates(plant);
  const bool sampled = scenario_.options().mode == ControlMode::Sampled;
  const bool rotations = plant.machine().task_space().has_orientation();
  csv << "controller,uncertainty_factor,status,failure,t_s,e_max_mm,e_tol_mm,edot_max_mm_s,edot_"
         "tol_mm_s,"
         "e_max_run_mm,"
      << (rotations ? std::string(kRotationCsvColumns) + "," : std::string())
      << kStabilityCsvColumns << (saturation ? ",saturated_s" : "")
      << (sampled ? std::string(",") + kMarginCsvColumns : std::string()) << '\n';
  nlohmann::json all = nlohmann::json::array();
  std::vector<ConvergenceRow> checked;
  int failures = 0;
  for (const Job& job : jobs_) {
    const TrackingOutcome o = scenario_.track(sim, *job.controller);
    std::optional<ConvergenceResult> conv;
    if (convergence) {
      const TrackingOutcome tight = scenario_.track(sim, plant, *job.controller,
                                                    tightened(scenario_.options(), *convergence));
      conv = compare_convergence(o, tight, scenario_.options().output_rate_hz, *convergence);
      checked.push_back({job.label, format_double(job.factor),
                         nlohmann::json{{"uncertainty_factor", job.factor}}, *conv});
    }
    const std::string stem = job.key + "_" + format_double(job.factor);
    // (The other name's file of an earlier run goes at the commit: the set's file list.)
    const fs::path ts = dir / "timeseries" / (stem + (o.ok() ? ".csv" : ".failed.csv"));
    write_timeseries_csv(ts.string(), o.run, plant.machine());
    nlohmann::json j = outcome_json(o);
    j["controller"] = job.label;
    j["key"] = job.key;
    j["uncertainty_factor"] = job.factor;
    j["plant"] = plant.name();
    add_controller_parameters(j, *job.controller);
    if (conv) j["convergence"] = convergence_json(*conv);
    write_json_atomic((dir / "metrics" / (stem + ".json")).string(), j);
    all.push_back(j);
    if (outcomes) outcomes->push_back(o);
    csv << csv_field(job.label) << ',' << format_double(job.factor) << ','
        << run_status_csv_cells(o) << ',' << table2_csv_cells(o.ok() ? o.metrics : std::nullopt)
        << ',';
    if (rotations) csv << rotation_csv_cells(o.ok() ? o.metrics : std::nullopt) << ',';
    csv << stability_csv_cells(o.stability, o.run.ok);
    if (saturation) csv << ',' << (o.ok() ? format_double(o.saturated_s) : std::string());
    if (sampled) csv << ',' << margin_csv_cells(o.margin);
    csv << '\n';
    if (o.ok()) {
      const Table2Metrics& m = *o.metrics;
      fmt::print(
          "{:8s} x{:<4} t_s {:>11}  e_max {:8.4f} mm  e_tol {:8.4f} mm  edot_max {:8.4f} "
          "mm/s  edot_tol {:8.4f} mm/s  {}  ({:.1f} ms)\n",
          job.label, job.factor, m.t_s ? fmt::format("{:.3f} s", *m.t_s) : "not settled",
          1e3 * m.e_max, 1e3 * m.e_tol, 1e3 * m.edot_max, 1e3 * m.edot_tol,
          o.stability.verdict == Verdict::LimitCycle
              ? fmt::format("LIMIT CYCLE {:.1f} Hz", o.stability.frequency_hz)
              : verdict_name(o.stability.verdict),
          1e3 * o.run.stats.wall_time_s);
      if (m.rotation)
        fmt::print(
            "         rotations: e_max {:8.4f} mrad  e_tol {:8.4f} mrad  edot_max {:8.4f} "
            "mrad/s  edot_tol {:8.4f} mrad/s\n",
            1e3 * m.rotation->e_max, 1e3 * m.rotation->e_tol, 1e3 * m.rotation->edot_max,
            1e3 * m.rotation->edot_tol);
      if (conv) fmt::print("           convergence: {}\n", conv->summary);
    } else {
      ++failures;
      fmt::print(stderr, "{} x{}: FAILED ({}): {}\n", job.label, job.factor, o.failure_kind(),
                 o.failure_message());
    }
  }
  write_text_atomic((dir / "table2.csv").string(), csv.str());
  write_json_atomic((dir / "table2.json").string(), all);
  const bool beside_paper = plant.machine().type() == "prc3";
  write_text_atomic((dir / "table2.md").string(), table2_markdown(all, plant.name(), beside_paper));
  if (convergence) {
    write_json_atomic((dir / "convergence.json").string(), convergence_rows_json(checked));
    write_text_atomic((dir / "convergence.md").string(),
                      convergence_markdown(checked, "factor", scenario_.options(), *convergence));
  }
  nlohmann::json extra = {{"plant", plant.name()}, {"failed_runs", failures}};
  if (beside_paper) extra["paper"] = paper_reference_json();
  write_run_info(dir.string(), info, extra);
  return failures;
}

}  // namespace pkmlab
