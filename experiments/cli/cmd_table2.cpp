// pkmlab table2: the rows of the paper's Table 2 (plus the PD baseline) for every uncertainty
// factor; table2.csv, table2.md (ours beside the paper's), the time series and metrics of each run.
#include <fmt/core.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "experiments/cli/commands.hpp"
#include "experiments/io/files.hpp"
#include "experiments/scenario.hpp"
#include "experiments/studies/table2_paper.hpp"
#include "experiments/io/tracking_io.hpp"

namespace pkmlab {

namespace {

std::string cell(const std::optional<double>& v) { return v ? format_double(*v) : ""; }

}  // namespace

int run_table2(const Table2Options& opt, const std::string& command_line) {
  namespace fs = std::filesystem;
  const TomlTable root = TomlTable::load(opt.config);
  SimulationConfig cfg = read_simulation_config(root);
  if (opt.plant) set_plant(cfg, *opt.plant, "--plant");
  const TomlTable t2 = root.sub("table2");
  const std::vector<std::string> rows = t2.string_list(
      "rows", std::vector<std::string>{"idc", "ridc1", "ridc2", "pbrc", "ridc_bounds", "pd"});
  const std::vector<double> factors =
      t2.number_list("uncertainty_factors", std::vector<double>{0.8, 1.2});
  for (double f : factors)
    if (!(f > 0.0) || f > 100.0)
      throw t2.error("uncertainty_factors", fmt::format("factor {} must lie in (0, 100]", f));
  const Scenario scenario(cfg);
  const Plant& plant = scenario.plant();
  const TomlTable ctrls = root.sub("controllers");

  // Build every controller first: a bad section is refused before anything runs or is written.
  struct Job {
    std::string key, label;
    double factor;
    std::unique_ptr<Controller> controller;
  };
  std::vector<Job> jobs;
  for (const std::string& key : rows) {
    const TomlTable sec = ctrls.sub(key);
    if (!sec.present()) throw ConfigError::missing(root.file(), "controllers." + key);
    const std::string label = sec.string("label", key);
    const ControllerSpec spec = read_controller(sec);
    for (double f : factors) jobs.push_back({key, label, f, scenario.controller(sec, spec, f)});
  }
  root.finish();

  const fs::path dir(opt.out_dir);
  ClosedLoopSimulator sim;
  std::ostringstream csv;
  csv << "controller,uncertainty_factor,t_s,e_max_mm,e_tol_mm,edot_max_mm_s,edot_tol_mm_s\n";
  nlohmann::json all = nlohmann::json::array();
  int failures = 0;
  std::map<std::pair<std::string, double>, nlohmann::json> by_row;
  for (Job& job : jobs) {
    const TrackingOutcome o = scenario.track(sim, *job.controller);
    const std::string stem = job.key + "_" + format_double(job.factor);
    const fs::path ts = dir / "timeseries" / (stem + (o.ok() ? ".csv" : ".failed.csv"));
    std::error_code ec;
    fs::remove(dir / "timeseries" / (stem + (o.ok() ? ".failed.csv" : ".csv")), ec);
    write_timeseries_csv(ts.string(), o.run);
    nlohmann::json j = outcome_json(o);
    j["controller"] = job.label;
    j["key"] = job.key;
    j["uncertainty_factor"] = job.factor;
    j["plant"] = plant.name();
    for (const auto& [name, value] : job.controller->parameters()) j["parameters"][name] = value;
    write_json_atomic((dir / "metrics" / (stem + ".json")).string(), j);
    all.push_back(j);
    if (o.ok()) {
      const Table2Metrics& m = *o.metrics;
      csv << job.label << ',' << format_double(job.factor) << ',' << cell(m.t_s) << ','
          << format_double(1e3 * m.e_max) << ',' << format_double(1e3 * m.e_tol) << ','
          << format_double(1e3 * m.edot_max) << ',' << format_double(1e3 * m.edot_tol) << '\n';
      fmt::print(
          "{:8s} x{:<4} t_s {:>11}  e_max {:8.4f} mm  e_tol {:8.4f} mm  edot_max {:8.4f} "
          "mm/s  edot_tol {:8.4f} mm/s  ({:.1f} ms)\n",
          job.label, job.factor, m.t_s ? fmt::format("{:.3f} s", *m.t_s) : "not settled",
          1e3 * m.e_max, 1e3 * m.e_tol, 1e3 * m.edot_max, 1e3 * m.edot_tol,
          1e3 * o.run.stats.wall_time_s);
    } else {
      ++failures;
      csv << job.label << ',' << format_double(job.factor) << ",,,,,\n";
      fmt::print(stderr, "{} x{}: FAILED ({}): {}\n", job.label, job.factor, o.failure_kind(),
                 o.failure_message());
    }
  }
  write_text_atomic((dir / "table2.csv").string(), csv.str());
  write_json_atomic((dir / "table2.json").string(), all);
  write_text_atomic((dir / "table2.md").string(), table2_markdown(all, plant.name()));
  RunInfo info{command_line, opt.config, std::string(root.source_text()), std::nullopt};
  write_run_info(dir.string(), info, {{"plant", plant.name()}, {"failed_runs", failures}});
  fmt::print("wrote {}/table2.csv, table2.md, table2.json, timeseries/, metrics/\n", dir.string());
  if (failures > 0) {
    fmt::print(stderr, "pkmlab: {} of {} closed loops failed (marked failed in the outputs)\n",
               failures, jobs.size());
    return 3;
  }
  return 0;
}

}  // namespace pkmlab
