// The 3-PRC's simplified dynamic model, the controllers' model (docs/MODEL.md section 3; paper
// Eqs. 6-7, 19-20, 45-46). A fraction w of each leg's mass is lumped at its lower end B_i, the
// rest at the slider.
#pragma once

#include "core/machine.hpp"
#include "core/machines/prc3/geometry.hpp"
#include "core/machines/prc3/kinematics.hpp"
#include "core/types.hpp"

namespace pkmlab::prc3 {

// Two readings of the lumped leg inertia M_l of Eq. 20a (docs/MODEL.md section 3).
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

// M_x, C_x(x, x_dot), G_x at the kinematic state s (Eq. 20).
void task_space_dynamics(const Geometry& geom, const SimplifiedModel& model, const State& s,
                         const Vec3& xdot, TaskSpaceDynamics& out);

// Regressor Y(x, x_dot, a, v) with Y theta = M_x a + C_x v + G_x (Eq. 46).
Mat3 regressor(const Geometry& geom, const SimplifiedModel& model, const State& s, const Vec3& xdot,
               const Vec3& a, const Vec3& v);

// The simplified model with a mass factor w_i for leg i: w_i m_l at B_i, (1 - w_i) m_l at slider
// i. From the kinetic energy of these point masses (B_i moves with P_i x_dot):
//   M = (m_p + m_l sum w_i) I + sum_i m_s,i J_i^T J_i - m_l sum_i kappa_i s_i0 s_i0^T
//   C x_dot = sum_i m_s,i J_i^T (J_dot x_dot)_i
//   G = -g sin(alpha) sum_i m_s,i J_i^T + (m_p + m_l sum w_i) g y_hat
// with m_s,i = m_s + (1 - w_i) m_l, J_i the i-th row of J, and kappa_i = w_i (consistent reading)
// or 1/2 (printed). With w_i = w for every leg it is Eqs. 6-7 and 20 (tested). Returns the
// actuator forces J^-T (M x_ddot + C x_dot + G).
Vec3 per_leg_inverse_dynamics(const Geometry& geom, const SimplifiedModel& model, const Vec3& w,
                              const State& s, const Vec3& xdot, const Vec3& xddot);

}  // namespace pkmlab::prc3
