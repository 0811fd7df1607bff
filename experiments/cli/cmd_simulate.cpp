// pkmlab simulate: one closed loop from a configuration; time series (CSV) and metrics (JSON).
#include <fmt/core.h>

#include <filesystem>

#include "experiments/cli/commands.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/io/tracking_io.hpp"
#include "experiments/scenario.hpp"

namespace pkmlab {

int run_simulate(const SimulateOptions& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  SimulationConfig cfg = read_simulation_config(root);
  if (opt.plant) set_plant(cfg, *opt.plant, "--plant");
  double factor = read_uncertainty_factor(root);
  if (opt.factor) {
    factor = check_uncertainty_factor(*opt.factor, "--factor");
  }
  const Scenario scenario(cfg);
  const TomlTable sec = root.sub("controller");
  if (!sec.present()) throw ConfigError::missing(root.file(), "controller");
  const auto controller = scenario.controller(sec, factor);
  root.finish();
  const Plant& plant = scenario.plant();

  const std::string out_dir = default_output(
      opt.out_dir, machine_type_of(root),
      (std::filesystem::path("simulate") / std::filesystem::path(opt.config).stem()).string());
  OutputSession session(out_dir, "simulate", command_line);
  ClosedLoopSimulator sim;
  const TrackingOutcome o = scenario.track(sim, *controller);
  namespace fs = std::filesystem;
  // A failed run's partial time series is written under another name, never as a success.
  const std::string ts =
      (fs::path(out_dir) / (o.ok() ? "timeseries.csv" : "timeseries.failed.csv")).string();
  std::error_code ec;
  fs::remove(fs::path(out_dir) / (o.ok() ? "timeseries.failed.csv" : "timeseries.csv"), ec);
  write_timeseries_csv(ts, o.run, plant.machine());
  nlohmann::json j = outcome_json(o);
  j["controller"] = controller->name();
  j["uncertainty_factor"] = factor;
  j["plant"] = plant.name();
  add_controller_parameters(j, *controller);
  write_json_atomic((fs::path(out_dir) / "metrics.json").string(), j);
  RunInfo info = run_info(command_line, opt.config, root, std::nullopt);
  write_run_info(out_dir, info, {{"uncertainty_factor", factor}, {"plant", plant.name()}});
  session.commit();
  if (!o.ok()) {
    fmt::print(stderr, "pkmlab: closed loop failed ({}): {}\n  partial output: {}\n",
               o.failure_kind(), o.failure_message(), ts);
    return kExitClosedLoopFailed;
  }
  const Table2Metrics& m = *o.metrics;
  fmt::print(
      "{} on the {} plant, masses x {}: t_s = {}, e_max = {:.4f} mm, e_tol = {:.4f} mm, "
      "edot_max = {:.4f} mm/s, edot_tol = {:.4f} mm/s ({} steps, {} RHS, {:.2f} ms)\n",
      controller->name(), plant.name(), factor,
      m.t_s ? fmt::format("{:.3f} s", *m.t_s) : "not settled", 1e3 * m.e_max, 1e3 * m.e_tol,
      1e3 * m.edot_max, 1e3 * m.edot_tol, o.run.stats.steps, o.run.stats.rhs_evals,
      1e3 * o.run.stats.wall_time_s);
  if (m.rotation)
    fmt::print(
        "  rotation: e_max = {:.4f} mrad, e_tol = {:.4f} mrad, edot_max = {:.4f} mrad/s, "
        "edot_tol = {:.4f} mrad/s\n",
        1e3 * m.rotation->e_max, 1e3 * m.rotation->e_tol, 1e3 * m.rotation->edot_max,
        1e3 * m.rotation->edot_tol);
  fmt::print("wrote {}/ (timeseries.csv, metrics.json, run.json)\n", out_dir);
  return 0;
}

}  // namespace pkmlab
