// The Delta's rigid-body model, the virtual prototype (docs/MODEL.md section 6.4). Bodies: the
// platform (translation), per arm the upper arm (rotation about its motor axis, with the drive's
// reflected inertia), the elbow pins (a point mass at B_i) and the forearm pair: two parallel bars
// whose ends follow B_i and C_i (the parallelogram keeps them parallel to u_i); their spin about
// their own axis is zero, so each bar turns at w_f = u_i x (v_C - v_B) / l2.
#pragma once

#include "core/machine.hpp"
#include "core/machines/delta/geometry.hpp"
#include "core/machines/delta/kinematics.hpp"
#include "core/types.hpp"

namespace pkmlab::delta {

struct RigidBodyModel {
  double forearm_com_fraction = 0.5;  // c: a bar's centre of mass at B_i + c (C_i - B_i)
  double bar_inertia = 0.0430;        // one bar, centroidal, about a transverse axis (kg m^2)
  double bar_axial_inertia = 5.2e-5;  // one bar, about its own axis (no energy: zero spin)

  // Bars as two point masses, w m_bar at C_i and (1 - w) m_bar at B_i: c = w,
  // I = w (1 - w) m_bar l2^2, axial 0 (the prototype the simplified model describes exactly).
  static RigidBodyModel point_mass_bars(double w, double m_bar, double l2);
  // Throws ParameterError for c outside [0, 1], a negative inertia or an axial inertia above
  // twice the transverse one (no rigid body has it).
  void validate() const;
};

// Projected Newton-Euler (Kane) in x: M x_ddot + h = J^T tau.
void rigid_body_dynamics(const Geometry& geom, const RigidBodyModel& model, const State& s,
                         const Vec3& xdot, RigidBodyDynamics& out);

// The base parameters (docs/MODEL.md section 8.2): with |v_C - v_B| = l2 |w_f| the forearm pair's
// kinetic energy splits exactly, and theta_b = [m_platform + 3 c m_f, I_a(c), K_a(c),
// Delta I_f = I_f - c (1 - c) m_f l2^2] with m_f = 2 m_bar, I_f = 2 bar_inertia,
// I_a(c) = I_arm + k^2 (J_g + J_m) + m_arm d1^2 + (m_elbow + (1 - c) m_f) l1^2 and
// K_a(c) = g (m_arm d1 + (m_elbow + (1 - c) m_f) l1): the simplified model's theta at w = c, and
// Delta I_f. Y_b theta_b = M x_ddot + h: the simplified regressor's columns and
// sum_i J_w,i^T (J_w,i x_ddot + w0_i) for Delta I_f.
using BaseRegressor = Eigen::Matrix<double, 3, 4>;
Eigen::Vector4d base_parameters(const MachineParams& params, const RigidBodyModel& model);
BaseRegressor base_regressor(const Geometry& geom, const State& s, const Vec3& xdot,
                             const Vec3& xddot);

// Energies computed body by body from their velocities and heights (not from M); V = 0 at z = 0.
double kinetic_energy(const Geometry& geom, const RigidBodyModel& model, const State& s,
                      const Vec3& xdot);
double potential_energy(const Geometry& geom, const RigidBodyModel& model, const State& s);

}  // namespace pkmlab::delta
