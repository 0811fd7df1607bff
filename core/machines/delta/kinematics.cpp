#include "core/machines/delta/kinematics.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/machines/leg_kinematics.hpp"

namespace pkmlab::delta {

namespace {

const Vec3 kEz(0.0, 0.0, 1.0);

}  // namespace

// Arm i: with d = C_i - A_i = p + (r3 - r0) e_i, x = d^T e_i, z = d_z, the closure
// ||d - l1 r_i||^2 = l2^2 reads x cos q - z sin q = K, K = (||d||^2 + l1^2 - l2^2) / (2 l1).
// (cos q, -sin q) is the unit vector whose projection on (x, z) is K: with R^2 = x^2 + z^2 and
// rho = sqrt(R^2 - K^2), (cos q, -sin q) = (K (x, z) + s rho (-z, x)) / R^2, s = +-1; the larger
// cos q (elbows out) is s = -sign(z).
void compute_kinematics(const Geometry& geom, const Vec3& p, State& s,
                        const SingularityLimits& limits) {
  const MachineParams& m = geom.params();
  s.pf = p;
  for (int i = 0; i < 3; ++i) {
    const Vec3 d = p + (m.r3 - m.r0) * geom.e(i);
    const double x = d.dot(geom.e(i)), z = d.z();
    const double R2 = x * x + z * z;
    const double K = (d.squaredNorm() + m.l1 * m.l1 - m.l2 * m.l2) / (2.0 * m.l1);
    const double radicand = R2 - K * K;
    if (!(radicand >= 0.0) || !(R2 > 0.0)) {
      throw KinematicsError(
          KinematicsError::Kind::Unreachable,
          "point p = " + vec_text(p) + " m is unreachable: arm " + std::to_string(i + 1) +
              " cannot reach it (R^2 - K^2 = " + std::to_string(radicand) + " m^2 < 0)");
    }
    const double rho = std::sqrt(radicand);
    const double sgn = z > 0.0 ? -1.0 : 1.0;
    const double c = (K * x - sgn * rho * z) / R2;
    const double sn = -(K * z + sgn * rho * x) / R2;
    s.qf(i) = std::atan2(sn, c);
    s.cos_q(i) = std::cos(s.qf(i));
    s.sin_q(i) = std::sin(s.qf(i));
    s.r[i] = s.cos_q(i) * geom.e(i) - s.sin_q(i) * kEz;
    s.t[i] = -s.sin_q(i) * geom.e(i) - s.cos_q(i) * kEz;
    s.B[i] = geom.A(i) + m.l1 * s.r[i];
    s.C[i] = p + m.r3 * geom.e(i);
    s.u[i] = (s.C[i] - s.B[i]) / m.l2;
    s.lambda(i) = s.u[i].dot(s.t[i]);
    s.Jx.row(i) = s.u[i].transpose();
  }
  finish_leg_jacobian(p, s.lambda, s.Jx, m.l1, limits, "u_i^T t_i", s.Jf, s.Jf_inv);
}

Vec3 inverse_kinematics(const Geometry& geom, const Vec3& p) {
  State s;
  compute_kinematics(geom, p, s, SingularityLimits{0.0, 0.0});
  return s.qf;
}

// q_ddot_i = J_i x_ddot + (|v_C - v_B|^2 + q_dot_i^2 l1 l2 u_i^T r_i) / (l1 l2 lambda_i), from the
// closure differentiated twice (v_B = q_dot l1 t_i, d(l1 t_i)/dt = -q_dot l1 r_i).
Vec3 jdot_times_xdot(const Geometry& geom, const State& s, const Vec3& xdot) {
  const double l1 = geom.l1(), l2 = geom.l2();
  const Vec3 qdot = s.Jf * xdot;
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    const Vec3 rel = xdot - qdot(i) * l1 * s.t[i];  // v_C - v_B
    out(i) = (rel.squaredNorm() + qdot(i) * qdot(i) * l1 * l2 * s.u[i].dot(s.r[i])) /
             (l1 * l2 * s.lambda(i));
  }
  return out;
}

// J_i = u_i^T / (l1 lambda_i): J_dot_i = u_dot^T / (l1 lambda) - lambda_dot u^T / (l1 lambda^2),
// u_dot = (v_C - v_B) / l2, lambda_dot = u_dot^T t - q_dot u^T r.
Mat3 jdot(const Geometry& geom, const State& s, const Vec3& xdot) {
  const double l1 = geom.l1(), l2 = geom.l2();
  const Vec3 qdot = s.Jf * xdot;
  Mat3 out;
  for (int i = 0; i < 3; ++i) {
    const Vec3 u_dot = (xdot - qdot(i) * l1 * s.t[i]) / l2;
    const double lam = s.lambda(i);
    const double lam_dot = u_dot.dot(s.t[i]) - qdot(i) * s.u[i].dot(s.r[i]);
    out.row(i) = u_dot.transpose() / (l1 * lam) - (lam_dot / (l1 * lam * lam)) * s.u[i].transpose();
  }
  return out;
}

SingularityMeasures singularity_measures(const State& s) {
  return leg_singularity_measures(s.lambda, s.Jx, s.Jf);
}

std::array<Vec3, 3> elbows(const Geometry& geom, const Vec3& q) {
  std::array<Vec3, 3> B;
  for (int i = 0; i < 3; ++i)
    B[i] = geom.A(i) + geom.l1() * (std::cos(q(i)) * geom.e(i) - std::sin(q(i)) * kEz);
  return B;
}

namespace {

// The upward normal of the plane through the spheres' centres D_i = B_i - r3 e_i.
Vec3 centres_normal(const std::array<Vec3, 3>& D) {
  Vec3 n = (D[1] - D[0]).cross(D[2] - D[0]);
  if (n.z() < 0.0) n = -n;
  return n;
}

}  // namespace

FkResult forward_kinematics(const Geometry& geom, const Vec3& q, const Vec3& guess,
                            const FkOptions& options) {
  const double l2 = geom.l2();
  const std::array<Vec3, 3> B = elbows(geom, q);
  // |det DF| at home is of order (2 l2)^3; below 1e-14 of that the forearms' directions degenerate.
  const double det_floor = 1e-14 * 8.0 * l2 * l2 * l2;
  return newton_forward_kinematics(
      q, guess, options, det_floor, "rad",
      [&](const Vec3& p, Vec3& F, Mat3& DF) {
        for (int i = 0; i < 3; ++i) {
          const Vec3 rel = p + geom.r3() * geom.e(i) - B[i];  // C_i - B_i
          F(i) = rel.squaredNorm() - l2 * l2;
          DF.row(i) = 2.0 * rel.transpose();
        }
      },
      [&](const Vec3& p) {
        std::array<Vec3, 3> D;
        for (int i = 0; i < 3; ++i) D[i] = B[i] - geom.r3() * geom.e(i);
        if (!((p - D[0]).dot(centres_normal(D)) < 0.0))
          throw KinematicsError(
              KinematicsError::Kind::NotConverged,
              "forward kinematics converged to the upper assembly mode at p = " + vec_text(p) +
                  " m from guess " + vec_text(guess) + " m, q = " + vec_text(q) + " rad");
      });
}

// Trilateration with equal radii: ex along D_2 - D_1, ey in the plane of the centres, ez normal;
// p = D_1 + x ex + y ey + z ez with x = d/2, y = (i^2 + j^2 - 2 i x) / (2 j), z = -+sqrt(l2^2 - x^2
// - y^2), the sign taking the point below the plane.
Vec3 forward_kinematics_three_spheres(const Geometry& geom, const Vec3& q) {
  const std::array<Vec3, 3> B = elbows(geom, q);
  std::array<Vec3, 3> D;
  for (int k = 0; k < 3; ++k) D[k] = B[k] - geom.r3() * geom.e(k);
  const double d = (D[1] - D[0]).norm();
  const Vec3 ex = (D[1] - D[0]) / d;
  const double i = ex.dot(D[2] - D[0]);
  const Vec3 ey_raw = D[2] - D[0] - i * ex;
  const double j = ey_raw.norm();
  if (!(j > 1e-12 * d))
    throw KinematicsError(
        KinematicsError::Kind::Singular,
        "three-sphere forward kinematics: collinear centres for q = " + vec_text(q) + " rad");
  const Vec3 ey = ey_raw / j;
  const Vec3 ez = ex.cross(ey);
  const double x = 0.5 * d;
  const double y = (i * i + j * j - 2.0 * i * x) / (2.0 * j);
  const double z2 = geom.l2() * geom.l2() - x * x - y * y;
  if (!(z2 >= 0.0))
    throw KinematicsError(
        KinematicsError::Kind::Unreachable,
        "three-sphere forward kinematics: the spheres do not meet for q = " + vec_text(q) + " rad");
  const double z = ez.z() > 0.0 ? -std::sqrt(z2) : std::sqrt(z2);
  return D[0] + x * ex + y * ey + z * ez;
}

}  // namespace pkmlab::delta
