// The simplified dynamic model, the controllers' model (MODEL.md section 3; paper Eqs. 6-7, 19-20,
// 45-46). A fraction w of each leg's mass is lumped at its lower end B_i, the rest at the slider.
#pragma once

#include "core/kinematics.hpp"
#include "core/machine.hpp"
#include "core/types.hpp"

namespace pkmlab {

// Two readings of the lumped leg inertia M_l of Eq. 20a (MODEL.md section 3).
enum class MlReading {
  Consistent,  // M_l = w m_l I (default: conserves the leg mass; exact for two-point-mass legs)
  Printed,     // M_l = (m_l / 2) I, as printed in the paper (equal to the above at w = 1/2)
};

struct SimplifiedModel {
  Masses masses;                // nominal masses the model believes in
  double mass_factor_w = 0.58;  // w in [0, 1]
  MlReading ml_reading = MlReading::Consistent;
  double g = 9.807;

  double m_bar_p() const { return masses.m_p + 3.0 * mass_factor_w * masses.m_l; }    // Eq. 6
  double m_bar_s() const { return masses.m_s + (1.0 - mass_factor_w) * masses.m_l; }  // Eq. 7
  // Coefficient kappa of M_l = kappa m_l I.
  double ml_coefficient() const {
    return ml_reading == MlReading::Consistent ? mass_factor_w : 0.5;
  }
  Vec3 theta() const { return Vec3(m_bar_s(), m_bar_p(), masses.m_l); }  // Eq. 45
  // Throws ParameterError for non-positive masses or w outside [0, 1].
  void validate() const;
};

struct TaskSpaceDynamics {
  Mat3 M = Mat3::Zero();  // M_x
  Mat3 C = Mat3::Zero();  // C_x
  Vec3 G = Vec3::Zero();  // G_x
};

// M_x, C_x(x, x_dot), G_x at the kinematic state s (Eq. 20).
void task_space_dynamics(const Geometry& geom, const SimplifiedModel& model,
                         const KinematicState& s, const Vec3& xdot, TaskSpaceDynamics& out);

// Regressor Y(x, x_dot, a, v) with Y theta = M_x a + C_x v + G_x (Eq. 46).
Mat3 regressor(const Geometry& geom, const SimplifiedModel& model, const KinematicState& s,
               const Vec3& xdot, const Vec3& a, const Vec3& v);

// Actuator forces f = J^-T (M_x x_ddot + C_x x_dot + G_x) (Eq. 19).
Vec3 simplified_inverse_dynamics(const Geometry& geom, const SimplifiedModel& model,
                                 const KinematicState& s, const Vec3& xdot, const Vec3& xddot);

// x_ddot = M_x^-1 (J^T f - C_x x_dot - G_x): the simplified model used as a plant.
Vec3 simplified_forward_dynamics(const Geometry& geom, const SimplifiedModel& model,
                                 const KinematicState& s, const Vec3& xdot, const Vec3& f);

// Joint forces from task-space forces: f = J^-T f_x.
inline Vec3 joint_forces(const KinematicState& s, const Vec3& f_x) {
  return s.J_inv.transpose() * f_x;
}

}  // namespace pkmlab
