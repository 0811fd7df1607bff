// The 3-PRC's rigid-body model: the virtual prototype (docs/MODEL.md section 4; the paper's ADAMS
// model).
// Bodies: platform (translation), three sliders (along the rails), three legs rotating about s_i0.
#pragma once

#include "core/machine.hpp"
#include "core/machines/prc3/geometry.hpp"
#include "core/machines/prc3/kinematics.hpp"
#include "core/types.hpp"

namespace pkmlab::prc3 {

struct RigidBodyModel {
  Masses masses;                                  // true masses
  double leg_com_fraction = 0.5;                  // c: centre of mass at C_i + c (B_i - C_i)
  double leg_inertia = 0.906 * 0.4 * 0.4 / 12.0;  // centroidal inertia about s_i0 (kg m^2)
  double g = 9.807;

  // Legs as uniform slender rods: c = 1/2, I = m_l l^2 / 12.
  static RigidBodyModel uniform_rods(const Masses& masses, double leg_length, double g);
  // Legs as two point masses, (1 - w) m_l at C_i and w m_l at B_i: c = w, I = w (1 - w) m_l l^2.
  static RigidBodyModel point_mass_legs(const Masses& masses, double w, double leg_length,
                                        double g);
  // Throws ParameterError for non-positive masses, c outside [0, 1] or a negative inertia.
  void validate() const;
};

void rigid_body_dynamics(const Geometry& geom, const RigidBodyModel& model, const State& s,
                         const Vec3& xdot, RigidBodyDynamics& out);

// The base parameters (docs/MODEL.md section 8.2): with |v_B - v_C| = l |theta_dot| the kinetic
// energy splits exactly into theta_b = [m_s + (1 - c) m_l, m_p + 3 c m_l, c m_l,
// Delta I = I_l - c (1 - c) m_l l^2], and so does the potential energy. Y_b theta_b = M x_ddot + h:
// the simplified regressor's slider and platform columns, -s_0^T s_0 x_ddot for c m_l and
// sum_i J_th,i^T (J_th,i x_ddot + th0_i) for Delta I.
using BaseRegressor = Eigen::Matrix<double, 3, 4>;
Eigen::Vector4d base_parameters(const RigidBodyModel& model, double leg_length);
BaseRegressor base_regressor(const Geometry& geom, const State& s, const Vec3& xdot,
                             const Vec3& xddot);

// Energies computed body by body from their velocities and heights (not from M).
double kinetic_energy(const Geometry& geom, const RigidBodyModel& model, const State& s,
                      const Vec3& xdot);
double potential_energy(const Geometry& geom, const RigidBodyModel& model, const State& s);

}  // namespace pkmlab::prc3
