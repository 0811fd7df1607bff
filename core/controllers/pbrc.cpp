#include "core/controllers/pbrc.hpp"

#include <cmath>

#include "core/controllers/idc.hpp"
#include "core/errors.hpp"

namespace pkmlab {

void PbrcParams::validate() const {
  if (!std::isfinite(K) || !(K > 0.0)) throw ParameterError("pbrc.K", K, "gain must be positive");
  if (!std::isfinite(Lambda) || !(Lambda > 0.0))
    throw ParameterError("pbrc.Lambda", Lambda, "gain must be positive");
  if (!std::isfinite(d) || d < 0.0)
    throw ParameterError("pbrc.d", d, "uncertainty bound must be finite and >= 0");
  if (!std::isfinite(eps) || !(eps > 0.0))
    throw ParameterError("pbrc.eps", eps, "boundary layer width must be positive");
}

PassivityBasedRobustController::PassivityBasedRobustController(const ControllerModel& cm,
                                                               const PbrcParams& params)
    : cm_(cm), params_(params), theta0_(Vec3::Zero()), diag_() {
  validate_controller_model(cm_, "pbrc");
  params_.validate();
  theta0_ = cm_.model.theta();
}

Vec3 PassivityBasedRobustController::joint_forces(const ControlInput& in) {
  if (in.kin == nullptr) throw Error("pbrc: ControlInput::kin is null");
  const double L = params_.Lambda;
  const Vec3 e = in.desired.p - in.x;
  const Vec3 e_dot = in.desired.v - in.xdot;
  const Vec3 v = in.desired.v + L * e;      // Eq. 48
  const Vec3 a = in.desired.a + L * e_dot;  // Eq. 49
  const Vec3 r = e_dot + L * e;             // Eq. 50
  const Mat3 Y = regressor(*cm_.geom, cm_.model, *in.kin, in.xdot, a, v);
  const Vec3 xi = Y.transpose() * r;
  const double n = xi.norm();
  const bool saturated = n > params_.eps;
  const Vec3 dtheta = (params_.d / (saturated ? n : params_.eps)) * xi;  // Eqs. 55-57
  const Vec3 f_x = Y * (theta0_ + dtheta) + params_.K * r;               // Eqs. 51-52
  diag_.robust_term = dtheta;
  diag_.robust_norm_arg = n;
  diag_.saturated = saturated;
  return pkmlab::joint_forces(*in.kin, f_x);
}

}  // namespace pkmlab
