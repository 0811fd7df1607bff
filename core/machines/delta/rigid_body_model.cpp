#include "core/machines/delta/rigid_body_model.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace pkmlab::delta {

RigidBodyModel RigidBodyModel::point_mass_bars(double w, double m_bar, double l2) {
  return {w, w * (1.0 - w) * m_bar * l2 * l2, 0.0};
}

void RigidBodyModel::validate() const {
  if (!std::isfinite(forearm_com_fraction) || forearm_com_fraction < 0.0 ||
      forearm_com_fraction > 1.0)
    throw ParameterError("prototype.forearm_com_fraction", forearm_com_fraction,
                         "must lie in [0, 1]");
  if (!std::isfinite(bar_inertia) || bar_inertia < 0.0)
    throw ParameterError("prototype.bar_inertia", bar_inertia,
                         "centroidal inertia must be finite and non-negative");
  if (!std::isfinite(bar_axial_inertia) || bar_axial_inertia < 0.0)
    throw ParameterError("prototype.bar_axial_inertia", bar_axial_inertia,
                         "axial inertia must be finite and non-negative");
  if (bar_axial_inertia > 2.0 * bar_inertia)
    throw ParameterError("prototype.bar_axial_inertia", bar_axial_inertia,
                         "exceeds twice the transverse inertia prototype.bar_inertia = " +
                             ParameterError::format_value(bar_inertia) +
                             " kg m^2 (the triangle inequality of a rigid body)");
}

namespace {

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

}  // namespace

// Each body's velocity is J_b x_dot and its acceleration J_b x_ddot + a0_b (q_ddot_i = J_i x_ddot
// + (J_dot x_dot)_i, v_B = q_dot_i l1 t_i, d(t_i)/dt = -q_dot_i r_i):
//   upper arm (rotation)  J_q = J_i,                      q0 = (J_dot x_dot)_i
//   its centre of mass    J_A = (d1 / l1) J_B,            a0_A = (d1 / l1) a0_B
//   elbow B_i             J_B = l1 t_i J_i,               a0_B = l1 t_i q0 - q_dot^2 l1 r_i
//   forearm c. of mass    J_G = (1 - c) J_B + c I,        a0_G = (1 - c) a0_B
//   forearm rotation      J_w = [u]x (I - J_B) / l2,      w0 = -u x a0_B / l2
// (d(u)/dt = (v_C - v_B) / l2 makes the other term of w_dot vanish). Then
//   M = sum m_b J_b^T J_b + sum I J^T J,   h = sum J_b^T m_b (a0_b - g_vec) + sum J^T I (q0, w0).
void rigid_body_dynamics(const Geometry& geom, const RigidBodyModel& model, const State& s,
                         const Vec3& xdot, RigidBodyDynamics& result) {
  FixedRigidBodyDynamics<3> out(result);
  const MachineParams& mp = geom.params();
  const Masses& m = mp.masses;
  const double c = model.forearm_com_fraction, l1 = mp.l1, l2 = mp.l2;
  const double arm_ratio = mp.arm.com_distance / l1;
  const double I_rot = mp.arm.inertia + mp.arm.reflected_inertia();  // pure rotation about a_i
  const double I_f = 2.0 * model.bar_inertia, m_f = m.m_pair();
  const Vec3 g_vec(0.0, 0.0, -mp.g);
  const Vec3 jdx = jdot_times_xdot(geom, s, xdot);
  const Vec3 qdot = s.Jf * xdot;
  out.M = m.m_platform * Mat3::Identity();
  out.h = -m.m_platform * g_vec;
  for (int i = 0; i < 3; ++i) {
    const Eigen::RowVector3d Ji = s.Jf.row(i);
    const Vec3 b = l1 * s.t[i];
    const Mat3 JB = b * Ji;
    const Vec3 a0B = jdx(i) * b - (qdot(i) * qdot(i) * l1) * s.r[i];
    const Mat3 JA = arm_ratio * JB;
    const Vec3 a0A = arm_ratio * a0B;
    const Mat3 JG = (1.0 - c) * JB + c * Mat3::Identity();
    const Vec3 a0G = (1.0 - c) * a0B;
    const Mat3 Su = skew(s.u[i]);
    const Mat3 Jw = Su * (Mat3::Identity() - JB) / l2;
    const Vec3 w0 = -(Su * a0B) / l2;
    out.M.noalias() += I_rot * Ji.transpose() * Ji + m.m_arm * JA.transpose() * JA +
                       m.m_elbow * JB.transpose() * JB + m_f * JG.transpose() * JG +
                       I_f * Jw.transpose() * Jw;
    out.h.noalias() += (I_rot * jdx(i)) * Ji.transpose() +
                       m.m_arm * JA.transpose() * (a0A - g_vec) +
                       m.m_elbow * JB.transpose() * (a0B - g_vec) +
                       m_f * JG.transpose() * (a0G - g_vec) + I_f * Jw.transpose() * w0;
  }
}

Eigen::Vector4d base_parameters(const MachineParams& params, const RigidBodyModel& model) {
  const Masses& m = params.masses;
  const ArmParams& arm = params.arm;
  const double c = model.forearm_com_fraction, m_f = m.m_pair();
  const double m_elbow_end = m.m_elbow + (1.0 - c) * m_f;
  return Eigen::Vector4d(m.m_platform + 3.0 * c * m_f,
                         arm.arm_inertia_about_axis(m.m_arm) + arm.reflected_inertia() +
                             m_elbow_end * params.l1 * params.l1,
                         params.g * (m.m_arm * arm.com_distance + m_elbow_end * params.l1),
                         2.0 * model.bar_inertia - c * (1.0 - c) * m_f * params.l2 * params.l2);
}

BaseRegressor base_regressor(const Geometry& geom, const State& s, const Vec3& xdot,
                             const Vec3& xddot) {
  const MachineParams& mp = geom.params();
  const Vec3 jdx = jdot_times_xdot(geom, s, xdot);
  const Vec3 qdot = s.Jf * xdot;
  BaseRegressor Y;
  Y.col(0) = xddot + Vec3(0.0, 0.0, mp.g);
  Y.col(1) = s.Jf.transpose() * (s.Jf * xddot + jdx);
  Y.col(2) = -(s.Jf.transpose() * s.cos_q);
  Y.col(3).setZero();
  for (int i = 0; i < 3; ++i) {
    const Vec3 b = mp.l1 * s.t[i];
    const Mat3 JB = b * s.Jf.row(i);
    const Vec3 a0B = jdx(i) * b - (qdot(i) * qdot(i) * mp.l1) * s.r[i];
    const Mat3 Su = skew(s.u[i]);
    const Mat3 Jw = Su * (Mat3::Identity() - JB) / mp.l2;
    const Vec3 w0 = -(Su * a0B) / mp.l2;
    Y.col(3).noalias() += Jw.transpose() * (Jw * xddot + w0);
  }
  return Y;
}

double kinetic_energy(const Geometry& geom, const RigidBodyModel& model, const State& s,
                      const Vec3& xdot) {
  const MachineParams& mp = geom.params();
  const Masses& m = mp.masses;
  const double c = model.forearm_com_fraction;
  const Vec3 qdot = s.Jf * xdot;
  double T = 0.5 * m.m_platform * xdot.squaredNorm();
  for (int i = 0; i < 3; ++i) {
    const Vec3 vB = qdot(i) * mp.l1 * s.t[i];
    const Vec3 vA = qdot(i) * mp.arm.com_distance * s.t[i];  // the upper arm's centre of mass
    const Vec3 vG = (1.0 - c) * vB + c * xdot;
    const Vec3 w_f = s.u[i].cross(xdot - vB) / mp.l2;  // each bar's angular velocity
    T += 0.5 * (mp.arm.inertia + mp.arm.reflected_inertia()) * qdot(i) * qdot(i) +
         0.5 * m.m_arm * vA.squaredNorm() + 0.5 * m.m_elbow * vB.squaredNorm() +
         0.5 * m.m_pair() * vG.squaredNorm() + 2.0 * 0.5 * model.bar_inertia * w_f.squaredNorm();
  }
  return T;
}

double potential_energy(const Geometry& geom, const RigidBodyModel& model, const State& s) {
  const MachineParams& mp = geom.params();
  const Masses& m = mp.masses;
  const double c = model.forearm_com_fraction;
  double V = m.m_platform * s.pf.z();
  for (int i = 0; i < 3; ++i) {
    const double zA = geom.A(i).z() + mp.arm.com_distance * s.r[i].z();
    const double zG = (1.0 - c) * s.B[i].z() + c * s.C[i].z();
    V += m.m_arm * zA + m.m_elbow * s.B[i].z() + m.m_pair() * zG;
  }
  return mp.g * V;
}

}  // namespace pkmlab::delta
