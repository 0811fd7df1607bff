// Fig. 15 over a set of trajectories and controller models: w* per case and trajectory, its
// static and dynamic parts, and the robust w (workspace_w.hpp).
#include "experiments/studies/workspace_w.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/trajectories/circle.hpp"
#include "core/trajectories/hold.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/stopwatch.hpp"
#include "experiments/studies/workspace_w_internal.hpp"

namespace pkmlab {

namespace fs = std::filesystem;
using workspace_w::Circle;
using workspace_w::Member;

namespace {

// w* this close to 0 or 1 is on the bound: the resolution of the local search (LN_COBYLA from a
// grid point, xtol 1e-3 of the box, which stops within a few of its steps of a bound).
constexpr double kBoundTolerance = 0.01;

// The peaks of what the circle asks of the true prototype (workspace_w::Circle), sampled at
// 1 ms over [0, t_end].
void motion_demand(const Machine& m, const Trajectory& traj, double t_end, Circle& c) {
  auto s = m.create_state();
  RigidBodyDynamics rb, rb0;
  const int n = static_cast<int>(std::lround(t_end / 1e-3));
  for (int k = 0; k <= n; ++k) {
    const TrajectoryPoint p = traj.sample(1e-3 * k);
    m.kinematics(p.p, *s);
    m.prototype_dynamics(*s, p.v, rb);
    m.prototype_dynamics(*s, Vec3::Zero(), rb0);
    c.peak_speed = std::max(c.peak_speed, p.v.norm());
    c.peak_acceleration = std::max(c.peak_acceleration, p.a.norm());
    c.peak_inertial = std::max(c.peak_inertial,
                               joint_forces(*s, mul(rb.M, p.a) + rb.h - rb0.h).cwiseAbs().maxCoeff());
    c.peak_gravity = std::max(c.peak_gravity, joint_forces(*s, rb0.h).cwiseAbs().maxCoeff());
  }
}

// `pkmlab identify`'s result beside w*, when it is there (an optional input).
nlohmann::json read_identification(const fs::path& results) {
  const fs::path rel = fs::path("identification") / "identification.json";
  const fs::path file = results / rel;
  nlohmann::json out = {{"file", rel.string()}, {"present", false}};
  const std::optional<nlohmann::json> read = read_json_input_if_present(file.string());
  if (!read) return out;
  const nlohmann::json& j = *read;
  out["present"] = true;
  nlohmann::json cases = nlohmann::json::object();
  if (j.contains("cases") && j.at("cases").is_object())
    for (const auto& [key, c] : j.at("cases").items()) {
      nlohmann::json e = nlohmann::json::object();
      if (c.contains("label")) e["label"] = c.at("label");
      for (const char* k : {"best_fit_w_absolute", "best_fit_w_validation_rms"})
        if (c.contains(k) && c.at(k).is_number()) e[k] = c.at(k);
      if (c.contains("base") && c.at("base").is_object() && c.at("base").contains("implied_w") &&
          c.at("base").at("implied_w").is_number())
        e["base_implied_w"] = c.at("base").at("implied_w");
      cases[key] = e;
    }
  out["cases"] = cases;
  return out;
}

}  // namespace

std::string run_workspace_w_study(const TomlTable& root, const std::string& config_file,
                                  const std::string& results, const std::string& command_line) {
  const auto t0 = Clock::now();
  const WorkspaceWConfig c = read_workspace_w_config(root);
  workspace_w::Study st;
  st.config = &c;
  st.machine = c.cfg.machine.machine;
  const Machine& truth = *st.machine;
  st.cases = make_model_cases(truth, c.factors, c.draws, c.spread, c.case_seed);
  const MassDistributionInfo md = truth.mass_distribution();
  st.prototype_c_parameter = md.parameter;
  st.prototype_c = truth.parameters()[md.parameter];
  const Vec3 up = -truth.gravity().normalized();
  for (const WorkspaceCircle& at : c.circles) {
    Circle k;
    k.at = at;
    k.circle = std::make_unique<Scenario>(
        c.cfg, std::make_unique<CircleTrajectory>(at.centre, c.radius, at.speed, up,
                                                  c.cfg.sim.t_end, c.travel));
    k.hold = std::make_unique<Scenario>(
        c.cfg, std::make_unique<HoldTrajectory>(at.centre, c.cfg.sim.t_end));
    motion_demand(truth, k.circle->trajectory(), c.cfg.sim.t_end, k);
    st.circles.push_back(std::move(k));
  }
  std::vector<MachinePtr> models;
  for (const ModelCase& mc : st.cases) models.push_back(case_model(truth, mc));

  ClosedLoopSimulator sim;
  auto track = [&](const Scenario& sc, std::size_t ci, double w) {
    ControllerContext ctx = sc.context(1.0);
    ctx.model = models[ci]->with_parameter("model.mass_factor_w", w);
    const auto ctl = build_controller(*c.controller, *c.spec, ctx);
    TrackingOutcome o = sc.track(sim, *ctl);
    ++st.runs;
    if (!o.ok())
      throw Error(fmt::format("{} ({}) at the controller's w = {} failed ({}): {}",
                              sc.trajectory().label(), st.cases[ci].label, w, o.failure_kind(),
                              o.failure_message()));
    return o;
  };
  // The circle's e_max and its dynamic part at w (mm).
  auto circle_at = [&](const Member& m, double w) {
    const TrackingOutcome o = track(*st.circles[m.circle_index].circle, m.case_index, w);
    const Vec3 es = m.a_mm + m.b_mm * w;
    const double from = o.metrics->t_s.value_or(-std::numeric_limits<double>::infinity());
    double dyn = 0;
    for (const Sample& s : o.run.samples)
      if (s.t >= from) dyn = std::max(dyn, (1e3 * s.e - es).cwiseAbs().maxCoeff());
    return std::pair<double, double>{1e3 * o.metrics->e_max, dyn};
  };

  for (int j = 0; j < c.points; ++j)
    st.grid.push_back(static_cast<double>(j) / static_cast<double>(c.points - 1));
  // The static part: the holds at w = 0, 1/2, 1 (their forced responses' last error: the loop's
  // equilibrium).
  const auto t_sweep = Clock::now();
  for (std::size_t ci = 0; ci < st.cases.size(); ++ci)
    for (std::size_t k = 0; k < st.circles.size(); ++k) {
      Member m;
      m.case_index = ci;
      m.circle_index = k;
      std::array<Vec3, 3> e;
      const std::array<double, 3> ws = {0.0, 0.5, 1.0};
      for (std::size_t i = 0; i < 3; ++i) {
        const TrackingOutcome o = track(*st.circles[k].hold, ci, ws[i]);
        e[i] = 1e3 * o.forced->samples.back().e;
        m.hold_e_max_mm[i] = 1e3 * o.metrics->e_max;
      }
      m.a_mm = e[0];
      m.b_mm = e[2] - e[0];
      m.affinity_mm = (e[1] - 0.5 * (e[0] + e[2])).cwiseAbs().maxCoeff();
      m.static_min = minimise_affine_max_abs(m.a_mm, m.b_mm);
      for (double w : st.grid) {
        const auto [em, dyn] = circle_at(m, w);
        m.e_mm.push_back(em);
        m.dynamic_mm.push_back(dyn);
        m.static_mm.push_back((m.a_mm + m.b_mm * w).cwiseAbs().maxCoeff());
      }
      st.members.push_back(std::move(m));
    }
  const double sweep_s = seconds_since(t_sweep);

  // w* from each member's best grid point.
  const auto t_opt = Clock::now();
  for (Member& m : st.members) {
    const std::size_t best =
        static_cast<std::size_t>(std::min_element(m.e_mm.begin(), m.e_mm.end()) - m.e_mm.begin());
    std::vector<std::array<double, 3>> hist;  // w, e_max, dynamic
    OptProblem p;
    p.parameters = {{"w", 0.0, 1.0}};
    p.evaluate = [&](const std::vector<double>& x) {
      const auto [em, dyn] = circle_at(m, x[0]);
      hist.push_back({x[0], em, dyn});
      return OptValues{em, {}};
    };
    std::vector<OptStage> stages = c.per;
    for (OptStage& s : stages)
      if (!s.x0) s.x0 = std::vector<double>{st.grid[best]};
    const OptResult r = optimise(p, stages, c.seed);
    const auto& h = hist[static_cast<std::size_t>(r.best_index - 1)];
    if (m.e_mm[best] <= h[1]) {
      m.w_star = st.grid[best];
      m.e_star_mm = m.e_mm[best];
      m.dynamic_star_mm = m.dynamic_mm[best];
    } else {
      m.w_star = h[0];
      m.e_star_mm = h[1];
      m.dynamic_star_mm = h[2];
    }
    m.static_star_mm = (m.a_mm + m.b_mm * m.w_star).cwiseAbs().maxCoeff();
    m.evaluations = r.evaluations;
    m.place = classify_optimum(st.grid, m.e_mm, m.w_star, kBoundTolerance);
    m.reason = optimum_reason(m.place, m.w_star, m.static_min.w);
  }
  const double wstar_s = seconds_since(t_opt);

  // The robust w over every case and trajectory: the worst e_max, then the mean within the
  // tolerance of the best worst.
  const auto t_rob = Clock::now();
  const double n_members = static_cast<double>(st.members.size());
  auto over_set = [&](double w, double& worst, double& mean) {
    worst = 0;
    mean = 0;
    for (const Member& m : st.members) {
      const double e = circle_at(m, w).first;
      worst = std::max(worst, e);
      mean += e / n_members;
    }
  };
  std::vector<double> grid_worst(st.grid.size(), 0.0), grid_mean(st.grid.size(), 0.0);
  for (std::size_t j = 0; j < st.grid.size(); ++j)
    for (const Member& m : st.members) {
      grid_worst[j] = std::max(grid_worst[j], m.e_mm[j]);
      grid_mean[j] += m.e_mm[j] / n_members;
    }
  const std::size_t jb = static_cast<std::size_t>(
      std::min_element(grid_worst.begin(), grid_worst.end()) - grid_worst.begin());
  workspace_w::Robust& rb = st.robust;
  OptProblem pw;
  pw.parameters = {{"w", 0.0, 1.0}};
  std::vector<std::pair<double, double>> worst_mean;
  pw.evaluate = [&](const std::vector<double>& x) {
    double wo = 0, me = 0;
    over_set(x[0], wo, me);
    worst_mean.emplace_back(wo, me);
    return OptValues{wo, {}};
  };
  std::vector<OptStage> stw = c.worst;
  for (OptStage& s : stw)
    if (!s.x0) s.x0 = std::vector<double>{st.grid[jb]};
  const OptResult rw = optimise(pw, stw, c.seed);
  rb.worst_evaluations = rw.evaluations;
  rb.w_worst = rw.x[0];
  rb.worst_min = rw.objective;
  double mean_at = worst_mean[static_cast<std::size_t>(rw.best_index - 1)].second;
  if (grid_worst[jb] <= rb.worst_min) {
    rb.w_worst = st.grid[jb];
    rb.worst_min = grid_worst[jb];
    mean_at = grid_mean[jb];
  }
  rb.w = rb.w_worst;
  rb.worst = rb.worst_min;
  rb.mean = mean_at;
  if (c.mean_evaluations > 0) {
    OptProblem pm;
    pm.parameters = {{"w", 0.0, 1.0}};
    pm.constraint_names = {"worst_over_best_worst_minus_1_minus_tol"};
    std::vector<std::pair<double, double>> wm;
    pm.evaluate = [&](const std::vector<double>& x) {
      double wo = 0, me = 0;
      over_set(x[0], wo, me);
      wm.emplace_back(wo, me);
      return OptValues{me, {wo / rb.worst_min - 1.0 - c.tolerance}};
    };
    OptStage s = make_stage("LN_COBYLA", c.mean_evaluations, 1e-4, 0.05);
    s.x0 = std::vector<double>{rb.w_worst};
    const OptResult rm = optimise(pm, {s}, c.seed);
    rb.mean_evaluations = rm.evaluations;
    if (rm.feasible && rm.objective < rb.mean) {
      rb.w = rm.x[0];
      rb.mean = rm.objective;
      rb.worst = wm[static_cast<std::size_t>(rm.best_index - 1)].first;
    }
  }
  rb.paper_w = truth.parameters()["model.mass_factor_w"];
  over_set(rb.paper_w, rb.paper_worst, rb.paper_mean);
  const double robust_s = seconds_since(t_rob);

  st.identification = read_identification(fs::path(results));
  workspace_w::write_outputs(st, results, root, config_file, command_line);

  const auto [wmin, wmax] =
      std::minmax_element(st.members.begin(), st.members.end(),
                          [](const Member& a, const Member& b) { return a.w_star < b.w_star; });
  const auto interior = std::count_if(st.members.begin(), st.members.end(), [](const Member& m) {
    return m.place.place == OptimumPlace::Interior;
  });
  return fmt::format(
      "{} cases x {} {}s (radius {} m; {} centres x {} speeds) = {} pairs; Fig. 15 on {} points "
      "with the holds ({:.1f} s), w* in [{:.3f}, {:.3f}], {} interior ({:.1f} s); robust w = "
      "{:.4f}: worst e_max {:.4f} mm, mean {:.4f} mm (the model's w = {}: worst {:.4f} mm) "
      "({:.1f} s); identification {}; {} closed-loop runs, {:.1f} s in all\n"
      "wrote {}/ and figures fig15_workspace, w_static_dynamic, w_star_map\n",
      st.cases.size(), st.circles.size(), c.kind, c.radius, st.circles.size() / c.speeds.size(),
      c.speeds.size(), st.members.size(), c.points, sweep_s, wmin->w_star, wmax->w_star, interior,
      wstar_s, rb.w, rb.worst, rb.mean, rb.paper_w, rb.paper_worst, robust_s,
      st.identification.at("present").get<bool>() ? "read" : "absent", st.runs, seconds_since(t0),
      (fs::path(results) / c.folder).string());
}

}  // namespace pkmlab
