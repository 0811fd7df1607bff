#include "core/machines/hexapod/rigid_body_model.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/machines/fixed_state.hpp"

namespace pkmlab::hexapod {

namespace {

void check_non_negative(const char* key, double value, const char* what) {
  if (!std::isfinite(value) || value < 0.0)
    throw ParameterError(std::string("prototype.") + key, value,
                         std::string(what) + " must be finite and non-negative");
}

void check_axial(const char* key, double axial, const char* transverse_key, double transverse) {
  if (axial > 2.0 * transverse)
    throw ParameterError(std::string("prototype.") + key, axial,
                         std::string("exceeds twice the transverse inertia prototype.") +
                             transverse_key + " = " + ParameterError::format_value(transverse) +
                             " kg m^2 (the triangle inequality of a rigid body)");
}

}  // namespace

void RigidBodyModel::validate() const {
  check_non_negative("cylinder_com", cylinder_com, "a centre-of-mass distance");
  check_non_negative("cylinder_inertia", cylinder_inertia, "centroidal inertia");
  check_non_negative("cylinder_axial_inertia", cylinder_axial_inertia, "axial inertia");
  check_non_negative("rod_com", rod_com, "a centre-of-mass distance");
  check_non_negative("rod_inertia", rod_inertia, "centroidal inertia");
  check_non_negative("rod_axial_inertia", rod_axial_inertia, "axial inertia");
  check_axial("cylinder_axial_inertia", cylinder_axial_inertia, "cylinder_inertia",
              cylinder_inertia);
  check_axial("rod_axial_inertia", rod_axial_inertia, "rod_inertia", rod_inertia);
}

// The formulas are the header's. Every leg body's velocity and acceleration go through the
// platform joint's (u, a_P), so a leg is reduced to K and F at P_i^w in 3-space first and mapped
// by A_P once: A_P^T K A_P = [K, -K [r]x; [r]x K, -[r]x K [r]x], A_P^T F = (F, r x F).
void rigid_body_dynamics(const Geometry& geom, const RigidBodyModel& model, const State& s,
                         const Vec6& xdot, RigidBodyDynamics& result) {
  FixedRigidBodyDynamics<6> out(result);
  const MachineParams& mp = geom.params();
  const Masses& m = mp.masses;
  const Vec3 g_vec(0.0, 0.0, -mp.g);
  const Vec3 v = xdot.head<3>(), omega = xdot.tail<3>();
  const Mat3 I3 = Mat3::Identity();
  const Mat3 I_O = s.R * mp.platform_inertia.asDiagonal() * s.R.transpose();
  out.M.setZero();
  out.M.topLeftCorner<3, 3>() = m.m_platform * I3;
  out.M.bottomRightCorner<3, 3>() = I_O;
  out.h.head<3>() = -m.m_platform * g_vec;
  out.h.tail<3>() = omega.cross(I_O * omega);
  const double m_c = m.m_cylinder, m_r = m.m_rod;
  const double c_c = model.cylinder_com, c_r = model.rod_com;
  const double I_t = model.cylinder_inertia + model.rod_inertia;
  for (int i = 0; i < 6; ++i) {
    const Vec3& r = s.r[i];
    const Vec3& n = s.n[i];
    const Vec3 u = v + omega.cross(r);
    const Vec3 a0P = omega.cross(omega.cross(r));
    Mat3 K;
    Vec3 F;
    const double L = s.qf(i);
    const Mat3 N = (I3 - n * n.transpose()) / L;
    const Vec3 ndot = N * u;
    const double rate = 2.0 * n.dot(u) / L;  // 2 L_dot / L
    const Vec3 n0 = N * a0P - ndot.squaredNorm() * n - rate * ndot;
    const Vec3 w_l = n.cross(ndot);
    const Vec3 alpha0 = n.cross(a0P) / L - rate * w_l;
    const Mat3 D_c = c_c * N;
    const Mat3 D_r = I3 - c_r * N;
    const Mat3 D_w = skew(n) / L;
    const Vec3 a0c = c_c * n0;
    const Vec3 a0r = a0P - c_r * n0;
    K.noalias() = m_c * D_c.transpose() * D_c;
    K.noalias() += m_r * D_r.transpose() * D_r;
    K.noalias() += I_t * D_w.transpose() * D_w;
    F.noalias() = D_c.transpose() * (m_c * (a0c - g_vec));
    F.noalias() += D_r.transpose() * (m_r * (a0r - g_vec));
    F.noalias() += D_w.transpose() * (I_t * alpha0);
    const Mat3 S = skew(r);
    const Mat3 KS = K * S;
    out.M.topLeftCorner<3, 3>() += K;
    out.M.topRightCorner<3, 3>() -= KS;
    out.M.bottomLeftCorner<3, 3>() -= KS.transpose();
    out.M.bottomRightCorner<3, 3>().noalias() -= S * KS;
    out.h.head<3>() += F;
    out.h.tail<3>() += r.cross(F);
  }
}

// Independent of rigid_body_dynamics: each body's centre-of-mass velocity and angular velocity
// from the platform joint's velocity, and the legs' full inertia tensors (the axial part meets a
// zero component of w_l).
double kinetic_energy(const Geometry& geom, const RigidBodyModel& model, const State& s,
                      const Vec6& xdot) {
  const MachineParams& mp = geom.params();
  const Masses& m = mp.masses;
  const Vec3 v = xdot.head<3>(), omega = xdot.tail<3>();
  const Vec3 omega_p = s.R.transpose() * omega;  // in the platform frame
  double T = 0.5 * m.m_platform * v.squaredNorm() +
             0.5 * omega_p.dot(mp.platform_inertia.cwiseProduct(omega_p));
  for (int i = 0; i < 6; ++i) {
    const Vec3& n = s.n[i];
    const Vec3 u = v + omega.cross(s.r[i]);
    const double L = s.qf(i);
    const Vec3 ndot = (u - n * n.dot(u)) / L;
    const Vec3 w_l = n.cross(ndot);
    const Vec3 v_c = model.cylinder_com * ndot;
    const Vec3 v_r = u - model.rod_com * ndot;
    const Mat3 axial = n * n.transpose();
    const Mat3 I_c =
        model.cylinder_inertia * (Mat3::Identity() - axial) + model.cylinder_axial_inertia * axial;
    const Mat3 I_r =
        model.rod_inertia * (Mat3::Identity() - axial) + model.rod_axial_inertia * axial;
    T += 0.5 * m.m_cylinder * v_c.squaredNorm() + 0.5 * m.m_rod * v_r.squaredNorm() +
         0.5 * w_l.dot((I_c + I_r) * w_l);
  }
  return T;
}

double potential_energy(const Geometry& geom, const RigidBodyModel& model, const State& s) {
  const MachineParams& mp = geom.params();
  const Masses& m = mp.masses;
  double V = m.m_platform * s.pos.z();
  for (int i = 0; i < 6; ++i) {
    const double z_B = geom.B(i).z(), z_P = s.pos.z() + s.r[i].z();
    V += m.m_cylinder * (z_B + model.cylinder_com * s.n[i].z()) +
         m.m_rod * (z_P - model.rod_com * s.n[i].z());
  }
  return mp.g * V;
}

}  // namespace pkmlab::hexapod
