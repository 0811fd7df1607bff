// The Delta's simplified dynamic model, the controllers' model (docs/MODEL.md section 6.3; the
// lumped-forearm model of Codourey 1998 and Pierrot et al. 1990). A fraction w of each forearm
// pair's mass is lumped at its platform end C_i, 1 - w at the elbow B_i; the forearms' rotational
// inertia is neglected; the upper arm, the elbow pins and the drive are exact. With
//   m_bar_p = m_platform + 3 w m_pair                               (moves with the platform)
//   I_bar_a = I_arm + m_arm d1^2 + ratio^2 (J_gearbox + J_motor) + (m_elbow + (1 - w) m_pair) l1^2
//   K_bar_a = g (m_arm d1 + (m_elbow + (1 - w) m_pair) l1)         (the arm's gravity moment)
// the kinetic energy is (1/2) m_bar_p |x_dot|^2 + (1/2) I_bar_a |q_dot|^2 and the potential energy
// g m_bar_p p_z - K_bar_a sum_i sin q_i, so that
//   M_x = m_bar_p I + I_bar_a J^T J,   C_x = I_bar_a J^T J_dot,   G_x = m_bar_p g e_z - K_bar_a J^T
//   cos q.
#pragma once

#include "core/machine.hpp"
#include "core/machines/delta/geometry.hpp"
#include "core/machines/delta/kinematics.hpp"
#include "core/types.hpp"

namespace pkmlab::delta {

struct SimplifiedModel {
  double mass_factor_w = 0.5;  // w in [0, 1]: the share of a forearm pair's mass at C_i
  // Throws ParameterError for w outside [0, 1].
  void validate() const;
};

// The lumped parameters with one w per arm (m_bar_p counts every arm's w_i m_pair).
struct LumpedParameters {
  double m_bar_p = 0;           // kg
  Vec3 I_bar_a = Vec3::Zero();  // kg m^2, per arm
  Vec3 K_bar_a = Vec3::Zero();  // N m, per arm
};
LumpedParameters lumped_parameters(const MachineParams& params, const Vec3& w);

// theta = [m_bar_p, I_bar_a, K_bar_a]: every mass enters the model through these three only.
Vec3 theta(const MachineParams& params, const SimplifiedModel& model);

// M_x, C_x(x, x_dot), G_x at the kinematic state s.
void task_space_dynamics(const Geometry& geom, const SimplifiedModel& model, const State& s,
                         const Vec3& xdot, TaskSpaceDynamics& out);

// Y(x, x_dot, a, v) = [a + g e_z,  J^T (J a + J_dot v),  -J^T cos q] with Y theta = M_x a + C_x v
// + G_x.
Mat3 regressor(const Geometry& geom, const State& s, const Vec3& xdot, const Vec3& a,
               const Vec3& v);

// The model with a mass factor w_i for arm i; returns the joint torques
// J^-T (M x_ddot + C x_dot + G). With w_i = w it is the model above (tested).
Vec3 per_leg_inverse_dynamics(const Geometry& geom, const Vec3& w, const State& s, const Vec3& xdot,
                              const Vec3& xddot);

}  // namespace pkmlab::delta
