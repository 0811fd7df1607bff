#include "experiments/studies/validation.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace pkmlab {

ValidationMotion::ValidationMotion(MachinePtr prototype, const Trajectory& traj, double rate_hz,
                                   DeviationScale scale)
    : prototype_(std::move(prototype)), scale_(scale) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw ParameterError("validation.rate_hz", rate_hz,
                         "must be a positive number of samples per second");
  const auto n = static_cast<long>(std::llround(traj.duration() * rate_hz));
  if (n < 1)
    throw ParameterError("validation.rate_hz", rate_hz,
                         "gives fewer than 2 samples over the trajectory");
  const auto count = static_cast<std::size_t>(n) + 1;
  const int nq = prototype_->nq();
  leg_peak_ = JointVector::Zero(nq);
  t_.reserve(count);
  s_.reserve(count);
  v_.reserve(count);
  a_.reserve(count);
  f_proto_.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    const TrajectoryPoint pt = traj.sample(t);
    s_.push_back(prototype_->create_state());
    prototype_->kinematics(pt.p, *s_.back());
    prototype_->check_joint_limits(*s_.back());
    const JointVector f = prototype_->prototype_inverse_dynamics(*s_.back(), pt.v, pt.a);
    for (int i = 0; i < nq; ++i)
      if (!std::isfinite(f(i)) ||
          (scale_ == DeviationScale::Instantaneous && !(std::abs(f(i)) > 0.0)))
        throw Error("model validation: the prototype's force f" + std::to_string(i + 1) + " is " +
                    ParameterError::format_value(f(i)) +
                    " N at t = " + ParameterError::format_value(t) +
                    " s; the percent deviation is not defined there");
    t_.push_back(t);
    v_.push_back(pt.v);
    a_.push_back(pt.a);
    f_proto_.push_back(f);
    leg_peak_ = leg_peak_.cwiseMax(f.cwiseAbs());
  }
  for (int i = 0; i < nq; ++i)
    if (scale_ == DeviationScale::LegPeak && !(leg_peak_(i) > 0.0))
      throw Error("model validation: leg " + std::to_string(i + 1) +
                  "'s prototype force is zero along the whole motion; no deviation scale");
}

JointVector ValidationMotion::model_force(const Machine& model, std::size_t k) const {
  return model.simplified_inverse_dynamics(*s_[k], v_[k], a_[k]);
}

JointVector ValidationMotion::model_force_per_leg(const Machine& model, const JointVector& w,
                                                  std::size_t k) const {
  return model.per_leg_inverse_dynamics(*s_[k], v_[k], a_[k], w);
}

PerLegIdentifiability per_leg_identifiability(const ValidationMotion& motion,
                                              const Machine& model) {
  const int nq = model.nq();
  const auto n = static_cast<Eigen::Index>(motion.size());
  Eigen::MatrixXd S(n * nq, nq);
  const JointVector zero = JointVector::Zero(nq);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const JointVector f0 = motion.model_force_per_leg(model, zero, ks);
    for (int i = 0; i < nq; ++i)
      S.block(k * nq, i, nq, 1) =
          motion.model_force_per_leg(model, JointVector::Unit(nq, i), ks) - f0;
  }
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(S, Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  PerLegIdentifiability out;
  for (Eigen::Index i = 0; i < sv.size(); ++i) {
    const double r = sv(0) > 0.0 ? sv(i) / sv(0) : 0.0;
    out.relative_singular_values.push_back(r);
    if (r < PerLegIdentifiability::kNullSingularValue) ++out.null_directions;
  }
  if (out.null_directions > 0) {
    Eigen::VectorXd v = svd.matrixV().col(nq - 1);
    Eigen::Index big = 0;
    v.cwiseAbs().maxCoeff(&big);
    if (v(big) < 0.0) v = -v;
    out.null_direction.assign(v.data(), v.data() + v.size());
  }
  return out;
}

std::vector<JointVector> ValidationMotion::deviation(const Machine& model) const {
  require_same_type(*prototype_, model, "model validation");
  std::vector<JointVector> out(size());
  for (std::size_t k = 0; k < size(); ++k)
    out[k] =
        scale_ == DeviationScale::Instantaneous
            ? JointVector(100.0 * (model_force(model, k) - f_proto_[k]).cwiseQuotient(f_proto_[k]))
            : JointVector(100.0 * (model_force(model, k) - f_proto_[k]).cwiseQuotient(leg_peak_));
  return out;
}

std::vector<JointVector> ValidationMotion::deviation_per_leg(const Machine& model,
                                                             const JointVector& w) const {
  require_same_type(*prototype_, model, "model validation");
  std::vector<JointVector> out(size());
  for (std::size_t k = 0; k < size(); ++k) {
    const JointVector diff = model_force_per_leg(model, w, k) - f_proto_[k];
    out[k] = scale_ == DeviationScale::Instantaneous
                 ? JointVector(100.0 * diff.cwiseQuotient(f_proto_[k]))
                 : JointVector(100.0 * diff.cwiseQuotient(leg_peak_));
  }
  return out;
}

DeviationStats deviation_stats(const std::vector<JointVector>& deviation) {
  if (deviation.empty()) throw Error("deviation_stats: no samples");
  DeviationStats st;
  st.min = INFINITY;
  st.max = -INFINITY;
  double sq = 0.0, count = 0.0;
  for (const JointVector& d : deviation) {
    st.min = std::min(st.min, d.minCoeff());
    st.max = std::max(st.max, d.maxCoeff());
    // (Three legs: as Vec3 sums its squares, the 3-DOF machines' digits.)
    sq += d.size() == 3 ? as_dim<3>(d).squaredNorm() : d.squaredNorm();
    count += static_cast<double>(d.size());
  }
  st.max_abs = std::max(std::abs(st.min), std::abs(st.max));
  st.rms = std::sqrt(sq / count);
  return st;
}

const char* criterion_name(WCriterion c) { return c == WCriterion::MaxAbs ? "minimax" : "rms"; }

double criterion_value(const DeviationStats& s, WCriterion c) {
  return c == WCriterion::MaxAbs ? s.max_abs : s.rms;
}

namespace {

void check_search(const WSearch& search) {
  if (!(search.lower >= 0.0 && search.upper <= 1.0 && search.lower < search.upper))
    throw ParameterError("optimise_w.lower", search.lower,
                         "the box [lower, upper] for w must lie in [0, 1] with lower < upper "
                         "(upper = " +
                             ParameterError::format_value(search.upper) + ")");
}

}  // namespace

OptResult optimise_common_w(const ValidationMotion& motion, const Machine& model,
                            WCriterion criterion, const WSearch& search) {
  check_search(search);
  OptProblem p;
  p.parameters = {{"w", search.lower, search.upper}};
  p.evaluate = [&](const std::vector<double>& x) {
    const MachinePtr m = model.with_parameter("model.mass_factor_w", x[0]);
    return OptValues{criterion_value(deviation_stats(motion.deviation(*m)), criterion), {}};
  };
  return optimise(p, search.stages, search.seed);
}

OptResult optimise_per_leg_w(const ValidationMotion& motion, const Machine& model,
                             WCriterion criterion, const WSearch& search) {
  check_search(search);
  OptProblem p;
  p.parameters = per_leg_w_parameters(motion.prototype().nq(), search.lower, search.upper);
  p.evaluate = [&](const std::vector<double>& x) {
    return OptValues{
        criterion_value(deviation_stats(motion.deviation_per_leg(model, per_leg_w(x))), criterion),
        {}};
  };
  return optimise(p, search.stages, search.seed);
}

std::vector<OptParameter> per_leg_w_parameters(int nq, double lower, double upper) {
  std::vector<OptParameter> out;
  for (int i = 0; i < nq; ++i) {
    std::string name = "w";  // (appended: GCC 12 warns, wrongly, of "w" + std::to_string at -O3)
    name += std::to_string(i + 1);
    out.push_back({name, lower, upper});
  }
  return out;
}

JointVector per_leg_w(const std::vector<double>& x) {
  return Eigen::Map<const JointVector>(x.data(), static_cast<Eigen::Index>(x.size()));
}

ComFractionResult com_fraction_for_w(const MachinePtr& prototype,
                                     const std::string& fraction_parameter, const Trajectory& traj,
                                     double rate_hz, const Machine& model, WCriterion criterion,
                                     const WSearch& search, double target_w, double tolerance,
                                     DeviationScale scale) {
  if (!(target_w > search.lower && target_w < search.upper))
    throw ParameterError("validation.target_w", target_w,
                         "must lie strictly inside the box searched for w");
  if (!(tolerance > 0.0 && tolerance < 0.5))
    throw ParameterError("validation.com_tolerance", tolerance, "must lie in (0, 0.5)");
  ComFractionResult out;
  auto w_star = [&](double c) {
    const ValidationMotion motion(prototype->with_parameter(fraction_parameter, c), traj, rate_hz,
                                  scale);
    const OptResult r = optimise_common_w(motion, model, criterion, search);
    out.evaluations += r.evaluations;
    return r.x[0];
  };
  out.w_star_at_0 = w_star(0.0);
  out.w_star_at_1 = w_star(1.0);
  double lo = 0.0, hi = 1.0;
  double g_lo = out.w_star_at_0 - target_w;
  const double g_hi = out.w_star_at_1 - target_w;
  if (g_lo == 0.0) {
    out.c = 0.0;
    out.w_star_at_c = out.w_star_at_0;
    return out;
  }
  if (g_hi == 0.0) {
    out.c = 1.0;
    out.w_star_at_c = out.w_star_at_1;
    return out;
  }
  if ((g_lo > 0) == (g_hi > 0)) return out;
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    const double g_mid = w_star(mid) - target_w;
    ++out.bisections;
    if ((g_mid > 0) == (g_lo > 0)) {
      lo = mid;
      g_lo = g_mid;
    } else {
      hi = mid;
    }
  }
  out.c = 0.5 * (lo + hi);
  out.w_star_at_c = w_star(*out.c);
  return out;
}

}  // namespace pkmlab
