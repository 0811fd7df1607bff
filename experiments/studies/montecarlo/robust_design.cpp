#include "experiments/studies/montecarlo/robust_design.hpp"

#include <fmt/core.h>

#include <cmath>
#include <map>
#include <sstream>

#include "core/errors.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/trials_csv.hpp"
#include "experiments/studies/montecarlo/summary.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

namespace {

struct DesignEval {
  std::vector<double> e_max_mm, peak_force_N;
  std::map<std::string, std::int64_t> failures;
};

// A failed trial's (or a limit cycle's) e_max in the percentile (a penalty).
constexpr double kFailedEmaxMm = 1e3;

// The controller `c` with gains x on trials [0, n) of the stream `seed`: e_max and peak force
// of each trial on the root (a failed trial: e_max = kFailedEmaxMm, peak force = +inf there).
// Each trial crosses the threads and ranks as its trials.csv row (the one format and reader).
DesignEval evaluate_design(const ProcessGroup& group, Study& study, const RunnerOptions& ro,
                           std::size_t c, std::uint64_t seed, std::int64_t n) {
  DesignEval ev;
  const std::string& key = study.config().controllers.at(c).key;
  const std::vector<std::string>& cols = study.csv_columns();
  const TrialTable proto = parse_trial_rows("", cols, "robust design");
  const std::size_t c_status = proto.col("status"), c_reason = proto.col("reason"),
                    c_emax = proto.col("e_max_mm"), c_force = proto.col("peak_force_N"),
                    c_verdict = proto.col("verdict");
  run_trials(
      group, 0, n, ro,
      [&](int w, std::int64_t k) -> std::string {
        const TrialDraw d = study.draw(seed, k);
        return trial_csv_row(d, key, study.run(w, c, d));
      },
      [&](std::int64_t, std::string&& row) {
        const TrialTable t = parse_trial_rows(row, cols, "robust design");
        if (t.rows.at(0)[c_status] == "ok" && t.rows.at(0)[c_verdict] == "limit_cycle") {
          ++ev.failures["limit_cycle"];  // an oscillation's e_max is no tracking error
        } else if (t.rows.at(0)[c_status] == "ok") {
          ev.e_max_mm.push_back(t.number(0, c_emax));
          ev.peak_force_N.push_back(t.number(0, c_force));
        } else {
          ++ev.failures[t.rows.at(0)[c_reason]];
        }
      });
  return ev;
}

// p95 over the sample with every failed trial at `penalty`.
double p95_with_failures(std::vector<double> v, std::int64_t failed, double penalty) {
  for (std::int64_t i = 0; i < failed; ++i) v.push_back(penalty);
  return sample_stats(std::move(v)).p95;
}

std::int64_t total(const std::map<std::string, std::int64_t>& m) {
  std::int64_t n = 0;
  for (const auto& [k, v] : m) n += v;
  return n;
}

std::string reasons_text(const std::map<std::string, std::int64_t>& m) {
  std::string s;
  for (const auto& [k, v] : m) s += fmt::format("{}{} {}", s.empty() ? "" : ", ", k, v);
  return s;
}

}  // namespace

RobustOutcome robust_design(const ProcessGroup& group, Study& study, const RunnerOptions& ro,
                            std::uint64_t seed, std::int64_t study_trials,
                            const std::filesystem::path& trials_csv, bool verbose) {
  const StudyConfig& cfg = study.config();
  const RobustDesignConfig& rd = *cfg.robust_design;
  std::size_t c = 0;
  while (cfg.controllers[c].key != rd.controller) ++c;
  const std::string label = cfg.controllers[c].label;
  // The design sample: its own trials (stream derive_key(seed, "RD")), so that the validation on
  // the study's trials is out of sample. The same trials at every evaluation (common random
  // numbers): the objective is a deterministic function of the gains.
  const std::uint64_t design_seed = rng::derive_key(seed, 0x5244);
  OptProblem prob;
  for (std::size_t i = 0; i < rd.parameters.size(); ++i)
    prob.parameters.push_back({rd.parameters[i], rd.lower[i], rd.upper[i], rd.log_scale});
  if (rd.max_peak_force_N) prob.constraint_names = {"p95_peak_force_minus_limit_N"};
  struct Record {
    std::vector<double> x;
    double p95_emax, p95_force;
    std::int64_t failed;
  };
  std::vector<Record> records;
  std::map<std::string, std::int64_t> failures;
  prob.evaluate = [&](const std::vector<double>& x) {
    study.override_controller(c, rd.parameters, x);
    const DesignEval ev = evaluate_design(group, study, ro, c, design_seed, rd.trials);
    double obj = 0, force = 0;
    const std::int64_t failed = total(ev.failures);
    failures = ev.failures;
    if (group.is_root()) {
      obj = p95_with_failures(ev.e_max_mm, failed, kFailedEmaxMm);
      force = failed > 0 ? 1e9 : sample_stats(ev.peak_force_N).p95;
    }
    group.broadcast(obj);
    group.broadcast(force);
    records.push_back({x, obj, force, failed});
    if (verbose) {
      std::string xs;
      for (std::size_t i = 0; i < x.size(); ++i)
        xs += fmt::format("{}{} = {:.6g}", i ? ", " : "", rd.parameters[i], x[i]);
      fmt::print("robust design {} #{}: {}: p95 e_max {:.5g} mm, p95 peak force {:.5g} N{}\n",
                 label, records.size(), xs, obj, force,
                 failed ? fmt::format(" ({} failed: {})", failed, reasons_text(failures)) : "");
      std::fflush(stdout);
    }
    OptValues v;
    v.objective = obj;
    if (rd.max_peak_force_N) v.constraints = {force - *rd.max_peak_force_N};
    return v;
  };
  OptStage stage;
  stage.algorithm = rd.algorithm;
  stage.max_evaluations = rd.max_evaluations;
  stage.initial_step = rd.initial_step;
  stage.xtol_abs = rd.xtol_abs;
  if (!rd.start.empty()) stage.x0 = rd.start;
  // The configured gains on the design sample: the baseline.
  study.reset_controllers();
  Record base{{}, 0.0, 0.0, 0};
  {
    const DesignEval ev = evaluate_design(group, study, ro, c, design_seed, rd.trials);
    base.failed = total(ev.failures);
    if (group.is_root()) {
      base.p95_emax = p95_with_failures(ev.e_max_mm, base.failed, kFailedEmaxMm);
      base.p95_force = base.failed > 0 ? 1e9 : sample_stats(ev.peak_force_N).p95;
    }
  }
  const OptResult res = optimise(prob, {stage}, seed);
  study.reset_controllers();
  const Record* best_rec = &records.front();
  for (const Record& r : records)
    if (r.x == res.x) best_rec = &r;

  RobustOutcome out;
  nlohmann::json& j = out.json;
  j["controller"] = rd.controller;
  j["label"] = label;
  j["objective"] = "p95 of e_max (mm) over the design sample; a failed trial counts as " +
                   format_double(kFailedEmaxMm) + " mm";
  if (rd.max_peak_force_N)
    j["constraint"] = fmt::format("p95 of the peak |f| <= {:g} N", *rd.max_peak_force_N);
  j["parameters"] = rd.parameters;
  j["lower"] = rd.lower;
  j["upper"] = rd.upper;
  j["scale"] = rd.log_scale ? "log" : "linear";
  j["algorithm"] = rd.algorithm;
  j["max_evaluations"] = rd.max_evaluations;
  j["design_trials"] = rd.trials;
  j["design_seed"] = design_seed;
  j["evaluations"] = res.evaluations;
  j["stopping_reason"] = res.stages.empty() ? "" : res.stages.back().stopping_reason;
  j["feasible"] = res.feasible;
  nlohmann::json best = nlohmann::json::object();
  for (std::size_t i = 0; i < rd.parameters.size(); ++i) best[rd.parameters[i]] = res.x[i];
  j["best"] = best;
  const Record& rb = *best_rec;
  j["best_p95_e_max_mm"] = rb.p95_emax;
  j["best_p95_peak_force_N"] = rb.p95_force;
  j["start"] = rd.start.empty() ? nlohmann::json("centre of the box") : nlohmann::json(rd.start);
  j["configured_p95_e_max_mm"] = base.p95_emax;
  j["configured_p95_peak_force_N"] = base.p95_force;
  j["configured_failed"] = base.failed;
  j["history"] = nlohmann::json::array();
  for (const Record& r : records)
    j["history"].push_back({{"x", r.x},
                            {"p95_e_max_mm", r.p95_emax},
                            {"p95_peak_force_N", r.p95_force},
                            {"failed", r.failed}});

  std::ostringstream md;
  md << fmt::format("### Robust design of {} ({})\n\n", label, rd.controller);
  std::string box, xs;
  for (std::size_t i = 0; i < rd.parameters.size(); ++i) {
    box += fmt::format("{}{} in [{:g}, {:g}]", i ? ", " : "", rd.parameters[i], rd.lower[i],
                       rd.upper[i]);
    xs += fmt::format("{}{} = {:.5g}", i ? ", " : "", rd.parameters[i], res.x[i]);
  }
  md << fmt::format(
      "The gains {} ({} scale) that minimise the 95th percentile of e_max over "
      "{} trials of the study's distribution, the same trials at every evaluation (common random "
      "numbers, drawn from their own stream so that the check below is out of sample){}. NLopt "
      "{} through solvers/optimise.hpp, deterministic, {} evaluations ({}).\n\n",
      box, rd.log_scale ? "log" : "linear", rd.trials,
      rd.max_peak_force_N ? fmt::format(", subject to p95 of the peak actuator force <= {:g} N",
                                        *rd.max_peak_force_N)
                          : "",
      rd.algorithm, res.evaluations, j["stopping_reason"].get<std::string>());
  md << "| gains | p95 e_max on the design sample (mm) | p95 peak force (N) |\n|---|---|---|\n";
  md << fmt::format("| configured (the study file's) | {} | {} |\n", g4(base.p95_emax),
                    g4(base.p95_force));
  md << fmt::format("| optimised: {} | {} | {} |\n\n", xs, g4(rb.p95_emax), g4(rb.p95_force));

  if (rd.validate) {
    // The optimum on the study's own trials, against the configured gains on the same trials.
    study.override_controller(c, rd.parameters, res.x);
    const DesignEval tuned = evaluate_design(group, study, ro, c, seed, study_trials);
    study.reset_controllers();
    if (group.is_root()) {
      std::vector<double> configured;
      std::int64_t base_failed = 0;
      const TrialTable t = read_trials_csv(trials_csv, study.csv_columns());
      const std::size_t C = cfg.controllers.size();
      for (std::size_t r = c; r < t.rows.size(); r += C) {
        if (t.rows[r][t.col("status")] == "ok" && t.rows[r][t.col("verdict")] != "limit_cycle")
          configured.push_back(t.number(r, t.col("e_max_mm")));
        else
          ++base_failed;
      }
      const SampleStats sb = sample_stats(configured), st = sample_stats(tuned.e_max_mm);
      // "-" where there is no sample (every trial failed).
      const auto stat = [](const SampleStats& x, double v) { return x.n > 0 ? g4(v) : "-"; };
      nlohmann::json v;
      v["trials"] = study_trials;
      v["configured"] = {{"e_max_mm", stats_json(sb)}, {"failed", base_failed}};
      v["optimised"] = {{"e_max_mm", stats_json(st)},
                        {"peak_force_N", stats_json(sample_stats(tuned.peak_force_N))},
                        {"failed", total(tuned.failures)},
                        {"failures_by_reason", tuned.failures}};
      j["validation"] = v;
      md << fmt::format(
          "On the study's {} trials (out of sample): e_max p50 / p95 / max = {} / {} / {} mm "
          "with the configured gains ({} failed), {} / {} / {} mm with the optimised ones ({} "
          "failed{}).\n\n",
          study_trials, stat(sb, sb.p50), stat(sb, sb.p95), stat(sb, sb.max), base_failed,
          stat(st, st.p50), stat(st, st.p95), stat(st, st.max), total(tuned.failures),
          tuned.failures.empty() ? "" : ": " + reasons_text(tuned.failures));
    }
  }
  bool at_bound = false;
  for (std::size_t i = 0; i < res.x.size(); ++i)
    at_bound = at_bound || std::abs(res.x[i] - rd.upper[i]) <= 1e-3 * rd.upper[i] ||
               std::abs(res.x[i] - rd.lower[i]) <= 1e-3 * std::abs(rd.lower[i]);
  if (at_bound)
    md << "The optimum lies on a bound of the search box: within these bounds the model "
          "penalises nothing else (no actuator saturation, no structural resonance); the bounds "
          "and the force constraint are the design decision.\n\n";
  out.markdown = md.str();
  return out;
}

}  // namespace pkmlab
