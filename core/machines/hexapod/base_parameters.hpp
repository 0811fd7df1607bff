// The hexapod prototype's base parameters (docs/MODEL.md section 10.4): the combinations of
// masses and inertias in which its dynamics is linear. With the legs' bodies turning at
// omega_l = n x n_dot without spin (|omega_l| = |n_dot|) and u the platform joint's velocity,
// a leg's energies are
//   T = 1/2 m_rod |u|^2 - m_rod c_rod (u . n_dot) + 1/2 (I_cyl + m_cyl c_cyl^2 + I_rod
//       + m_rod c_rod^2) |n_dot|^2,
//   V = m_rod g P_z + (m_cyl c_cyl - m_rod c_rod) g n_z  (B_z = 0),
// so the rod is a point mass m_rod at P_i plus two first moments and one inertia, the cylinder
// one first moment and one inertia. With identical legs:
//   theta_b = [m_platform + 6 m_rod, I_xx + 3 m_rod r_p^2, I_yy + 3 m_rod r_p^2,
//              I_zz + 6 m_rod r_p^2, J_l = I_cyl + m_cyl c_cyl^2 + I_rod + m_rod c_rod^2,
//              m_rod c_rod, m_cyl c_cyl],
// the first four the simplified model's theta shape (a point mass at each P_i) and
// Y_b theta_b = M x_ddot + h with columns 0..3 the simplified regressor at (a, v) = (x_ddot,
// x_dot), and with A_n = (I - n n^T) [I, -[r]x] / L (n_dot = A_n x_dot), A_u = [I, -[r]x]:
//   J_l:         sum_i A_n^T n_ddot
//   m_rod c_rod: -sum_i (A_u^T n_ddot + A_n^T u_dot + g A_n^T e_z)
//   m_cyl c_cyl: sum_i g A_n^T e_z,
// n_ddot = (u_dot - n L_ddot - 2 n_dot L_dot) / L, u_dot = p_ddot + alpha x r + omega x
// (omega x r), L_dot = n . u, L_ddot = L |n_dot|^2 + n . u_dot.
#pragma once

#include "core/machines/hexapod/geometry.hpp"
#include "core/machines/hexapod/kinematics.hpp"
#include "core/types.hpp"

namespace pkmlab::hexapod {

inline constexpr int kBaseParameters = 7;
using BaseTheta = Eigen::Matrix<double, kBaseParameters, 1>;
using BaseRegressor = Eigen::Matrix<double, 6, kBaseParameters>;

// The legs' bodies as the base parameters see them (the prototype's RigidBodyModel's values).
struct LegBodies {
  double cylinder_com = 0, cylinder_inertia = 0;  // c_cyl (m from B_i), I_cyl (kg m^2)
  double rod_com = 0, rod_inertia = 0;            // c_rod (m from P_i), I_rod (kg m^2)
};

BaseTheta base_parameters(const MachineParams& params, const LegBodies& legs);
BaseRegressor base_regressor(const Geometry& geom, const State& s, const Vec6& xdot,
                             const Vec6& xddot);

}  // namespace pkmlab::hexapod
