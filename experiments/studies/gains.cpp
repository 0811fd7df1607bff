#include "experiments/studies/gains.hpp"

#include <fmt/core.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/controllers/pd_gravity.hpp"
#include "core/controllers/ridc.hpp"
#include "core/errors.hpp"
#include "core/machines/prc3/simplified_model.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/tracking_io.hpp"
#include "solvers/tracking.hpp"

namespace pkmlab {

double metric_value(const ErrorExtrema& m, const std::string& metric) {
  if (metric == "e_max") return m.e_max;
  if (metric == "e_tol") return m.e_tol;
  if (metric == "edot_max") return m.edot_max;
  if (metric == "edot_tol") return m.edot_tol;
  throw Error("unknown metric '" + metric + "'; use e_max, e_tol, edot_max or edot_tol");
}

std::vector<std::string> GainStudy::constraint_names() const {
  std::vector<std::string> names;
  if (limits_.bandwidth_enforced) names.push_back("bandwidth");
  names.push_back("peak_force");
  names.push_back("closed_loop_failed");
  if (limits_.margin_enforced) names.push_back("margin");
  return names;
}

GainStudy::GainStudy(const SimulationConfig& cfg, const TomlTable& section,
                     double uncertainty_factor, std::vector<GainParameter> parameters,
                     GainObjective objective, MachineLimits limits)
    : scenario_(cfg),
      ctx_(scenario_.context(uncertainty_factor)),
      section_(section),
      spec_(read_controller(section)),
      name_(section.path()),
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
  section_.string("label", "");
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
  for (const GainParameter& p : params_) {
    if (!spec_.has_key(p.key))
      throw UnknownGainParameter(
          fmt::format("{}: '{}.{}' cannot be optimised: the '{}' controller's section has no "
                      "such key",
                      name_, name_, p.key, type_),
          name_ + "." + p.key);
    const std::optional<double> v = spec_.get(p.key);
    ref_values_.push_back(v ? v : spec_.effective(*ref, p.key));
  }
  (void)build(lo);
  rule_ = ref->bandwidth_rule();
  if (limits_.bandwidth_enforced && !ref->bandwidth_hz(bandwidth_context()))
    throw Error(fmt::format(
        "{}: the '{}' controller declares no bandwidth rule, so the bandwidth limit cannot "
        "constrain it; set optimise_gains.bandwidth_limit = false (and margin_limit = true for a "
        "sampled-data loop)",
        name_, type_));
  reference_ = evaluate(std::nullopt);
  if (!reference_.ok)
    throw Error(fmt::format(
        "{}: the closed loop with these gains (the reference of the objective) failed ({}): {}",
        name_, reference_.failure_kind, reference_.failure_message));
  ref_metric_ = metric_value(*reference_.metrics, objective_.metric);
  ref_ts_ = reference_.t_s_used;
  if (reference_.metrics->rotation)
    ref_rotation_ = metric_value(*reference_.metrics->rotation, objective_.metric);
  if (!(ref_metric_ > 0.0) || !(ref_ts_ > 0.0) || (ref_rotation_ && !(*ref_rotation_ > 0.0)))
    throw Error(fmt::format(
        "{}: the reference's {} = {}{} and t_s = {} must be positive to normalise the "
        "objective",
        name_, objective_.metric, ref_metric_,
        ref_rotation_ ? fmt::format(" (rotations {})", *ref_rotation_) : std::string(), ref_ts_));
  reference_.objective =
      1.0 + (ref_rotation_ ? objective_.rotation_weight : 0.0) + objective_.ts_weight;
}

std::unique_ptr<Controller> GainStudy::build(const std::optional<std::vector<double>>& x) const {
  if (!x) return build_controller(section_, spec_, ctx_);
  if (x->size() != params_.size())
    throw Error(fmt::format("{}: {} values for {} parameters", name_, x->size(), params_.size()));
  ControllerSpec spec = spec_;
  for (std::size_t i = 0; i < params_.size(); ++i) spec.set(params_[i].key, (*x)[i]);
  return build_controller(section_, spec, ctx_);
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
  ev.bandwidth_hz = c->bandwidth_hz(bandwidth_context());
  const TrackingOutcome o = scenario_.track(sim_, *c);
  ev.peak_force_N = peak_force(o.run);
  ev.ok = o.ok();
  ev.stability = o.stability;
  ev.margin = o.margin;
  if (ev.ok) {
    ev.metrics = o.metrics;
    ev.t_s_used = o.metrics->t_s.value_or(scenario_.options().t_end);
    if (!ev.stable()) {  // the metrics measure an oscillation: penalised like a failure
      ev.failure_kind = verdict_name(o.stability.verdict);
      ev.failure_message = o.stability.reason;
      ev.objective = objective_.failure_penalty;
    } else {
      ev.objective = 0.0;  // the reference itself (normalised afterwards)
      if (ref_metric_ > 0.0) {
        ev.objective = metric_value(*o.metrics, objective_.metric) / ref_metric_ +
                       objective_.ts_weight * ev.t_s_used / ref_ts_;
        if (ref_rotation_)
          ev.objective += objective_.rotation_weight *
                          metric_value(*o.metrics->rotation, objective_.metric) / *ref_rotation_;
      }
    }
  } else {
    ev.failure_kind = o.failure_kind();
    ev.failure_message = o.failure_message();
    ev.objective = objective_.failure_penalty;
  }
  ev.constraints.clear();
  if (limits_.bandwidth_enforced)
    ev.constraints.push_back(ev.bandwidth_hz.value() / limits_.bandwidth_limit_hz() - 1.0);
  ev.constraints.push_back(ev.peak_force_N / limits_.force_limit_N - 1.0);
  ev.constraints.push_back(ev.ok && ev.stable() ? -1.0 : 1.0);
  if (limits_.margin_enforced)  // no margin computed counts as violated
    ev.constraints.push_back(ev.margin.computed
                                 ? ev.margin.spectral_radius /
                                           (ev.margin.radius_limit * (1.0 - limits_.margin_min)) -
                                       1.0
                                 : 1.0);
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
                             paper.bandwidth_hz.value_or(NAN), lim.bandwidth_limit_hz());
  if (paper.peak_force_N > lim.force_limit_N * (1 + lim.constraint_tol))
    why_paper +=
        fmt::format("{}its peak force {:.2f} N exceeds the limit {:.2f} N",
                    why_paper.empty() ? "" : " and ", paper.peak_force_N, lim.force_limit_N);
  if (!paper.stable())
    why_paper += fmt::format(
        "{}its loop is a {} ({})", why_paper.empty() ? "" : " and ",
        paper.stability.verdict == Verdict::LimitCycle ? "limit cycle" : "diverging loop",
        paper.stability.reason);
  if (lim.margin_enforced && paper.constraints.back() > lim.constraint_tol)
    why_paper += fmt::format("{}its sampled-data margin's spectral radius {:.4f} exceeds {:.4f}",
                             why_paper.empty() ? "" : " and ", paper.margin.spectral_radius,
                             paper.margin.radius_limit * (1.0 - lim.margin_min));
  if (!best_feasible) return "no feasible point was found: every evaluation violated a constraint";
  // "<metric> B mm against P mm" (and the rotations' in mrad).
  const auto compared = [&] {
    std::string t = fmt::format("{} {:.4f} mm against {:.4f} mm", metric,
                                1e3 * metric_value(*best.metrics, metric),
                                1e3 * metric_value(*paper.metrics, metric));
    if (best.metrics->rotation && paper.metrics->rotation)
      t += fmt::format(", rotations {:.4f} mrad against {:.4f} mrad",
                       1e3 * metric_value(*best.metrics->rotation, metric),
                       1e3 * metric_value(*paper.metrics->rotation, metric));
    return t;
  };
  if (!paper_feasible) {
    if (best.objective < paper.objective)
      return fmt::format(
          "improves on the {}, which moreover violate the machine's limits ({}): "
          "J = {:.4f} against {:.4f} ({}, t_s {:.3f} s against {:.3f} s)",
          ref_label_, why_paper, best.objective, paper.objective, compared(), best.t_s_used,
          paper.t_s_used);
    return fmt::format(
        "does not improve on the {}, because those violate the machine's limits "
        "({}): the best feasible point has J = {:.4f} against the {} {:.4f} ({}); the gap is "
        "the price of respecting the limits",
        ref_label_, why_paper, best.objective, owner_label(), paper.objective, compared());
  }
  if (best.objective < paper.objective)
    return fmt::format(
        "improves on the {}: J = {:.4f} against {:.4f} ({}, t_s {:.3f} s against {:.3f} s)",
        ref_label_, best.objective, paper.objective, compared(), best.t_s_used, paper.t_s_used);
  return fmt::format(
      "does not improve on the {} within the budget: the best feasible J = {:.4f} "
      "against the {} {:.4f} (the {} are feasible; a larger budget or another "
      "start may find better)",
      ref_label_, best.objective, owner_label(), paper.objective, ref_label_);
}

}  // namespace pkmlab
