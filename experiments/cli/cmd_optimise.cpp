// pkmlab optimise-w-control (Fig. 15 and the w minimising PBRC's e_max) and
// pkmlab optimise-gains --controller NAME (a controller's gains under the machine's limits).
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/trajectory.hpp"
#include "experiments/cli/commands.hpp"
#include "experiments/studies/gains.hpp"
#include "experiments/io/files.hpp"
#include "experiments/config/optimisation.hpp"
#include "experiments/plots/validation.hpp"
#include "experiments/scenario.hpp"
#include "experiments/io/tracking_io.hpp"
#include "solvers/tracking.hpp"

namespace pkmlab {

namespace {

namespace fs = std::filesystem;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double read_factor(const TomlTable& root) {
  return root.sub("uncertainty").number_in("factor", 0.01, 100.0, 0.8);
}

nlohmann::json table2_json(const Table2Metrics& m) {
  const Table2Report r = to_report_units(m);
  return {{"settled", r.t_s_s.has_value()},
          {"t_s", r.t_s_s ? nlohmann::json(*r.t_s_s) : nlohmann::json(nullptr)},
          {"e_max_mm", r.e_max_mm},
          {"e_tol_mm", r.e_tol_mm},
          {"edot_max_mm_s", r.edot_max_mm_s},
          {"edot_tol_mm_s", r.edot_tol_mm_s}};
}

std::optional<double> mm(const std::optional<Table2Metrics>& m, double Table2Metrics::*field) {
  if (!m) return std::nullopt;
  return 1e3 * ((*m).*field);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// optimise-w-control

int run_optimise_w_control(const OptimiseWControlOptions& opt, const std::string& command_line) {
  const auto t_start = std::chrono::steady_clock::now();
  const TomlTable root = TomlTable::load(opt.config);
  const SimulationConfig cfg = read_simulation_config(root);
  const double factor = read_factor(root);
  const TomlTable sec = root.sub("controller");
  if (!sec.present()) throw ConfigError::missing(root.file(), "controller");
  const TomlTable f15 = root.sub("fig15");
  const int points = static_cast<int>(f15.integer_in("points", 2, 1001, 21));
  const std::vector<double> compare =
      f15.contains("compare_factors") ? f15.number_list("compare_factors") : std::vector<double>{};
  for (double f : compare)
    if (!(f >= 0.01 && f <= 100.0))
      throw f15.error("compare_factors", fmt::format("factor {} must lie in [0.01, 100]", f));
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
  const fs::path res(opt.results);
  const fs::path dir = res / "optimisation" / "w_control";
  {
    AtomicFile file((dir / "fig15.csv").string());
    CsvWriter csv(file.stream());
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
  RunInfo info{command_line, opt.config, std::string(root.source_text()), seed};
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
  fmt::print(
      "Fig. 15: {} points, e_max in [{:.4f}, {:.4f}] mm, e_tol in [{:.4f}, {:.4f}] mm ({:.2f} s)\n"
      "w* = {:.6f}: {} = {:.5f} mm (paper's w = {}: {:.5f} mm); {} + {} evaluations ({}), "
      "{:.2f} s\n",
      points, *mn, *mx, *tn, *tx, sweep_s, r.x[0], metric, r.objective, paper_w,
      1e3 * metric_value(at_paper, metric), r.stages.front().evaluations,
      r.stages.size() > 1 ? r.stages[1].evaluations : 0, algorithms_text(stages), opt_s);
  fmt::print(
      "wrote {}, {}/ (fig15.csv, history.csv, run.json), figures fig15, "
      "convergence_w_control ({:.2f} s in all)\n",
      (res / "optimisation" / "w_control.json").string(), dir.string(), seconds_since(t_start));
  return 0;
}

// ---------------------------------------------------------------------------------------------
// optimise-gains

namespace {

struct GainProblemConfig {
  std::string name, base;
  std::vector<GainParameter> parameters;
  std::vector<OptStage> stages;
  bool bandwidth_enforced = true;
};

GainProblemConfig read_gain_problem(const TomlTable& og, const TomlTable& controllers,
                                    const std::string& name) {
  GainProblemConfig g;
  g.name = name;
  const TomlTable sec = og.sub(name);
  if (!sec.present()) throw ConfigError::missing(og.file(), og.field(name));
  g.base = sec.string("base", name);
  g.bandwidth_enforced = sec.boolean("bandwidth_limit", true);
  if (!controllers.sub(g.base).present())
    throw sec.error("base", "names no table [" + controllers.field(g.base) + "]");
  for (const std::string& key : sec.string_list("parameters")) {
    const TomlTable ps = sec.sub(key);
    if (!ps.present()) throw ConfigError::missing(og.file(), sec.field(key));
    GainParameter p;
    p.key = key;
    p.lower = ps.number("lower");
    p.upper = ps.number("upper");
    p.log_scale = ps.choice("scale", {"linear", "log"}, "linear") == "log";
    if (!(p.lower < p.upper))
      throw ps.error("upper", fmt::format("must exceed lower = {}", p.lower));
    if (p.log_scale && !(p.lower > 0.0)) throw ps.error("lower", "must be positive on a log scale");
    for (const GainParameter& q : g.parameters)
      if (q.key == key) throw sec.error("parameters", "'" + key + "' appears twice");
    g.parameters.push_back(p);
  }
  g.stages = read_global_local(sec, make_stage("GN_ORIG_DIRECT_L", 100),
                               make_stage("LN_COBYLA", 60, 1e-4, 0.05), true);
  return g;
}

nlohmann::json evaluation_json(const GainStudy& study, const GainEvaluation& e,
                               const std::vector<std::optional<double>>& x) {
  nlohmann::json params = nlohmann::json::object();
  for (std::size_t i = 0; i < study.parameters().size(); ++i)
    params[study.parameters()[i].key] = x[i] ? nlohmann::json(*x[i]) : nlohmann::json(nullptr);
  nlohmann::json c = nlohmann::json::object();
  const auto names = study.constraint_names();
  for (std::size_t k = 0; k < names.size(); ++k) c[names[k]] = e.constraints[k];
  const bool feasible = study.feasible(e);
  nlohmann::json j = {{"parameters", params},
                      {"objective", e.objective},
                      {"constraints", c},
                      {"feasible", feasible},
                      {"bandwidth_hz", e.bandwidth_hz},
                      {"peak_force_N", e.peak_force_N},
                      {"status", e.ok ? "ok" : "failed"}};
  if (e.metrics) j["table2"] = table2_json(*e.metrics);
  if (!e.ok) j["failure"] = {{"kind", e.failure_kind}, {"message", e.failure_message}};
  return j;
}

}  // namespace

int run_optimise_gains(const OptimiseGainsOptions& opt, const std::string& command_line) {
  const auto t_start = std::chrono::steady_clock::now();
  const TomlTable root = TomlTable::load(opt.config);
  const SimulationConfig cfg = read_simulation_config(root);
  const double factor = read_factor(root);
  const TomlTable og = root.sub("optimise_gains");
  if (!og.present()) throw ConfigError::missing(root.file(), "optimise_gains");
  const std::uint64_t seed = read_seed(og, 2009);
  MachineLimits lim;
  lim.structural_resonance_hz = og.positive("structural_resonance_hz", 6.0);
  lim.bandwidth_fraction = og.number_in("bandwidth_fraction", 1e-6, 1.0, 0.5);
  lim.force_limit_N = og.positive("force_limit_N", 60.0);
  lim.bandwidth_samples = static_cast<int>(og.integer_in("bandwidth_samples", 2, 1000000, 201));
  GainObjective obj;
  obj.metric = og.choice("metric", {"e_max", "e_tol", "edot_max", "edot_tol"}, "e_max");
  obj.ts_weight = og.non_negative("ts_weight", 0.1);
  obj.failure_penalty = og.positive("failure_penalty", 1e3);
  const std::vector<std::string> names = og.string_list("controllers");
  const TomlTable controllers = root.sub("controllers");
  std::vector<GainProblemConfig> problems;
  for (const std::string& n : names) problems.push_back(read_gain_problem(og, controllers, n));
  const auto chosen = std::find_if(problems.begin(), problems.end(),
                                   [&](const auto& g) { return g.name == opt.controller; });
  if (chosen == problems.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(fmt::format("--controller {}: not one of optimise_gains.controllers in {}: {}",
                            opt.controller, opt.config, list));
  }
  // Every base section is read (and checked) before the document is finished.
  std::vector<ControllerSpec> specs;
  for (const GainProblemConfig& g : problems) specs.push_back(read_controller(controllers.sub(g.base)));
  for (const GainProblemConfig& g : problems) controllers.sub(g.base).string("label", "");
  root.finish();

  lim.bandwidth_enforced = chosen->bandwidth_enforced;
  std::optional<GainStudy> maybe_study;
  try {
    maybe_study.emplace(cfg, controllers.sub(chosen->base), factor, chosen->parameters, obj, lim);
  } catch (const UnknownGainParameter& e) {
    throw og.sub(chosen->name).error("parameters", e.what());
  }
  GainStudy& study = *maybe_study;
  OptProblem problem = study.problem();
  const auto t_opt = std::chrono::steady_clock::now();
  const OptResult r = optimise(problem, chosen->stages, seed);
  const double opt_s = seconds_since(t_opt);
  const std::vector<GainEvaluation>& evals = study.evaluations();
  const GainEvaluation& best = evals.at(r.best_index - 1);
  const GainEvaluation& paper = study.reference();
  const bool paper_feasible = study.feasible(paper);

  // Files.
  const fs::path res(opt.results);
  const std::string stem = "gains_" + chosen->name;
  const fs::path dir = res / "optimisation" / stem;
  std::vector<HistoryColumn> extra = {
      {"bandwidth_hz", {}}, {"peak_force_N", {}},  {"t_s", {}},          {"e_max_mm", {}},
      {"e_tol_mm", {}},     {"edot_max_mm_s", {}}, {"edot_tol_mm_s", {}}};
  for (const GainEvaluation& e : evals) {
    extra[0].values.push_back(e.bandwidth_hz);
    extra[1].values.push_back(e.peak_force_N);
    extra[2].values.push_back(e.metrics ? e.metrics->t_s : std::nullopt);
    extra[3].values.push_back(mm(e.metrics, &Table2Metrics::e_max));
    extra[4].values.push_back(mm(e.metrics, &Table2Metrics::e_tol));
    extra[5].values.push_back(mm(e.metrics, &Table2Metrics::edot_max));
    extra[6].values.push_back(mm(e.metrics, &Table2Metrics::edot_tol));
  }
  write_history_csv((dir / "history.csv").string(), problem, r, extra);
  RunInfo info{command_line, opt.config, std::string(root.source_text()), seed};
  std::vector<std::optional<double>> best_x(best.x.begin(), best.x.end());
  const bool improved = r.feasible && best.objective < paper.objective;
  nlohmann::json j = {
      {"run", provenance_json(info)},
      {"controller", chosen->name},
      {"controller_type", study.controller_type()},
      {"base_section", "controllers." + chosen->base},
      {"uncertainty_factor", factor},
      {"plant", cfg.plant},
      {"objective_definition",
       {{"metric", obj.metric},
        {"ts_weight", obj.ts_weight},
        {"failure_penalty", obj.failure_penalty},
        {"formula",
         "J = metric / metric_paper + ts_weight * t_s / t_s_paper (t_s = t_end when "
         "not settled); the paper's gains have J = 1 + ts_weight"}}},
      {"limits",
       {{"structural_resonance_hz", lim.structural_resonance_hz},
        {"bandwidth_fraction", lim.bandwidth_fraction},
        {"bandwidth_limit_hz", lim.bandwidth_limit_hz()},
        {"bandwidth_enforced", lim.bandwidth_enforced},
        {"constraint_tol", lim.constraint_tol},
        {"force_limit_N", lim.force_limit_N},
        {"bandwidth_rule", study.bandwidth_rule_text()},
        {"constraints",
         "bandwidth = bandwidth_hz / limit - 1, peak_force = peak_force_N / "
         "limit - 1, closed_loop_failed = 1 if the run failed else -1; "
         "feasible when all <= constraint_tol"}}},
      {"paper", evaluation_json(study, paper, study.reference_values())},
      {"optimum", evaluation_json(study, best, best_x)},
      {"optimisation", optimisation_json(problem, chosen->stages, r)},
      {"improved", improved},
      {"verdict", study.verdict(best)},
      {"history", (fs::path("optimisation") / stem / "history.csv").string()}};
  write_json_atomic((res / "optimisation" / (stem + ".json")).string(), j);
  write_run_info(dir.string(), info,
                 {{"outputs", {(res / "optimisation" / (stem + ".json")).string(), dir.string()}}});
  plot_convergence({{chosen->name, &r}},
                   fmt::format("Objective J (the paper's gains: {})", paper.objective),
                   "NLopt convergence: " + chosen->name + " gains under the machine's limits",
                   (res / "figures" / ("convergence_" + stem)).string());

  std::string xs;
  for (std::size_t i = 0; i < best.x.size(); ++i)
    xs += fmt::format("{}{} = {:.6g}", i ? ", " : "", study.parameters()[i].key, best.x[i]);
  fmt::print(
      "{}: {} -> J = {:.4f} (paper's gains: {:.4f}{}), {} = {:.4f} mm, t_s = {}, "
      "bandwidth {:.3f} Hz, peak force {:.2f} N; {} evaluations ({}), {:.2f} s\n",
      chosen->name, xs, best.objective, paper.objective, paper_feasible ? "" : ", infeasible",
      obj.metric, best.metrics ? 1e3 * metric_value(*best.metrics, obj.metric) : NAN,
      best.metrics && best.metrics->t_s ? fmt::format("{:.3f} s", *best.metrics->t_s)
                                        : "not settled",
      best.bandwidth_hz, best.peak_force_N, r.evaluations, algorithms_text(chosen->stages), opt_s);
  fmt::print("{}: {}\n", chosen->name, study.verdict(best));
  fmt::print("wrote {}, {}/ (history.csv, run.json), figures/convergence_{} ({:.2f} s in all)\n",
             (res / "optimisation" / (stem + ".json")).string(), dir.string(), stem,
             seconds_since(t_start));
  return 0;
}

}  // namespace pkmlab
