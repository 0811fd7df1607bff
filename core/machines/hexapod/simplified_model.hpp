// The hexapod's simplified dynamic model, the controllers' model (docs/MODEL.md section 10.3):
// each leg's mass m_l = m_cylinder + m_rod split, a fraction w at its platform joint P_i (moving
// with the platform) and 1 - w at its base joint B_i (fixed), the legs' inertias dropped. The
// platform and six point masses w m_l at the P_i are one rigid body with, since sum_i P_i = 0
// and sum_i P_i P_i^T = 3 r_p^2 diag(1, 1, 0) (geometry.hpp), its centre of mass at O, its mass
// and principal moments about O (platform frame)
//   m_bar = m_platform + 6 w m_l,   I_bar = diag(I_xx + 3 w m_l r_p^2, I_yy + 3 w m_l r_p^2,
//                                                 I_zz + 6 w m_l r_p^2).
// In the twist's coordinates, with I_O = R I_bar R^T:
//   M_x = blockdiag(m_bar I, I_O),
//   C_x = blockdiag(0, (1/2) ([omega]x I_O - I_O [omega]x - [I_O omega]x)),
//   G_x = (m_bar g e_z, 0),
// so that C_x x_dot = (0, omega x I_O omega) and dM_x/dt - 2 C_x = blockdiag(0, [I_O omega]x) is
// skew. theta = [m_bar, I_bar_x, I_bar_y, I_bar_z].
#pragma once

#include "core/machine.hpp"
#include "core/machines/hexapod/geometry.hpp"
#include "core/machines/hexapod/kinematics.hpp"
#include "core/types.hpp"

namespace pkmlab::hexapod {

struct SimplifiedModel {
  double mass_factor_w = 0.5;  // w in [0, 1]: the share of a leg's mass at its platform joint
  // Throws ParameterError for w outside [0, 1].
  void validate() const;
};

using Theta = Eigen::Vector4d;
Theta theta(const MachineParams& params, const SimplifiedModel& model);

// M_x, C_x(x, x_dot), G_x at the kinematic state s.
void task_space_dynamics(const Geometry& geom, const SimplifiedModel& model, const State& s,
                         const Vec6& xdot, TaskSpaceDynamics& out);

// Y(x, x_dot, a, v) with Y theta = M_x a + C_x v + G_x: column 0 (a_p + g e_z, 0); column k
// (k = 1, 2, 3, r_k = R e_k) (0, r_k (r_k . a_w) + (1/2) ((omega x r_k)(r_k . v_w)
// - r_k (r_k . (omega x v_w)) - (r_k . omega)(r_k x v_w))).
using RegressorMatrix = Eigen::Matrix<double, 6, 4>;
RegressorMatrix regressor(const Geometry& geom, const State& s, const Vec6& xdot, const Vec6& a,
                          const Vec6& v);

// The model with a factor w_i per leg: the point masses w_i m_l at the r_i = R P_i have a first
// moment m c = sum_i w_i m_l r_i that no longer vanishes, so the joint forces are
// J^-T (F, N) with F = m (a_p + g e_z) + alpha x m c + omega x (omega x m c) and
// N = I_O alpha + omega x I_O omega + m c x (a_p + g e_z), I_O the inertia about O. With w_i = w
// it is the model above (tested).
Vec6 per_leg_inverse_dynamics(const Geometry& geom, const Vec6& w, const State& s,
                              const Vec6& xdot, const Vec6& xddot);

}  // namespace pkmlab::hexapod
