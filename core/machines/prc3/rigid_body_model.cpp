#include "core/machines/prc3/rigid_body_model.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace pkmlab::prc3 {

RigidBodyModel RigidBodyModel::uniform_rods(const Masses& masses, double leg_length, double g) {
  return {masses, 0.5, masses.m_l * leg_length * leg_length / 12.0, g};
}

RigidBodyModel RigidBodyModel::point_mass_legs(const Masses& masses, double w, double leg_length,
                                               double g) {
  return {masses, w, w * (1.0 - w) * masses.m_l * leg_length * leg_length, g};
}

void RigidBodyModel::validate() const {
  masses.validate("masses");
  if (!std::isfinite(leg_com_fraction) || leg_com_fraction < 0.0 || leg_com_fraction > 1.0)
    throw ParameterError("prototype.leg_com_fraction", leg_com_fraction, "must lie in [0, 1]");
  if (!std::isfinite(leg_inertia) || leg_inertia < 0.0)
    throw ParameterError("prototype.leg_inertia", leg_inertia,
                         "centroidal inertia must be finite and non-negative");
  if (!std::isfinite(g) || g < 0.0)
    throw ParameterError("machine.g", g, "must be finite and non-negative");
}

// Projected Newton-Euler (Kane) in the generalised coordinates x: each body's velocity is
// v_b = J_b x_dot and its acceleration a_b = J_b x_ddot + a0_b; then
//   M = sum m_b J_b^T J_b + sum I_l J_th^T J_th,
//   h = sum J_b^T m_b (a0_b - g_vec) + sum J_th^T I_l th_ddot0.
void rigid_body_dynamics(const Geometry& geom, const RigidBodyModel& model, const State& s,
                         const Vec3& xdot, RigidBodyDynamics& result) {
  FixedRigidBodyDynamics<3> out(result);
  const Masses& m = model.masses;
  const double c = model.leg_com_fraction;
  const Vec3 g_vec(0.0, -model.g, 0.0);
  const Vec3 jdx = jdot_times_xdot(geom, s, xdot);
  // Platform: J_b = I, a0 = 0.
  out.M = m.m_p * Mat3::Identity();
  out.h = -m.m_p * g_vec;
  for (int i = 0; i < 3; ++i) {
    const Vec3& d0 = geom.d0(i);
    const Mat3 JC = d0 * s.Jf.row(i);  // slider: v_C = d0 (J_i x_dot)
    const Vec3 a0C = jdx(i) * d0;      // a_C = d0 (J_i x_ddot + (J_dot x_dot)_i)
    const Mat3& JB = geom.P(i);        // leg's lower end: v_B = P_i x_dot
    const Mat3 JG = (1.0 - c) * JC + c * JB;
    const Vec3 a0G = (1.0 - c) * a0C;
    // Leg rotation rate about s_i0: th_dot = n^T (v_B - v_C) / l.
    const Eigen::RowVector3d Jth = s.n[i].transpose() * (JB - JC) / geom.l();
    const double th0 = -s.n[i].dot(a0C) / geom.l();
    out.M.noalias() += m.m_s * JC.transpose() * JC + m.m_l * JG.transpose() * JG +
                       model.leg_inertia * Jth.transpose() * Jth;
    out.h.noalias() += m.m_s * JC.transpose() * (a0C - g_vec) +
                       m.m_l * JG.transpose() * (a0G - g_vec) +
                       (model.leg_inertia * th0) * Jth.transpose();
  }
}

Eigen::Vector4d base_parameters(const RigidBodyModel& model, double leg_length) {
  const Masses& m = model.masses;
  const double c = model.leg_com_fraction;
  return Eigen::Vector4d(m.m_s + (1.0 - c) * m.m_l, m.m_p + 3.0 * c * m.m_l, c * m.m_l,
                         model.leg_inertia - c * (1.0 - c) * m.m_l * leg_length * leg_length);
}

BaseRegressor base_regressor(const Geometry& geom, const State& s, const Vec3& xdot,
                             const Vec3& xddot) {
  const double g = geom.params().g;
  const Mat3& s0 = geom.s0_matrix();
  const Vec3 jdx = jdot_times_xdot(geom, s, xdot);
  BaseRegressor Y;
  Y.col(0) = s.Jf.transpose() * (s.Jf * xddot + jdx - g * geom.sin_alpha() * Vec3::Ones());
  Y.col(1) = xddot + Vec3(0.0, g, 0.0);
  Y.col(2) = -(s0.transpose() * (s0 * xddot));
  Y.col(3).setZero();
  for (int i = 0; i < 3; ++i) {
    const Vec3& d0 = geom.d0(i);
    const Mat3 JC = d0 * s.Jf.row(i);
    const Eigen::RowVector3d Jth = s.n[i].transpose() * (geom.P(i) - JC) / geom.l();
    const double th0 = -s.n[i].dot(jdx(i) * d0) / geom.l();
    Y.col(3) += (Jth.dot(xddot) + th0) * Jth.transpose();
  }
  return Y;
}

double kinetic_energy(const Geometry& geom, const RigidBodyModel& model, const State& s,
                      const Vec3& xdot) {
  const Masses& m = model.masses;
  const double c = model.leg_com_fraction;
  double T = 0.5 * m.m_p * xdot.squaredNorm();
  const Vec3 qdot = s.Jf * xdot;
  for (int i = 0; i < 3; ++i) {
    const Vec3 vC = qdot(i) * geom.d0(i);
    const Vec3 vB = geom.P(i) * xdot;
    const Vec3 vG = (1.0 - c) * vC + c * vB;
    const double th_dot = s.n[i].dot(vB - vC) / geom.l();
    T += 0.5 * m.m_s * vC.squaredNorm() + 0.5 * m.m_l * vG.squaredNorm() +
         0.5 * model.leg_inertia * th_dot * th_dot;
  }
  return T;
}

double potential_energy(const Geometry& geom, const RigidBodyModel& model, const State& s) {
  (void)geom;
  const Masses& m = model.masses;
  const double c = model.leg_com_fraction;
  double V = m.m_p * model.g * s.pf.y();
  for (int i = 0; i < 3; ++i) {
    const Vec3 G = s.C[i] + c * (s.B[i] - s.C[i]);
    V += m.m_s * model.g * s.C[i].y() + m.m_l * model.g * G.y();
  }
  return V;
}

}  // namespace pkmlab::prc3
