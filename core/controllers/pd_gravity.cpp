#include "core/controllers/pd_gravity.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace pkmlab {

PdGravityGains PdGravityGains::from_idc(const ControllerModel& cm, const IdcGains& gains) {
  validate_controller_model(cm, "pd_gravity");
  gains.validate("pd_gravity");
  KinematicState s;
  compute_kinematics(*cm.geom, cm.geom->home(), s);
  TaskSpaceDynamics d;
  task_space_dynamics(*cm.geom, cm.model, s, Vec3::Zero(), d);
  const double m_eff = d.M.trace() / 3.0;
  return {gains.kp() * m_eff, gains.kd() * m_eff};
}

void PdGravityGains::validate(const std::string& prefix) const {
  if (!std::isfinite(kp) || kp < 0.0)
    throw ParameterError(prefix + ".kp", kp, "stiffness gain must be finite and >= 0");
  if (!std::isfinite(kd) || kd < 0.0)
    throw ParameterError(prefix + ".kd", kd, "damping gain must be finite and >= 0");
}

PdGravityController::PdGravityController(const ControllerModel& cm, const IdcGains& gains)
    : PdGravityController(cm, PdGravityGains::from_idc(cm, gains)) {}

PdGravityController::PdGravityController(const ControllerModel& cm, const PdGravityGains& gains)
    : cm_(cm), gains_(gains) {
  validate_controller_model(cm_, "pd_gravity");
  gains_.validate("pd_gravity");
}

Vec3 PdGravityController::joint_forces(const ControlInput& in) {
  if (in.kin == nullptr) throw Error("pd_gravity: ControlInput::kin is null");
  const Vec3 e = in.desired.p - in.x;
  const Vec3 e_dot = in.desired.v - in.xdot;
  TaskSpaceDynamics d;
  task_space_dynamics(*cm_.geom, cm_.model, *in.kin, in.xdot, d);
  const Vec3 f_x = gains_.kp * e + gains_.kd * e_dot + d.G;
  return pkmlab::joint_forces(*in.kin, f_x);
}

}  // namespace pkmlab
