// A controller's gains by NLopt under the machine's limits: the study of a configuration file.
#include "experiments/studies/gains_study.hpp"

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

namespace {

struct GainProblemConfig {
  std::string name, base;
  std::vector<GainParameter> parameters;
  std::vector<OptStage> stages;
  bool bandwidth_enforced = true;
  bool margin_enforced = false;
  double margin_min = 0.0;
};

GainProblemConfig read_gain_problem(const TomlTable& og, const TomlTable& controllers,
                                    const std::string& name) {
  GainProblemConfig g;
  g.name = name;
  const TomlTable sec = og.sub(name);
  if (!sec.present()) throw ConfigError::missing(og.file(), og.field(name));
  g.base = sec.string("base", name);
  g.bandwidth_enforced = sec.boolean("bandwidth_limit", true);
  g.margin_enforced = sec.boolean("margin_limit", false);
  g.margin_min = sec.number_in("margin_min", 0.0, 0.5, 0.0);
  if (!controllers.sub(g.base).present())
    throw sec.error("base", "names no table [" + controllers.field(g.base) + "]");
  for (const std::string& key : sec.string_set("parameters")) {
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
  nlohmann::json j = {
      {"parameters", params},
      {"objective", e.objective},
      {"constraints", c},
      {"feasible", feasible},
      {"bandwidth_hz", e.bandwidth_hz ? nlohmann::json(*e.bandwidth_hz) : nlohmann::json(nullptr)},
      {"peak_force_N", e.peak_force_N},
      {"status", e.ok ? "ok" : "failed"},
      {"stability", stability_json(e.stability)},
      {"margin", margin_json(e.margin)}};
  if (e.metrics) j["table2"] = table2_json(*e.metrics);
  if (!e.ok || !e.stable())
    j["failure"] = {{"kind", e.failure_kind}, {"message", e.failure_message}};
  return j;
}

}  // namespace

GainsStudyResult run_gains_study(const TomlTable& root, const std::string& config_file,
                                 const std::string& controller, const std::string& results,
                                 const std::string& command_line) {
  const auto t_start = std::chrono::steady_clock::now();
  const SimulationConfig cfg = read_simulation_config(root);
  const double factor = read_uncertainty_factor(root);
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
  const bool orientation = cfg.machine.machine->task_space().has_orientation();
  if (og.contains("rotation_weight") && !orientation)
    throw og.error("rotation_weight", "the machine's task space has no orientation");
  obj.rotation_weight = og.non_negative("rotation_weight", 1.0);
  obj.failure_penalty = og.positive("failure_penalty", 1e3);
  const std::string ref_label = og.string("reference_label", "paper's gains");
  const std::vector<std::string> names = og.string_set("controllers");
  for (const std::string& n : names)
    if (!is_file_name(n)) throw og.error("controllers", "'" + n + "' " + kFileNameRule);
  const TomlTable controllers = root.sub("controllers");
  std::vector<GainProblemConfig> problems;
  for (const std::string& n : names) problems.push_back(read_gain_problem(og, controllers, n));
  const auto chosen = std::find_if(problems.begin(), problems.end(),
                                   [&](const auto& g) { return g.name == controller; });
  if (chosen == problems.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(fmt::format("--controller {}: not one of optimise_gains.controllers in {}: {}",
                            controller, config_file, list));
  }
  // Every base section is read (and checked) before the document is finished.
  std::vector<ControllerSpec> specs;
  for (const GainProblemConfig& g : problems)
    specs.push_back(read_controller(controllers.sub(g.base)));
  for (const GainProblemConfig& g : problems) controllers.sub(g.base).string("label", "");
  root.finish();

  lim.bandwidth_enforced = chosen->bandwidth_enforced;
  lim.margin_enforced = chosen->margin_enforced;
  lim.margin_min = chosen->margin_min;
  if (lim.margin_enforced && cfg.sim.mode != ControlMode::Sampled)
    throw og.sub(chosen->name)
        .error("margin_limit", "needs sampled-data control (simulation.control = \"sampled\")");
  std::optional<GainStudy> maybe_study;
  try {
    maybe_study.emplace(cfg, controllers.sub(chosen->base), factor, chosen->parameters, obj, lim);
  } catch (const UnknownGainParameter& e) {
    throw og.sub(chosen->name).error("parameters", e.what());
  }
  GainStudy& study = *maybe_study;
  study.set_reference_label(ref_label);
  OptProblem problem = study.problem();
  const auto t_opt = std::chrono::steady_clock::now();
  const OptResult r = optimise(problem, chosen->stages, seed);
  const double opt_s = seconds_since(t_opt);
  const std::vector<GainEvaluation>& evals = study.evaluations();
  const GainEvaluation& best = evals.at(r.best_index - 1);
  const GainEvaluation& paper = study.reference();
  const bool paper_feasible = study.feasible(paper);

  // Files.
  const fs::path res(results);
  const std::string stem = "gains_" + chosen->name;
  const fs::path dir = res / "optimisation" / stem;
  std::vector<HistoryColumn> extra = {
      {"bandwidth_hz", {}}, {"peak_force_N", {}},  {"t_s", {}},          {"e_max_mm", {}},
      {"e_tol_mm", {}},     {"edot_max_mm_s", {}}, {"edot_tol_mm_s", {}}};
  // Each loop's status and reason: a failed or oscillating loop's empty metrics must not read
  // as a loop that did not settle; a failed loop's peak force is not a result.
  std::vector<HistoryText> text = {{"status", {}}, {"failure", {}}};
  for (const GainEvaluation& e : evals) {
    text[0].values.push_back(!e.ok ? "failed" : e.stable() ? "ok" : e.failure_kind);
    text[1].values.push_back(e.failure_kind.empty() ? ""
                                                    : e.failure_kind + ": " + e.failure_message);
    extra[0].values.push_back(e.bandwidth_hz);
    extra[1].values.push_back(e.ok ? std::optional<double>(e.peak_force_N) : std::nullopt);
    extra[2].values.push_back(e.metrics ? e.metrics->t_s : std::nullopt);
    extra[3].values.push_back(metric_mm(e.metrics, &Table2Metrics::e_max));
    extra[4].values.push_back(metric_mm(e.metrics, &Table2Metrics::e_tol));
    extra[5].values.push_back(metric_mm(e.metrics, &Table2Metrics::edot_max));
    extra[6].values.push_back(metric_mm(e.metrics, &Table2Metrics::edot_tol));
  }
  write_history_csv((dir / "history.csv").string(), problem, r, extra, text);
  RunInfo info = run_info(command_line, config_file, root, seed);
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
        {"formula", orientation
                        ? "J = metric / metric_paper + rotation_weight * metric_rotations / "
                          "metric_rotations_paper + ts_weight * t_s / t_s_paper (t_s = t_end when "
                          "not settled); the " +
                              ref_label + " have J = 1 + rotation_weight + ts_weight"
                        : "J = metric / metric_paper + ts_weight * t_s / t_s_paper (t_s = t_end "
                          "when not settled); the " +
                              ref_label + " have J = 1 + ts_weight"}}},
      {"limits",
       {{"structural_resonance_hz", lim.structural_resonance_hz},
        {"bandwidth_fraction", lim.bandwidth_fraction},
        {"bandwidth_limit_hz", lim.bandwidth_limit_hz()},
        {"bandwidth_enforced", lim.bandwidth_enforced},
        {"margin_enforced", lim.margin_enforced},
        {"margin_min", lim.margin_min},
        {"constraint_tol", lim.constraint_tol},
        {"force_limit_N", lim.force_limit_N},
        {"bandwidth_rule", study.bandwidth_rule_text()},
        {"constraints",
         "bandwidth = bandwidth_hz / limit - 1, peak_force = peak_force_N / "
         "limit - 1, closed_loop_failed = 1 if the run failed else -1; "
         "feasible when all <= constraint_tol"}}},
      {"reference_label", ref_label},
      {"paper", evaluation_json(study, paper, study.reference_values())},
      {"optimum", evaluation_json(study, best, best_x)},
      {"optimisation", optimisation_json(problem, chosen->stages, r)},
      {"improved", improved},
      {"verdict", study.verdict(best)},
      {"history", (fs::path("optimisation") / stem / "history.csv").string()}};
  if (orientation) j["objective_definition"]["rotation_weight"] = obj.rotation_weight;
  write_json_atomic((res / "optimisation" / (stem + ".json")).string(), j);
  write_run_info(dir.string(), info,
                 {{"outputs", {(res / "optimisation" / (stem + ".json")).string(), dir.string()}}});
  plot_convergence({{chosen->name, &r}},
                   fmt::format("Objective J (the {}: {})", ref_label, paper.objective),
                   "NLopt convergence: " + chosen->name + " gains under the machine's limits",
                   (res / "figures" / ("convergence_" + stem)).string());

  std::string xs;
  for (std::size_t i = 0; i < best.x.size(); ++i)
    xs += fmt::format("{}{} = {:.6g}", i ? ", " : "", study.parameters()[i].key, best.x[i]);
  std::string out = fmt::format(
      "{}: {} -> J = {:.4f} ({}: {:.4f}{}), {} = {:.4f} mm{}, t_s = {}, "
      "bandwidth {}, peak force {:.2f} N; {} evaluations ({}), {:.2f} s\n",
      chosen->name, xs, best.objective, ref_label, paper.objective,
      paper_feasible ? "" : ", infeasible", obj.metric,
      best.metrics ? 1e3 * metric_value(*best.metrics, obj.metric) : NAN,
      best.metrics && best.metrics->rotation
          ? fmt::format(" ({:.4f} mrad)", 1e3 * metric_value(*best.metrics->rotation, obj.metric))
          : std::string(),
      best.metrics && best.metrics->t_s ? fmt::format("{:.3f} s", *best.metrics->t_s)
                                        : "not settled",
      best.bandwidth_hz ? fmt::format("{:.3f} Hz", *best.bandwidth_hz) : "(no rule)",
      best.peak_force_N, r.evaluations, algorithms_text(chosen->stages), opt_s);
  out += fmt::format("{}: {}\n", chosen->name, study.verdict(best));
  out += fmt::format(
      "wrote {}, {}/ (history.csv, run.json), figures/convergence_{} ({:.2f} s in all)\n",
      (res / "optimisation" / (stem + ".json")).string(), dir.string(), stem,
      seconds_since(t_start));
  return {out, r.feasible};
}

}  // namespace pkmlab
