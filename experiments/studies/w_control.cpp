// PBRC's metrics against its model's w (Fig. 15) and the w minimising them by NLopt.
#include "experiments/studies/w_control.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/trajectory.hpp"
#include "experiments/config/optimisation.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/tracking_io.hpp"
#include "experiments/plots/validation.hpp"
#include "experiments/scenario.hpp"
#include "experiments/studies/gains.hpp"
#include "experiments/studies/stopwatch.hpp"
#include "solvers/tracking.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

std::string run_w_control_study(const TomlTable& root, const std::string& config_file,
                                const std::string& results, const std::string& command_line) {
  const auto t_start = std::chrono::steady_clock::now();
  const SimulationConfig cfg = read_simulation_config(root);
  const double factor = read_uncertainty_factor(root);
  const TomlTable sec = root.sub("controller");
  if (!sec.present()) throw ConfigError::missing(root.file(), "controller");
  const TomlTable f15 = root.sub("fig15");
  const int points = static_cast<int>(f15.integer_in("points", 2, 1001, 21));
  const std::vector<double> compare =
      read_uncertainty_factors(f15, "compare_factors", std::vector<double>{});
  const TomlTable os = root.sub("optimise");
  const std::uint64_t seed = read_seed(os, 2009);
  const double lower = os.number_in("lower", 0.0, 1.0, 0.0);
  const double upper = os.number_in("upper", 0.0, 1.0, 1.0);
  if (!(lower < upper))
    throw os.error("upper", fmt::format("the box [{}, {}] for w is empty", lower, upper));
  const std::string metric =
      os.choice("metric", {"e_max", "e_tol", "edot_max", "edot_tol"}, "e_max");
  const std::vector<OptStage> stages = read_global_local(
      os, make_stage("GN_DIRECT_L", 30), make_stage("LN_COBYLA", 30, 1e-4, 0.02), false);

  const Scenario scenario(cfg);
  const double paper_w = scenario.machine()->parameters()["model.mass_factor_w"];
  const ControllerSpec spec = read_controller(sec);
  auto controller_at = [&](double w, double f) {
    ControllerContext c = scenario.context(f);
    c.model = c.model->with_parameter("model.mass_factor_w", w);
    return build_controller(sec, spec, c);
  };
  (void)controller_at(paper_w, factor);  // refuses a bad section before anything runs
  root.finish();

  ClosedLoopSimulator sim;
  auto track = [&](double w, double f) {
    auto c = controller_at(w, f);
    TrackingOutcome o = scenario.track(sim, *c);
    if (!o.ok())
      throw Error(
          fmt::format("closed loop at the controller's w = {} (masses x {}) failed ({}): {}", w, f,
                      o.failure_kind(), o.failure_message()));
    return *o.metrics;
  };

  // Fig. 15: the sweep.
  const auto t_sweep = std::chrono::steady_clock::now();
  std::vector<double> ws, e_max, e_tol;
  std::vector<Table2Metrics> sweep;
  for (int j = 0; j < points; ++j) {
    const double w = static_cast<double>(j) / (points - 1);
    sweep.push_back(track(w, factor));
    ws.push_back(w);
    e_max.push_back(1e3 * sweep.back().e_max);
    e_tol.push_back(1e3 * sweep.back().e_tol);
  }
  std::vector<Fig15Curves> curves = {{factor, ws, e_max, e_tol}};
  for (double f : compare) {
    Fig15Curves c{f, ws, {}, {}};
    for (double w : ws) {
      const Table2Metrics m = track(w, f);
      c.e_max_mm.push_back(1e3 * m.e_max);
      c.e_tol_mm.push_back(1e3 * m.e_tol);
    }
    curves.push_back(std::move(c));
  }
  const double sweep_s = seconds_since(t_sweep);

  // NLopt: the w that minimises the metric (mm).
  std::vector<Table2Metrics> evals;
  OptProblem p;
  p.parameters = {{"w", lower, upper}};
  p.evaluate = [&](const std::vector<double>& x) {
    evals.push_back(track(x[0], factor));
    return OptValues{1e3 * metric_value(evals.back(), metric), {}};
  };
  const auto t_opt = std::chrono::steady_clock::now();
  const OptResult r = optimise(p, stages, seed);
  const double opt_s = seconds_since(t_opt);
  const Table2Metrics& best = evals[r.best_index - 1];
  const Table2Metrics at_paper = track(paper_w, factor);

  // Files.
  const fs::path res(results);
  const fs::path dir = res / "optimisation" / "w_control";
  {
    AtomicFile file((dir / "fig15.csv").string());
    CsvWriter csv(file);
    std::vector<std::string> h = {"w",        "t_s",           "e_max_mm",
                                  "e_tol_mm", "edot_max_mm_s", "edot_tol_mm_s"};
    for (std::size_t c = 1; c < curves.size(); ++c) {
      h.push_back(fmt::format("e_max_mm_factor_{}", format_double(curves[c].factor)));
      h.push_back(fmt::format("e_tol_mm_factor_{}", format_double(curves[c].factor)));
    }
    csv.header(h);
    for (std::size_t j = 0; j < ws.size(); ++j) {
      const Table2Report m = to_report_units(sweep[j]);
      std::vector<std::optional<double>> row = {ws[j],      m.t_s_s,         m.e_max_mm,
                                                m.e_tol_mm, m.edot_max_mm_s, m.edot_tol_mm_s};
      for (std::size_t c = 1; c < curves.size(); ++c) {
        row.push_back(curves[c].e_max_mm[j]);
        row.push_back(curves[c].e_tol_mm[j]);
      }
      csv.row(row);
    }
    file.commit();
  }
  std::vector<HistoryColumn> extra = {{"t_s", {}}, {"e_max_mm", {}}, {"e_tol_mm", {}}};
  for (const Table2Metrics& m : evals) {
    extra[0].values.push_back(m.t_s);
    extra[1].values.push_back(1e3 * m.e_max);
    extra[2].values.push_back(1e3 * m.e_tol);
  }
  write_history_csv((dir / "history.csv").string(), p, r, extra);
  RunInfo info = run_info(command_line, config_file, root, seed);
  nlohmann::json j = optimisation_json(p, stages, r);
  j["run"] = provenance_json(info);
  j["w"] = r.x[0];
  j["objective_definition"] = fmt::format("{} of PBRC (mm) over t >= t_s, Table 2", metric);
  j["controller"] = sec.string("type");
  j["uncertainty_factor"] = factor;
  j["plant"] = scenario.plant().name();
  j["table2_at_w"] = table2_json(best);
  j["paper_w"] = {{"w", paper_w}, {"table2", table2_json(at_paper)}};
  const auto [mn, mx] = std::minmax_element(e_max.begin(), e_max.end());
  const auto [tn, tx] = std::minmax_element(e_tol.begin(), e_tol.end());
  j["fig15"] = {{"points", points},
                {"csv", (fs::path("optimisation") / "w_control" / "fig15.csv").string()},
                {"e_max_mm_range", {*mn, *mx}},
                {"e_tol_mm_range", {*tn, *tx}},
                {"max_e_tol_minus_e_max_mm", [&] {
                   double d = 0;
                   for (std::size_t k = 0; k < e_max.size(); ++k)
                     d = std::max(d, e_tol[k] - e_max[k]);
                   return d;
                 }()}};
  nlohmann::json cmp = nlohmann::json::array();
  for (std::size_t c = 1; c < curves.size(); ++c) {
    const auto [a, b] = std::minmax_element(curves[c].e_max_mm.begin(), curves[c].e_max_mm.end());
    const std::size_t k = static_cast<std::size_t>(a - curves[c].e_max_mm.begin());
    cmp.push_back({{"uncertainty_factor", curves[c].factor},
                   {"e_max_mm_range", {*a, *b}},
                   {"grid_w_of_smallest_e_max", ws[k]}});
  }
  j["fig15"]["compare_factors"] = cmp;
  j["history"] = (fs::path("optimisation") / "w_control" / "history.csv").string();
  write_json_atomic((res / "optimisation" / "w_control.json").string(), j);
  write_run_info(dir.string(), info,
                 {{"outputs", {(res / "optimisation" / "w_control.json").string(), dir.string()}}});
  plot_fig15(curves, r.x[0], 1e3 * best.e_max, (res / "figures" / "fig15").string());
  plot_convergence({{"PBRC " + metric, &r}}, "PBRC's " + metric + " (mm)",
                   "NLopt convergence: the controller's w minimising PBRC's " + metric,
                   (res / "figures" / "convergence_w_control").string());
  std::string out = fmt::format(
      "Fig. 15: {} points, e_max in [{:.4f}, {:.4f}] mm, e_tol in [{:.4f}, {:.4f}] mm ({:.2f} s)\n"
      "w* = {:.6f}: {} = {:.5f} mm (paper's w = {}: {:.5f} mm); {} + {} evaluations ({}), "
      "{:.2f} s\n",
      points, *mn, *mx, *tn, *tx, sweep_s, r.x[0], metric, r.objective, paper_w,
      1e3 * metric_value(at_paper, metric), r.stages.front().evaluations,
      r.stages.size() > 1 ? r.stages[1].evaluations : 0, algorithms_text(stages), opt_s);
  out += fmt::format(
      "wrote {}, {}/ (fig15.csv, history.csv, run.json), figures fig15, "
      "convergence_w_control ({:.2f} s in all)\n",
      (res / "optimisation" / "w_control.json").string(), dir.string(), seconds_since(t_start));
  return out;
}

}  // namespace pkmlab
