#include "core/controllers/adaptive.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/controllers/sliding_reference.hpp"
#include "core/errors.hpp"

namespace pkmlab {

void AdaptiveParams::validate() const {
  check_declared(*this, "adaptive");  // each field in its declared range
  // What one field's range cannot say: the box contains theta_0.
  if (!(box_upper > box_lower) || box_lower > 1.0 || box_upper < 1.0)
    throw ParameterError("adaptive.box_upper", box_upper,
                         "the box [box_lower, box_upper] x theta_0 must contain theta_0 "
                         "(box_lower <= 1 <= box_upper, box_lower < box_upper)");
}

namespace {

PbrcParams frozen_params(const AdaptiveParams& p) {
  PbrcParams q;
  q.K = p.K;
  q.K_rotation = p.K_rotation;
  q.Lambda = p.Lambda;
  q.d = 0.0;
  return q;
}

}  // namespace

AdaptiveController::AdaptiveController(MachinePtr model, const AdaptiveParams& params,
                                       const Trajectory* trajectory, double t_end)
    : Controller(model, "adaptive"), params_(params), frozen_(model, frozen_params(params)) {
  params_.validate();
  theta0_ = this->model().theta();
  const Eigen::Index n = theta0_.size();
  // "regressor": R_jj, the mean of ||Y_j||^2 along the desired motion.
  ParamVector R = ParamVector::Ones(n);
  if (params_.gamma_scaling == "regressor") {
    if (trajectory == nullptr || !(t_end > 0.0))
      throw ParameterError("adaptive.gamma_scaling", 0.0,
                           "\"regressor\" needs the desired motion (a controller built from its "
                           "context)");
    R.setZero();
    const auto s = this->model().create_state();
    Regressor Y;
    constexpr int kSamples = 201;
    for (int k = 0; k < kSamples; ++k) {
      const TrajectoryPoint pt = trajectory->sample(t_end * k / (kSamples - 1));
      this->model().kinematics(pt.p, *s);
      this->model().regressor(*s, pt.v, pt.a, pt.v, Y);
      for (Eigen::Index j = 0; j < n; ++j) R(j) += Y.col(j).squaredNorm() / kSamples;
    }
    for (Eigen::Index j = 0; j < n; ++j)
      if (!(R(j) > 0.0))
        throw ParameterError("adaptive.gamma_scaling", R(j),
                             "the desired motion does not excite theta component " +
                                 std::to_string(j) + ": no regressor scale for it");
  }
  gamma_ = ParamVector::Zero(n);
  lo_ = ParamVector::Zero(n);
  hi_ = ParamVector::Zero(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double t0 = theta0_(j);
    gamma_(j) = params_.gamma_scaling == "theta0"      ? params_.gamma * (t0 * t0)
                : params_.gamma_scaling == "regressor" ? params_.gamma * params_.K / R(j)
                                                       : params_.gamma;
    if (projects() && !(t0 != 0.0 && std::isfinite(t0)))
      throw ParameterError("adaptive.projection", t0,
                           "the model's theta component " + std::to_string(j) +
                               " is zero: no box relative to it (set projection = \"none\")");
    const double a = params_.box_lower * t0, b = params_.box_upper * t0;
    lo_(j) = std::min(a, b);
    hi_(j) = std::max(a, b);
  }
}

void AdaptiveController::initial_state(double* z) const {
  for (Eigen::Index j = 0; j < theta0_.size(); ++j) z[j] = theta0_(j);
}

JointVector AdaptiveController::joint_forces(const ControlInput& in, ControllerData& data) const {
  if (in.kin == nullptr) throw Error("adaptive: ControlInput::kin is null");
  // In Dim<N> (fixed size for 3 and 6 coordinates); the regressor's columns as Dim<N> views.
  return with_sliding_reference(*this, in, params_.Lambda, [&](const auto& ref) -> JointVector {
    constexpr int N = std::decay_t<decltype(ref)>::kN;
    using V = typename Dim<N>::Vector;
    const V& r = ref.r;
    const Regressor& Y = ref.Y;
    const Eigen::Index n = theta0_.size(), rows = Y.rows();
    // theta^: the states, kept inside the box (the integrator may step a little past a face).
    V f_x = gain_times(r, params_.K, frozen_.K_rotation(), task_space().rotations_from());
    double xi2 = 0;
    ControlDiagnostics& diag = data.diagnostics;
    diag.robust_term.setZero(r.size());
    const bool proj = projects();
    const bool sigma_mod = params_.modification == "sigma";
    const bool e_mod = params_.modification == "e";
    const double r_norm = r.norm();
    for (Eigen::Index j = 0; j < n; ++j) {
      const Eigen::Map<const V> y(Y.data() + j * rows, rows);  // column j
      double th = in.z != nullptr ? in.z[j] : theta0_(j);
      if (proj) th = std::clamp(th, lo_(j), hi_(j));
      f_x += y * th;
      const double xi = y.dot(r);  // (Y^T r)_j
      xi2 += xi * xi;
      if (j < r.size()) diag.robust_term(j) = th - theta0_(j);
      if (in.zdot == nullptr) continue;
      double rate = gamma_(j) * xi;
      if (sigma_mod) rate -= params_.sigma * (th - theta0_(j));
      if (e_mod) rate -= params_.nu * r_norm * (th - theta0_(j));
      if (proj) {
        const double raw = in.z[j];
        if ((raw <= lo_(j) && rate < 0.0) || (raw >= hi_(j) && rate > 0.0)) rate = 0.0;
      }
      in.zdot[j] = rate;
    }
    diag.robust_norm_arg = std::sqrt(xi2);
    diag.saturated = false;
    return as_dim<N>(in.kin->J_inv).transpose() * f_x;
  });
}

std::vector<std::pair<std::string, double>> AdaptiveController::parameters() const {
  std::vector<std::pair<std::string, double>> out = declared_values(effective_params());
  for (Eigen::Index j = 0; j < theta0_.size(); ++j)
    out.emplace_back("Gamma_" + std::to_string(j + 1), gamma_(j));
  return out;
}

AdaptiveParams AdaptiveController::effective_params() const {
  AdaptiveParams p = params_;
  if (task_space().rotations_from() >= 0) p.K_rotation = frozen_.K_rotation();
  return p;
}

std::string AdaptiveController::bandwidth_rule() const {
  return "with theta^ frozen the loop is PBRC's with d = 0: the fastest pole of "
         "M r' + (C + K) r = 0, r = e' + Lambda e, along the trajectory";
}

}  // namespace pkmlab
