// The hexapod's rigid-body model, the virtual prototype (docs/MODEL.md section 10). Bodies: the
// platform (centre of mass at O, inertia about O R diag(platform_inertia) R^T) and per leg i two
// axisymmetric bodies on its axis n_i: the cylinder, hinged at B_i, centre of mass at
// B_i + c_cyl n_i, and the piston rod, hinged at P_i^w = p + r_i, centre of mass at
// P_i^w - c_rod n_i. Spherical joints at both ends leave each leg's spin about n_i undetermined;
// the model takes it as zero, so both bodies turn at w_l = n_i x n_i_dot (perpendicular to n_i),
// and their axial inertias never enter the dynamics (they are kept for validation and files).
//
// Kane (projected Newton-Euler) in the twist x_dot = (p_dot, omega): every leg body's velocity is
// a 3x3 map D_b of the platform joint's velocity u = A_P x_dot, A_P = [I, -[r_i]x], so each leg
// contributes A_P^T K A_P to M and A_P^T F to h (F: the leg's inertia and weight at P_i^w). With
// a_P = A_P x_ddot + a0_P, a0_P = omega x (omega x r_i), N = (I - n n^T) / L, L_dot = n . u,
// n_dot = N u, w_l = n x n_dot and n_ddot = N a_P - |n_dot|^2 n - 2 (L_dot / L) n_dot:
//   cylinder  D_c = c_cyl N       a0_c = c_cyl n0
//   rod       D_r = I - c_rod N   a0_r = a0_P - c_rod n0
//   rotation  D_w = [n]x / L      alpha0 = n x a0_P / L - 2 (L_dot / L) w_l
// with n0 = N a0_P - |n_dot|^2 n - 2 (L_dot / L) n_dot; and as w_l, alpha are perpendicular to n
// (w_l x I w_l = 0, I alpha = I_t alpha, I_t the cylinder's plus the rod's transverse inertia)
//   K = m_cyl D_c^T D_c + m_rod D_r^T D_r + I_t D_w^T D_w,
//   F = D_c^T m_cyl (a0_c - g_vec) + D_r^T m_rod (a0_r - g_vec) + D_w^T I_t alpha0.
// The platform adds blockdiag(m_platform I, I_O) to M and (-m_platform g_vec, omega x I_O omega)
// to h. Point-mass legs: K = w m_leg I, F = w m_leg (a0_P - g_vec).
#pragma once

#include "core/machine.hpp"
#include "core/machines/hexapod/geometry.hpp"
#include "core/machines/hexapod/kinematics.hpp"
#include "core/types.hpp"

namespace pkmlab::hexapod {

struct RigidBodyModel {
  double cylinder_com = 0.1658;              // c_cyl: the cylinder's centre of mass from B_i (m)
  double cylinder_inertia = 0.02483;         // centroidal, about a transverse axis (kg m^2)
  double cylinder_axial_inertia = 0.003206;  // about the leg's axis (no energy: zero spin)
  double rod_com = 0.1601;                   // c_rod: the rod's centre of mass from P_i^w (m)
  double rod_inertia = 0.002748;             // centroidal, about a transverse axis (kg m^2)
  double rod_axial_inertia = 0.0001765;      // about the leg's axis (no energy: zero spin)
  // Legs as two point masses, w m_leg at P_i and (1 - w) m_leg at B_i (the prototype the
  // simplified model describes exactly), are this model with every value 0 and the masses
  // m_rod = w m_leg, m_cylinder = (1 - w) m_leg (HexapodMachine::with_lumped_prototype).
  // Throws ParameterError for a non-finite or negative value, an axial inertia above twice the
  // transverse one (no rigid body has it).
  void validate() const;
};

// Projected Newton-Euler (Kane) in x: M x_ddot + h = J^T f (M 6 x 6, h 6, sized here).
void rigid_body_dynamics(const Geometry& geom, const RigidBodyModel& model, const State& s,
                         const Vec6& xdot, RigidBodyDynamics& out);

// Energies computed body by body from their velocities and heights (not from M); V = 0 at z = 0.
double kinetic_energy(const Geometry& geom, const RigidBodyModel& model, const State& s,
                      const Vec6& xdot);
double potential_energy(const Geometry& geom, const RigidBodyModel& model, const State& s);

}  // namespace pkmlab::hexapod
