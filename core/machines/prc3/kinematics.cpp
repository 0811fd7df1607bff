#include "core/machines/prc3/kinematics.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/machines/leg_kinematics.hpp"

namespace pkmlab::prc3 {

void compute_kinematics(const Geometry& geom, const Vec3& p, State& s,
                        const SingularityLimits& limits) {
  const double l = geom.l();
  s.pf = p;
  for (int i = 0; i < 3; ++i) {
    const Vec3 B = geom.P(i) * p + geom.b() * geom.r(i);
    const Vec3 w = B - geom.A(i);
    const double k = w.dot(geom.d0(i));
    const double radicand = k * k - w.squaredNorm() + l * l;
    if (!(radicand >= 0.0)) {
      throw KinematicsError(KinematicsError::Kind::Unreachable,
                            "point p = " + vec_text(p) + " m is unreachable: leg " +
                                std::to_string(i + 1) + " cannot reach it (radicand " +
                                std::to_string(radicand) + " m^2 < 0)");
    }
    const double d = k + std::sqrt(radicand);
    s.qf(i) = d;
    s.C[i] = geom.A(i) + d * geom.d0(i);
    s.B[i] = B;
    s.l0[i] = (w - d * geom.d0(i)) / l;
    s.n[i] = geom.s0(i).cross(s.l0[i]);
    s.lambda(i) = s.l0[i].dot(geom.d0(i));
    s.Jx.row(i) = s.l0[i].transpose();
  }
  finish_leg_jacobian(p, s.lambda, s.Jx, 1.0, limits, "l_i0^T d_i0", s.Jf, s.Jf_inv);
}

Vec3 inverse_kinematics(const Geometry& geom, const Vec3& p) {
  State s;
  compute_kinematics(geom, p, s, SingularityLimits{0.0, 0.0});
  return s.qf;
}

Vec3 jdot_times_xdot(const Geometry& geom, const State& s, const Vec3& xdot) {
  const Vec3 qdot = s.Jf * xdot;
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    const Vec3 rel = geom.P(i) * xdot - qdot(i) * geom.d0(i);  // B_dot - C_dot
    out(i) = rel.squaredNorm() / (geom.l() * s.lambda(i));
  }
  return out;
}

Mat3 jdot(const Geometry& geom, const State& s, const Vec3& xdot) {
  const Vec3 qdot = s.Jf * xdot;
  Mat3 out;
  for (int i = 0; i < 3; ++i) {
    const Vec3 l0_dot = (geom.P(i) * xdot - qdot(i) * geom.d0(i)) / geom.l();
    const double lam = s.lambda(i);
    out.row(i) =
        l0_dot.transpose() / lam - (l0_dot.dot(geom.d0(i)) / (lam * lam)) * s.l0[i].transpose();
  }
  return out;
}

SingularityMeasures singularity_measures(const State& s) {
  return leg_singularity_measures(s.lambda, s.Jx, s.Jf);
}

FkResult forward_kinematics(const Geometry& geom, const Vec3& q, const Vec3& guess,
                            const FkOptions& options) {
  const double l = geom.l();
  // |det DF| at home is of order (2 l)^3; below 1e-14 of that the legs' directions degenerate.
  const double det_floor = 1e-14 * 8.0 * l * l * l;
  Vec3 C[3];
  for (int i = 0; i < 3; ++i) C[i] = geom.A(i) + q(i) * geom.d0(i);
  const auto rel_at = [&](const Vec3& p, int i) {
    return Vec3(geom.P(i) * p + geom.b() * geom.r(i) - C[i]);  // B_i - C_i
  };
  return newton_forward_kinematics(
      q, guess, options, det_floor, "m",
      [&](const Vec3& p, Vec3& F, Mat3& DF) {
        for (int i = 0; i < 3; ++i) {
          const Vec3 rel = rel_at(p, i);
          F(i) = rel.squaredNorm() - l * l;
          DF.row(i) = 2.0 * (geom.P(i) * rel).transpose();
        }
      },
      [&](const Vec3& p) {
        // Accept only the assembly mode of the + branch of IK (l_i0^T d_i0 < 0 for every leg).
        for (int i = 0; i < 3; ++i)
          if (!(rel_at(p, i).dot(geom.d0(i)) < 0.0))
            throw KinematicsError(KinematicsError::Kind::NotConverged,
                                  "forward kinematics converged to another assembly mode (leg " +
                                      std::to_string(i + 1) + ") at p = " + vec_text(p) +
                                      " m from guess " + vec_text(guess) +
                                      " m, q = " + vec_text(q) + " m");
      });
}

}  // namespace pkmlab::prc3
