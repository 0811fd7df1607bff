#include "experiments/studies/validation_study.hpp"

#include <fmt/core.h>
#include <fmt/ranges.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/trajectory.hpp"
#include "experiments/config/limits.hpp"
#include "experiments/config/optimisation.hpp"
#include "experiments/plots/validation.hpp"
#include "experiments/studies/stopwatch.hpp"
#include "experiments/studies/validation.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

constexpr WCriterion kCriteria[] = {WCriterion::MaxAbs, WCriterion::Rms};

// Defaults: DIRECT-L over the box, then COBYLA (minimax: its linear models follow the kink of a
// max) or BOBYQA (RMS: smooth, quadratic models).
OptStage default_stage(bool global, WCriterion c, bool per_leg) {
  OptStage s;
  if (global) {
    s.algorithm = "GN_DIRECT_L";
    s.max_evaluations = per_leg ? 300 : 60;
  } else {
    s.algorithm = c == WCriterion::MaxAbs ? "LN_COBYLA" : "LN_BOBYQA";
    s.max_evaluations = per_leg ? 600 : 100;
    s.xtol_abs = 1e-10;
    s.initial_step = 0.01;
  }
  return s;
}

WSearch read_search(const TomlTable& sec, WCriterion c, bool per_leg, std::uint64_t seed) {
  WSearch s;
  s.seed = seed;
  s.lower = sec.number_in("lower", 0.0, 1.0, 0.0);
  s.upper = sec.number_in("upper", 0.0, 1.0, 1.0);
  if (!(s.lower < s.upper))
    throw sec.error(sec.contains("upper") ? "upper" : "lower",
                    fmt::format("the box [{}, {}] for w is empty", s.lower, s.upper));
  s.stages = read_global_local(sec.sub(criterion_name(c)), default_stage(true, c, per_leg),
                               default_stage(false, c, per_leg), false);
  return s;
}

}  // namespace

ValidationSettings read_validation_settings(const TomlTable& root) {
  ValidationSettings v;
  const TomlTable s = root.sub("validation");
  v.rate_hz = s.number_in("rate_hz", 1.0, 1e5, 1000.0);
  v.scale =
      s.choice("deviation_scale", {"instantaneous", "leg_peak"}, "instantaneous") == "leg_peak"
          ? DeviationScale::LegPeak
          : DeviationScale::Instantaneous;
  v.fig4_w = s.number_in("fig4_w", 0.0, 1.0, 0.5);
  v.fig5_points = static_cast<int>(s.integer_in("fig5_points", 2, 100001, 101));
  v.target_w = s.number_in("target_w", 0.0, 1.0, 0.58);
  v.target_label = s.string("target_label", "paper's w");
  v.com_tolerance = s.number_in("com_tolerance", 1e-12, 0.1, 1e-6);
  v.com_search = s.boolean("com_search", true);
  v.seed = read_seed(s, 2009);
  const TomlTable common = root.sub("optimise_w");
  const TomlTable per_leg = root.sub("optimise_w_per_leg");
  // Both criteria's box is the section's; read the box once per section.
  for (int k = 0; k < 2; ++k) {
    v.common[k] = read_search(common, kCriteria[k], false, v.seed);
    v.per_leg[k] = read_search(per_leg, kCriteria[k], true, v.seed);
  }
  if (!(v.target_w > v.common[0].lower && v.target_w < v.common[0].upper))
    throw s.error("target_w", fmt::format("must lie strictly inside the box [{}, {}] of optimise_w",
                                          v.common[0].lower, v.common[0].upper));
  return v;
}

namespace {

nlohmann::json stats_json(const DeviationStats& s) {
  return {{"deviation_min_percent", s.min},
          {"deviation_max_percent", s.max},
          {"deviation_max_abs_percent", s.max_abs},
          {"deviation_rms_percent", s.rms}};
}

const char* objective_text(WCriterion c) {
  return c == WCriterion::MaxAbs ? "max over legs and samples of |deviation| (%)"
                                 : "RMS over legs and samples of the deviation (%)";
}

// "t", then <stem>1 .. <stem>nq for each stem.
std::vector<std::string> time_and_leg_columns(int nq, std::initializer_list<const char*> stems) {
  std::vector<std::string> header = {"t"};
  for (const char* stem : stems)
    for (int i = 1; i <= nq; ++i) header.push_back(fmt::format("{}{}", stem, i));
  return header;
}

// Each value as {:.4f} prints it.
std::vector<std::string> fixed4(const std::vector<double>& v) {
  std::vector<std::string> out;
  for (double x : v) out.push_back(fmt::format("{:.4f}", x));
  return out;
}

}  // namespace

std::string run_validation_study(const MachinePtr& machine, const ValidationSettings& set,
                                 const std::string& results, const RunInfo& info) {
  const auto t_start = std::chrono::steady_clock::now();

  const auto traj_ptr = machine->default_trajectory();
  const Trajectory& traj = *traj_ptr;
  limits::sample_count("validation.rate_hz", traj.duration(), set.rate_hz, 0);
  const ValidationMotion motion(machine, traj, set.rate_hz, set.scale);
  const std::size_t n = motion.size();
  auto with_w = [&](double w) { return machine->with_parameter("model.mass_factor_w", w); };

  // Fig. 4 and the deviation at fig4_w.
  const MachinePtr m4 = with_w(set.fig4_w);
  const int nq = machine->nq();
  std::vector<JointVector> f_model4(n), f_proto(n);
  for (std::size_t k = 0; k < n; ++k) {
    f_model4[k] = motion.model_force(*m4, k);
    f_proto[k] = motion.prototype_force(k);
  }
  const std::vector<JointVector> dev4 = motion.deviation(*m4);

  // Fig. 5: the range of the deviation on an even grid of [0, 1] (the optimum comes from NLopt).
  std::vector<double> grid_w, grid_min, grid_max, grid_maxabs, grid_rms;
  for (int j = 0; j < set.fig5_points; ++j) {
    const double w = static_cast<double>(j) / (set.fig5_points - 1);
    const DeviationStats st = deviation_stats(motion.deviation(*with_w(w)));
    grid_w.push_back(w);
    grid_min.push_back(st.min);
    grid_max.push_back(st.max);
    grid_maxabs.push_back(st.max_abs);
    grid_rms.push_back(st.rms);
  }

  // NLopt: common w and one w per leg, for both criteria.
  struct Found {
    OptResult common, per_leg;
    OptProblem common_problem, per_leg_problem;  // names and bounds, for the files
    DeviationStats common_stats, per_leg_stats;
    std::vector<JointVector> common_dev, per_leg_dev;
    double common_s = 0, per_leg_s = 0;
  } found[2];
  for (int k = 0; k < 2; ++k) {
    const WCriterion c = kCriteria[k];
    Found& f = found[k];
    auto t0 = std::chrono::steady_clock::now();
    f.common = optimise_common_w(motion, *machine, c, set.common[k]);
    f.common_s = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    f.per_leg = optimise_per_leg_w(motion, *machine, c, set.per_leg[k]);
    f.per_leg_s = seconds_since(t0);
    f.common_problem.parameters = {{"w", set.common[k].lower, set.common[k].upper}};
    f.per_leg_problem.parameters =
        per_leg_w_parameters(nq, set.per_leg[k].lower, set.per_leg[k].upper);
    f.common_dev = motion.deviation(*with_w(f.common.x[0]));
    f.common_stats = deviation_stats(f.common_dev);
    f.per_leg_dev = motion.deviation_per_leg(*machine, per_leg_w(f.per_leg.x));
    f.per_leg_stats = deviation_stats(f.per_leg_dev);
  }
  const PerLegIdentifiability ident = per_leg_identifiability(motion, *machine);
  const DeviationStats paper_stats = deviation_stats(motion.deviation(*with_w(set.target_w)));
  const DeviationStats fig4_stats = deviation_stats(dev4);

  // Which leg centre-of-mass fraction would give the paper's w* (bisection, NLopt inside).
  const MassDistributionInfo mass = machine->mass_distribution();
  std::optional<ComFractionResult> com[2];
  double com_s[2] = {0, 0};
  if (set.com_search)
    for (int k = 0; k < 2; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      com[k] =
          com_fraction_for_w(machine, mass.parameter, traj, set.rate_hz, *machine, kCriteria[k],
                             set.common[k], set.target_w, set.com_tolerance, set.scale);
      com_s[k] = seconds_since(t0);
    }

  // Files. Everything above is computed first: a failure writes nothing.
  const fs::path res(results);
  const fs::path dev_dir = res / "model_validation" / "deviation";
  const fs::path opt_dir = res / "optimisation";
  const fs::path hist_dir = opt_dir / "w";
  const fs::path fig_dir = res / "figures";
  write_csv((dev_dir / "fig4_forces.csv").string(),
            time_and_leg_columns(nq, {"f_prototype_", "f_model_", "deviation_percent_"}),
            [&](CsvWriter& csv) {
              std::vector<double> row;
              for (std::size_t k = 0; k < n; ++k) {
                row = {motion.t(k)};
                for (const JointVector* v :
                     std::initializer_list<const JointVector*>{&f_proto[k], &f_model4[k], &dev4[k]})
                  row.insert(row.end(), v->data(), v->data() + nq);
                csv.row(row);
              }
            });
  write_csv((dev_dir / "fig5_range.csv").string(),
            {"w", "deviation_min_percent", "deviation_max_percent", "deviation_max_abs_percent",
             "deviation_rms_percent"},
            [&](CsvWriter& csv) {
              for (std::size_t j = 0; j < grid_w.size(); ++j)
                csv.row({grid_w[j], grid_min[j], grid_max[j], grid_maxabs[j], grid_rms[j]});
            });
  write_csv((dev_dir / "fig6_optimal.csv").string(),
            time_and_leg_columns(nq, {"deviation_minimax_", "deviation_rms_",
                                      "deviation_per_leg_minimax_", "deviation_per_leg_rms_"}),
            [&](CsvWriter& csv) {
              std::vector<double> row;
              for (std::size_t k = 0; k < n; ++k) {
                row = {motion.t(k)};
                for (const JointVector* d : {&found[0].common_dev[k], &found[1].common_dev[k],
                                             &found[0].per_leg_dev[k], &found[1].per_leg_dev[k]})
                  row.insert(row.end(), d->data(), d->data() + nq);
                csv.row(row);
              }
            });
  nlohmann::json common_info = {
      {"prototype", nlohmann::json::object()},
      {"rate_hz", set.rate_hz},
      {"samples", n},
      {"deviation", std::string(set.scale == DeviationScale::Instantaneous
                                    ? "100 (f_model - f_prototype) / f_prototype"
                                    : "100 (f_model - f_prototype) / max_t |f_prototype,i|") +
                        ", per leg, along " + traj.label()}};
  for (const auto& [name, value] : mass.prototype) common_info["prototype"][name] = value;
  const ParameterSet& params = machine->parameters();
  if (params.contains("model.ml_reading"))
    common_info["ml_reading"] = params.choice("model.ml_reading");

  nlohmann::json wj = common_info, wl = common_info;
  wj["run"] = provenance_json(info);
  wl["run"] = provenance_json(info);
  for (int k = 0; k < 2; ++k) {
    const WCriterion c = kCriteria[k];
    const std::string name = criterion_name(c);
    const Found& f = found[k];
    nlohmann::json j = optimisation_json(f.common_problem, set.common[k].stages, f.common);
    j["w"] = f.common.x[0];
    j["objective_definition"] = objective_text(c);
    j.update(stats_json(f.common_stats));
    j["history"] = (fs::path("optimisation") / "w" / ("history_" + name + ".csv")).string();
    wj["criteria"][name] = j;

    nlohmann::json p = optimisation_json(f.per_leg_problem, set.per_leg[k].stages, f.per_leg);
    p["w"] = f.per_leg.x;
    p["objective_definition"] = objective_text(c);
    p.update(stats_json(f.per_leg_stats));
    p["common_w"] = f.common.x[0];
    p["common_w_objective"] = f.common.objective;
    p["improvement_over_common_w"] = f.common.objective - f.per_leg.objective;
    p["history"] = (fs::path("optimisation") / "w" / ("history_per_leg_" + name + ".csv")).string();
    wl["criteria"][name] = p;
  }
  wl["identifiability"] = {
      {"definition",
       "the singular values of the per-leg model's force sensitivity to (w_1, ..., w_n) along the "
       "motion, over the largest; below " +
           fmt::format("{:g}", PerLegIdentifiability::kNullSingularValue) +
           " a direction of the w_i that changes no force"},
      {"relative_singular_values", ident.relative_singular_values},
      {"null_directions", ident.null_directions}};
  if (ident.null_directions > 0) wl["identifiability"]["null_direction"] = ident.null_direction;
  wj["paper_w"] = stats_json(paper_stats);
  wj["paper_w"]["w"] = set.target_w;
  wj["fig4_w"] = stats_json(fig4_stats);
  wj["fig4_w"]["w"] = set.fig4_w;
  if (set.com_search) {
    nlohmann::json cj = {
        {"target_w", set.target_w}, {"tolerance", set.com_tolerance}, {"method", mass.method}};
    for (const auto& [name, value] : mass.kept) cj[name] = value;
    for (int k = 0; k < 2; ++k) {
      const ComFractionResult& r = *com[k];
      nlohmann::json j = {{"w_star_at_c_0", r.w_star_at_0},
                          {"w_star_at_c_1", r.w_star_at_1},
                          {"bisections", r.bisections},
                          {"evaluations", r.evaluations}};
      j["c"] = r.c ? nlohmann::json(*r.c) : nlohmann::json(nullptr);
      if (r.c) j["w_star_at_c"] = r.w_star_at_c;
      cj[criterion_name(kCriteria[k])] = j;
    }
    wj[mass.key + "_for_target"] = cj;
  }
  write_json_atomic((opt_dir / "w.json").string(), wj);
  write_json_atomic((opt_dir / "w_per_leg.json").string(), wl);
  for (int k = 0; k < 2; ++k) {
    const std::string name = criterion_name(kCriteria[k]);
    write_history_csv((hist_dir / ("history_" + name + ".csv")).string(), found[k].common_problem,
                      found[k].common);
    write_history_csv((hist_dir / ("history_per_leg_" + name + ".csv")).string(),
                      found[k].per_leg_problem, found[k].per_leg);
  }
  const nlohmann::json outputs = {{"w_json", (opt_dir / "w.json").string()},
                                  {"w_per_leg_json", (opt_dir / "w_per_leg.json").string()},
                                  {"deviation_csv", dev_dir.string()},
                                  {"history_csv", hist_dir.string()}};
  write_run_info(dev_dir.string(), info, {{"outputs", outputs}});
  write_run_info(hist_dir.string(), info, {{"outputs", outputs}});

  // Figures.
  ValidationLabels labels;
  labels.path = traj.label();
  if (machine->joints()[0].force_unit != "N") {
    labels.actuation = "Actuation torque (" + machine->joints()[0].force_unit + ")";
    labels.actuation_plural = "actuation torques";
  }
  if (set.scale == DeviationScale::LegPeak) {
    labels.deviation = "100 (f_model - f_prototype) / max |f_prototype,i|";
    labels.deviation_axis = "Deviation, % of the leg's peak";
  }
  plot_fig4(motion.times(), f_proto, f_model4, set.fig4_w, (fig_dir / "fig4").string(), labels);
  std::vector<WMark> marks;
  for (int k = 0; k < 2; ++k)
    marks.push_back({fmt::format("w* {}", criterion_name(kCriteria[k])), found[k].common.x[0],
                     found[k].common_stats.min, found[k].common_stats.max});
  marks.push_back({set.target_label, set.target_w, paper_stats.min, paper_stats.max});
  plot_fig5(grid_w, grid_min, grid_max, marks, (fig_dir / "fig5").string(), labels);
  plot_fig6(motion.times(), found[0].common_dev,
            fmt::format("the minimax w* = {:.4f} (range [{:.3f}, {:.3f}] %)", found[0].common.x[0],
                        found[0].common_stats.min, found[0].common_stats.max),
            (fig_dir / "fig6").string(), labels);
  plot_convergence({{"common w, minimax", &found[0].common},
                    {"common w, RMS", &found[1].common},
                    {"w per leg, minimax", &found[0].per_leg},
                    {"w per leg, RMS", &found[1].per_leg}},
                   "Best objective so far (%)", "NLopt convergence: the mass distribution factor w",
                   (fig_dir / "convergence_w").string());

  std::string out;
  for (int k = 0; k < 2; ++k) {
    const Found& f = found[k];
    out += fmt::format(
        "{:7s}: w* = {:.6f} (objective {:.4f} %, deviation [{:.4f}, {:.4f}] %, {} evaluations, "
        "{}, {:.2f} s); per leg w = [{}] (objective {:.4f} %, {} evaluations, {:.2f} s)\n",
        criterion_name(kCriteria[k]), f.common.x[0], f.common.objective, f.common_stats.min,
        f.common_stats.max, f.common.evaluations, f.common.stages.back().stopping_reason,
        f.common_s, fmt::join(fixed4(f.per_leg.x), ", "), f.per_leg.objective,
        f.per_leg.evaluations, f.per_leg_s);
    if (com[k])
      out += fmt::format(
          "{:7s}: leg centre-of-mass fraction giving w* = {}: {} ({} bisections, {:.2f} s)\n",
          criterion_name(kCriteria[k]), set.target_w,
          com[k]->c ? fmt::format("{:.6f}", *com[k]->c) : "none in [0, 1]", com[k]->bisections,
          com_s[k]);
  }
  if (ident.null_directions > 0)
    out += fmt::format(
        "one w per leg is not determined along {}: {} direction(s) of the w_i change no force "
        "(the last: [{}]); the per-leg optima are one point of a set of equal fits\n",
        traj.label(), ident.null_directions, fmt::join(fixed4(ident.null_direction), ", "));
  out += fmt::format(
      "wrote {}/ (fig4_forces.csv, fig5_range.csv, fig6_optimal.csv, run.json), {}, {}, "
      "{}/, figures fig4, fig5, fig6, convergence_w ({:.2f} s in all)\n",
      dev_dir.string(), (opt_dir / "w.json").string(), (opt_dir / "w_per_leg.json").string(),
      hist_dir.string(), seconds_since(t_start));
  return out;
}

}  // namespace pkmlab
