#include "core/controllers/idc.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace pkmlab {

void IdcGains::validate(const std::string& prefix) const {
  if (!std::isfinite(omega_n) || !(omega_n > 0.0))
    throw ParameterError(prefix + ".omega_n", omega_n, "natural frequency must be positive");
  if (!std::isfinite(zeta) || !(zeta > 0.0))
    throw ParameterError(prefix + ".zeta", zeta,
                         "damping ratio must be positive (zeta <= 0 is not asymptotically stable)");
}

void validate_controller_model(const ControllerModel& cm, const std::string& prefix) {
  if (cm.geom == nullptr) throw Error(prefix + ": the controller model has no geometry (null)");
  cm.model.validate();
}

InverseDynamicsController::InverseDynamicsController(const ControllerModel& cm,
                                                     const IdcGains& gains)
    : cm_(cm), gains_(gains), kp_(0), kd_(0) {
  validate_controller_model(cm_, "idc");
  gains_.validate("idc");
  kp_ = gains_.kp();
  kd_ = gains_.kd();
}

Vec3 InverseDynamicsController::joint_forces(const ControlInput& in) {  // Eqs. 23-31
  if (in.kin == nullptr) throw Error("idc: ControlInput::kin is null");
  const Vec3 e = in.desired.p - in.x;
  const Vec3 e_dot = in.desired.v - in.xdot;
  const Vec3 u = in.desired.a + kd_ * e_dot + kp_ * e;  // Eq. 28
  TaskSpaceDynamics d;
  task_space_dynamics(*cm_.geom, cm_.model, *in.kin, in.xdot, d);
  const Vec3 f_x = d.M * u + d.C * in.xdot + d.G;  // Eq. 23
  return pkmlab::joint_forces(*in.kin, f_x);
}

}  // namespace pkmlab
