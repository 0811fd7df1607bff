#include "experiments/gain_optimisation.hpp"

#include <fmt/core.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/controllers/pd_gravity.hpp"
#include "core/controllers/ridc.hpp"
#include "core/errors.hpp"
#include "core/simplified_model.hpp"
#include "experiments/io.hpp"
#include "experiments/tracking_io.hpp"
#include "solvers/tracking.hpp"

namespace pkmlab {

namespace {

constexpr double kTwoPi = 2.0 * kPi;

// max over `samples` points of Eq. 21 in [0, t_end] of fn(kinematic state, desired point).
template <class F>
double max_along(const ControllerModel& cm, const Trajectory& traj, double t_end, int samples,
                 F&& fn) {
  if (samples < 2)
    throw ParameterError("optimise_gains.bandwidth_samples", samples, "must be >= 2");
  double best = -INFINITY;
  KinematicState s;
  for (int k = 0; k < samples; ++k) {
    const double t = t_end * k / (samples - 1);
    const TrajectoryPoint pt = traj.sample(t);
    compute_kinematics(*cm.geom, pt.p, s);
    best = std::max(best, fn(s, pt));
  }
  return best;
}

}  // namespace

namespace {

// The largest |eigenvalue| of the error loop e'' + D e' + S e = 0 (S, D per unit mass).
double max_pole(const Mat3& S, const Mat3& D) {
  Mat6 A = Mat6::Zero();
  A.topRightCorner<3, 3>() = Mat3::Identity();
  A.bottomLeftCorner<3, 3>() = -S;
  A.bottomRightCorner<3, 3>() = -D;
  return Eigen::EigenSolver<Mat6>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

// The same for a scalar loop e'' + d e' + k e = 0 (per axis), in closed form: a repeated root
// at zeta = 1 is exact here, where an eigensolver would perturb it by sqrt(machine epsilon).
double max_pole(double k, double d) {
  const double disc = d * d - 4.0 * k;
  if (disc <= 0.0) return std::sqrt(k);  // complex pair (or double root) of modulus sqrt(k)
  return 0.5 * (std::abs(d) + std::sqrt(disc));
}

}  // namespace

double loop_bandwidth_hz(const Controller& c, const ControllerModel& cm, const Trajectory& traj,
                         double t_end, int samples) {
  if (const auto* idc = dynamic_cast<const InverseDynamicsController*>(&c))
    return max_pole(idc->gains().kp(), idc->gains().kd()) / kTwoPi;
  if (const auto* ridc = dynamic_cast<const RobustInverseDynamicsController*>(&c)) {
    // In the boundary layer r = (rho_0 / eps) B^T Q E = g (Q_21 e + Q_22 e'); with scalar gains
    // the blocks of Q are q_21 I and q_22 I.
    const RidcParams& p = ridc->params();
    const double g = ridc->rho(Vec6::Zero()) / p.eps;
    return max_pole(p.pd.kp() + g * ridc->Q()(3, 0), p.pd.kd() + g * ridc->Q()(3, 3)) / kTwoPi;
  }
  if (const auto* pb = dynamic_cast<const PassivityBasedRobustController*>(&c)) {
    // M r' + (C + K_eff) r = 0 with r = e' + Lambda e: the poles are -Lambda and those of
    // M^-1 (C + K_eff), K_eff = K I + (d / eps) Y Y^T (the robust term in its boundary layer).
    const PbrcParams& p = pb->params();
    const double fastest = max_along(
        cm, traj, t_end, samples, [&](const KinematicState& s, const TrajectoryPoint& pt) {
          TaskSpaceDynamics d;
          task_space_dynamics(*cm.geom, cm.model, s, pt.v, d);
          const Mat3 Y = regressor(*cm.geom, cm.model, s, pt.v, pt.a, pt.v);
          const Mat3 k_eff = p.K * Mat3::Identity() + (p.d / p.eps) * Y * Y.transpose();
          const Mat3 Minv = d.M.inverse();
          const Mat3 G = Minv * (d.C + k_eff);
          return max_pole(p.Lambda * G, p.Lambda * Mat3::Identity() + G);
        });
    return fastest / kTwoPi;
  }
  if (const auto* pd = dynamic_cast<const PdGravityController*>(&c)) {
    const double fastest = max_along(
        cm, traj, t_end, samples, [&](const KinematicState& s, const TrajectoryPoint& pt) {
          TaskSpaceDynamics d;
          task_space_dynamics(*cm.geom, cm.model, s, pt.v, d);
          const Mat3 Minv = d.M.inverse();
          return max_pole(pd->gains().kp * Minv, pd->gains().kd * Minv);
        });
    return fastest / kTwoPi;
  }
  throw Error("loop bandwidth: no rule for controller '" + c.name() + "'");
}

std::string bandwidth_rule(const Controller& c) {
  const std::string name = c.name();
  if (name == "idc")
    return "the fastest pole of e'' + K_D e' + K_P e = 0: omega_n for zeta <= 1 (the paper's "
           "rule), omega_n (zeta + sqrt(zeta^2 - 1)) above";
  if (name == "ridc")
    return "the fastest pole of e'' + (K_D + g Q_22) e' + (K_P + g Q_21) e = 0, g = rho_0 / eps: "
           "the PD loop with the robust term r = g B^T Q E of its boundary layer";
  if (name == "pbrc")
    return "the fastest pole of M r' + (C + K_eff) r = 0, r = e' + Lambda e, along Eq. 21: "
           "max(Lambda, max_t |eig(M^-1 (C + K_eff))|), K_eff = K I + (d / eps) Y Y^T with the "
           "robust term in its boundary layer";
  if (name == "pd_gravity") return "the fastest pole of M e'' + K_d e' + K_p e = 0 along Eq. 21";
  return "none";
}

std::optional<double> controller_parameter(const Controller& c, const std::string& key) {
  auto pd_key = [&](const IdcGains& g) -> std::optional<double> {
    if (key == "omega_n_hz") return g.omega_n / kTwoPi;
    if (key == "zeta") return g.zeta;
    return std::nullopt;
  };
  if (const auto* idc = dynamic_cast<const InverseDynamicsController*>(&c))
    return pd_key(idc->gains());
  if (const auto* ridc = dynamic_cast<const RobustInverseDynamicsController*>(&c)) {
    const RidcParams& p = ridc->params();
    if (key == "X_M") return p.bounds.X_M;
    if (key == "alpha") return p.bounds.alpha;
    if (key == "M_M") return p.bounds.M_M;
    if (key == "Phi") return p.bounds.Phi;
    if (key == "eps") return p.eps;
    if (key == "P_scale") return p.P_scale;
    return pd_key(p.pd);
  }
  if (const auto* pb = dynamic_cast<const PassivityBasedRobustController*>(&c)) {
    const PbrcParams& p = pb->params();
    if (key == "K") return p.K;
    if (key == "Lambda") return p.Lambda;
    if (key == "d") return p.d;
    if (key == "eps") return p.eps;
    return std::nullopt;
  }
  if (const auto* pd = dynamic_cast<const PdGravityController*>(&c)) {
    if (key == "kp") return pd->gains().kp;
    if (key == "kd") return pd->gains().kd;
  }
  return std::nullopt;
}

double metric_value(const Table2Metrics& m, const std::string& metric) {
  if (metric == "e_max") return m.e_max;
  if (metric == "e_tol") return m.e_tol;
  if (metric == "edot_max") return m.edot_max;
  if (metric == "edot_tol") return m.edot_tol;
  throw Error("unknown metric '" + metric + "'; use e_max, e_tol, edot_max or edot_tol");
}

std::vector<std::string> GainStudy::constraint_names() const {
  if (limits_.bandwidth_enforced) return {"bandwidth", "peak_force", "closed_loop_failed"};
  return {"peak_force", "closed_loop_failed"};
}

GainStudy::GainStudy(const SimulationConfig& cfg, Section section, std::string section_name,
                     double uncertainty_factor, std::vector<GainParameter> parameters,
                     GainObjective objective, MachineLimits limits)
    : cfg_(cfg),
      geom_(Geometry::make(cfg.machine.machine)),
      traj_(geom_.h0()),
      section_(std::move(section)),
      name_(std::move(section_name)),
      params_(std::move(parameters)),
      objective_(std::move(objective)),
      limits_(limits) {
  if (params_.empty()) throw Error(name_ + ": no parameters to optimise");
  metric_value(Table2Metrics{}, objective_.metric);  // refuses an unknown metric
  if (!(objective_.ts_weight >= 0.0) || !std::isfinite(objective_.ts_weight))
    throw ParameterError("optimise_gains.ts_weight", objective_.ts_weight, "must be >= 0");
  if (!(limits_.force_limit_N > 0.0))
    throw ParameterError("optimise_gains.force_limit_N", limits_.force_limit_N, "must be positive");
  if (!(limits_.bandwidth_limit_hz() > 0.0))
    throw ParameterError("optimise_gains.bandwidth_fraction", limits_.bandwidth_fraction,
                         "the bandwidth limit must be positive");
  plant_ = make_plant(cfg_, geom_);
  ctx_ = ControllerContext{&geom_, controller_model(cfg_, geom_, uncertainty_factor),
                           cfg_.machine.prototype, &traj_, cfg_.sim.t_end};
  // Reference values of the parameters: the section's own, where it sets them.
  for (const GainParameter& p : params_)
    if (!(p.lower < p.upper) || (p.log_scale && !(p.lower > 0.0)))
      throw ParameterError(name_ + "." + p.key + ".lower", p.lower,
                           "bounds must satisfy lower < upper (and lower > 0 on a log scale)");
  // Bad keys are refused now: the reference and a controller at the lower bounds.
  std::vector<double> lo;
  for (const GainParameter& p : params_) lo.push_back(p.lower);
  const auto ref = build(std::nullopt);
  type_ = ref->name();
  const TomlTable doc = TomlTable::parse(document(std::nullopt), name_);
  for (const GainParameter& p : params_)
    ref_values_.push_back(doc.contains(p.key) ? std::optional<double>(doc.number(p.key))
                                              : controller_parameter(*ref, p.key));
  try {
    (void)build(lo);
  } catch (const ConfigError& e) {
    if (e.reason() != "unknown key") throw;
    throw UnknownGainParameter(
        fmt::format("{}: '{}' cannot be optimised: the '{}' controller's section has no such key",
                    name_, e.field(), type_),
        e.field());
  }
  rule_ = bandwidth_rule(*ref);
  reference_ = evaluate(std::nullopt);
  if (!reference_.ok)
    throw Error(fmt::format(
        "{}: the closed loop with these gains (the reference of the objective) failed ({}): {}",
        name_, reference_.failure_kind, reference_.failure_message));
  ref_metric_ = metric_value(*reference_.metrics, objective_.metric);
  ref_ts_ = reference_.t_s_used;
  if (!(ref_metric_ > 0.0) || !(ref_ts_ > 0.0))
    throw Error(
        fmt::format("{}: the reference's {} = {} and t_s = {} must be positive to "
                    "normalise the objective",
                    name_, objective_.metric, ref_metric_, ref_ts_));
  reference_.objective = 1.0 + objective_.ts_weight;
}

// The section as a TOML document, the parameters set to x.
std::string GainStudy::document(const std::optional<std::vector<double>>& x) const {
  std::string doc;
  for (const auto& [k, v] : section_) {
    const bool overridden =
        x && std::any_of(params_.begin(), params_.end(), [&](const auto& p) { return p.key == k; });
    if (!overridden) doc += "\"" + k + "\" = " + v + "\n";
  }
  if (x) {
    if (x->size() != params_.size())
      throw Error(fmt::format("{}: {} values for {} parameters", name_, x->size(), params_.size()));
    for (std::size_t i = 0; i < params_.size(); ++i)
      doc += "\"" + params_[i].key + "\" = " + format_double((*x)[i]) + "\n";
  }
  return doc;
}

std::unique_ptr<Controller> GainStudy::build(const std::optional<std::vector<double>>& x) const {
  std::string label = name_;
  if (x)
    for (std::size_t i = 0; i < params_.size() && i < x->size(); ++i)
      label += (i ? ", " : " with ") + params_[i].key + " = " + format_double((*x)[i]);
  const TomlTable sec = TomlTable::parse(document(x), label);
  sec.string("label", "");
  auto c = make_controller(sec, ctx_);
  sec.finish();  // a parameter key the factory does not know
  return c;
}

std::unique_ptr<Controller> GainStudy::make(const std::vector<double>& x) const { return build(x); }

GainEvaluation GainStudy::evaluate(const std::optional<std::vector<double>>& x) {
  GainEvaluation ev;
  if (x) {
    ev.x = *x;
  } else {
    for (const auto& v : ref_values_) ev.x.push_back(v.value_or(NAN));
  }
  const auto c = build(x);
  ev.bandwidth_hz =
      loop_bandwidth_hz(*c, ctx_.model, traj_, cfg_.sim.t_end, limits_.bandwidth_samples);
  const TrackingOutcome o = run_tracking(sim_, *plant_, *c, traj_, cfg_.sim, cfg_.forced_lead_s,
                                         MetricsOptions{cfg_.settle_fraction});
  ev.peak_force_N = peak_force(o.run);
  ev.ok = o.ok();
  if (ev.ok) {
    ev.metrics = o.metrics;
    ev.t_s_used = o.metrics->t_s.value_or(cfg_.sim.t_end);
    ev.objective = ref_metric_ > 0.0 ? metric_value(*o.metrics, objective_.metric) / ref_metric_ +
                                           objective_.ts_weight * ev.t_s_used / ref_ts_
                                     : 0.0;  // the reference itself (normalised afterwards)
  } else {
    ev.failure_kind = o.failure_kind();
    ev.failure_message = o.failure_message();
    ev.objective = objective_.failure_penalty;
  }
  ev.constraints.clear();
  if (limits_.bandwidth_enforced)
    ev.constraints.push_back(ev.bandwidth_hz / limits_.bandwidth_limit_hz() - 1.0);
  ev.constraints.push_back(ev.peak_force_N / limits_.force_limit_N - 1.0);
  ev.constraints.push_back(ev.ok ? -1.0 : 1.0);
  return ev;
}

OptProblem GainStudy::problem() {
  OptProblem p;
  for (const GainParameter& g : params_)
    p.parameters.push_back({g.key, g.lower, g.upper, g.log_scale});
  p.constraint_names = constraint_names();
  p.constraint_tol = limits_.constraint_tol;
  p.evaluate = [this](const std::vector<double>& x) {
    evals_.push_back(evaluate(x));
    return OptValues{evals_.back().objective, evals_.back().constraints};
  };
  return p;
}

// Why the optimum is or is not better than the paper's gains, in words (with the numbers).
bool GainStudy::feasible(const GainEvaluation& e) const {
  return std::all_of(e.constraints.begin(), e.constraints.end(),
                     [&](double v) { return v <= limits_.constraint_tol; });
}

std::string GainStudy::verdict(const GainEvaluation& best) const {
  const MachineLimits& lim = limits_;
  const GainEvaluation& paper = reference_;
  const std::string& metric = objective_.metric;
  const bool paper_feasible = feasible(paper);
  const bool best_feasible = feasible(best);
  std::string why_paper;
  if (lim.bandwidth_enforced && paper.constraints.front() > lim.constraint_tol)
    why_paper += fmt::format("its loop bandwidth {:.3f} Hz exceeds the limit {:.3f} Hz",
                             paper.bandwidth_hz, lim.bandwidth_limit_hz());
  if (paper.peak_force_N > lim.force_limit_N * (1 + lim.constraint_tol))
    why_paper +=
        fmt::format("{}its peak force {:.2f} N exceeds the limit {:.2f} N",
                    why_paper.empty() ? "" : " and ", paper.peak_force_N, lim.force_limit_N);
  const double pm = 1e3 * metric_value(*paper.metrics, metric);
  if (!best_feasible) return "no feasible point was found: every evaluation violated a constraint";
  const double bm = 1e3 * metric_value(*best.metrics, metric);
  if (!paper_feasible) {
    if (best.objective < paper.objective)
      return fmt::format(
          "improves on the paper's gains, which moreover violate the machine's limits ({}): "
          "J = {:.4f} against {:.4f} ({} {:.4f} mm against {:.4f} mm, t_s {:.3f} s against "
          "{:.3f} s)",
          why_paper, best.objective, paper.objective, metric, bm, pm, best.t_s_used,
          paper.t_s_used);
    return fmt::format(
        "does not improve on the paper's gains, because those violate the machine's limits "
        "({}): the best feasible point has J = {:.4f} against the paper's {:.4f} ({} {:.4f} mm "
        "against {:.4f} mm); the gap is the price of respecting the limits",
        why_paper, best.objective, paper.objective, metric, bm, pm);
  }
  if (best.objective < paper.objective)
    return fmt::format(
        "improves on the paper's gains: J = {:.4f} against {:.4f} ({} {:.4f} mm against {:.4f} "
        "mm, t_s {:.3f} s against {:.3f} s)",
        best.objective, paper.objective, metric, bm, pm, best.t_s_used, paper.t_s_used);
  return fmt::format(
      "does not improve on the paper's gains within the budget: the best feasible J = {:.4f} "
      "against the paper's {:.4f} (the paper's gains are feasible; a larger budget or another "
      "start may find better)",
      best.objective, paper.objective);
}

}  // namespace pkmlab
