#include "core/machines/prc3/kinematics.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "core/errors.hpp"

namespace pkmlab::prc3 {

namespace {

std::string vec_str(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%.9g, %.9g, %.9g]", v.x(), v.y(), v.z());
  return buf;
}

}  // namespace

void compute_kinematics(const Geometry& geom, const Vec3& p, State& s,
                        const SingularityLimits& limits) {
  const double l = geom.l();
  s.p = p;
  for (int i = 0; i < 3; ++i) {
    const Vec3 B = geom.P(i) * p + geom.b() * geom.r(i);
    const Vec3 w = B - geom.A(i);
    const double k = w.dot(geom.d0(i));
    const double radicand = k * k - w.squaredNorm() + l * l;
    if (!(radicand >= 0.0)) {
      throw KinematicsError(KinematicsError::Kind::Unreachable,
                            "point p = " + vec_str(p) + " m is unreachable: leg " +
                                std::to_string(i + 1) + " cannot reach it (radicand " +
                                std::to_string(radicand) + " m^2 < 0)");
    }
    const double d = k + std::sqrt(radicand);
    s.q(i) = d;
    s.C[i] = geom.A(i) + d * geom.d0(i);
    s.B[i] = B;
    s.l0[i] = (w - d * geom.d0(i)) / l;
    s.n[i] = geom.s0(i).cross(s.l0[i]);
    s.lambda(i) = s.l0[i].dot(geom.d0(i));
    s.Jx.row(i) = s.l0[i].transpose();
  }
  const double min_lambda = s.lambda.cwiseAbs().minCoeff();
  if (min_lambda < limits.min_abs_lambda) {
    throw KinematicsError(KinematicsError::Kind::Singular,
                          "singular configuration at p = " + vec_str(p) +
                              " m: min |l_i0^T d_i0| = " + std::to_string(min_lambda) + " < " +
                              std::to_string(limits.min_abs_lambda));
  }
  const double det = s.Jx.determinant();
  if (std::abs(det) < limits.min_abs_det_jx) {
    throw KinematicsError(KinematicsError::Kind::Singular,
                          "singular configuration at p = " + vec_str(p) +
                              " m: |det J_x| = " + std::to_string(std::abs(det)) + " < " +
                              std::to_string(limits.min_abs_det_jx));
  }
  s.J = s.lambda.cwiseInverse().asDiagonal() * s.Jx;
  s.J_inv = s.J.inverse();
}

Vec3 inverse_kinematics(const Geometry& geom, const Vec3& p) {
  State s;
  compute_kinematics(geom, p, s, SingularityLimits{0.0, 0.0});
  return s.q;
}

Vec3 jdot_times_xdot(const Geometry& geom, const State& s, const Vec3& xdot) {
  const Vec3 qdot = s.J * xdot;
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    const Vec3 rel = geom.P(i) * xdot - qdot(i) * geom.d0(i);  // B_dot - C_dot
    out(i) = rel.squaredNorm() / (geom.l() * s.lambda(i));
  }
  return out;
}

Mat3 jdot(const Geometry& geom, const State& s, const Vec3& xdot) {
  const Vec3 qdot = s.J * xdot;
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
  SingularityMeasures m;
  m.min_abs_lambda = s.lambda.cwiseAbs().minCoeff();
  m.det_jx = s.Jx.determinant();
  Eigen::JacobiSVD<Mat3> svd(s.J);
  const Vec3 sv = svd.singularValues();
  m.cond_j = sv(2) > 0 ? sv(0) / sv(2) : INFINITY;
  return m;
}

FkResult forward_kinematics(const Geometry& geom, const Vec3& q, const Vec3& guess,
                            const FkOptions& options) {
  const double l = geom.l();
  Vec3 p = guess;
  // |det DF| at home is of order (2 l)^3; below 1e-14 of that the legs' directions degenerate.
  const double det_floor = 1e-14 * 8.0 * l * l * l;
  Vec3 C[3];
  for (int i = 0; i < 3; ++i) C[i] = geom.A(i) + q(i) * geom.d0(i);
  for (int it = 1; it <= options.max_iter; ++it) {
    Vec3 F;
    Mat3 DF;
    for (int i = 0; i < 3; ++i) {
      const Vec3 rel = geom.P(i) * p + geom.b() * geom.r(i) - C[i];  // B_i - C_i
      F(i) = rel.squaredNorm() - l * l;
      DF.row(i) = 2.0 * (geom.P(i) * rel).transpose();
    }
    // 3 x 3: the closed-form inverse (cofactors) also gives the determinant.
    double det = 0;
    bool invertible = false;
    Mat3 DF_inv;
    DF.computeInverseAndDetWithCheck(DF_inv, det, invertible, 0.0);
    if (!invertible || !std::isfinite(det) || std::abs(det) < det_floor) {
      throw KinematicsError(KinematicsError::Kind::Singular,
                            "forward kinematics: singular Newton Jacobian at iteration " +
                                std::to_string(it) + ", p = " + vec_str(p) +
                                " m, q = " + vec_str(q) + " m");
    }
    const Vec3 dp = -(DF_inv * F);
    p += dp;
    if (!p.allFinite()) break;
    if (dp.norm() <= options.tol || (dp.norm() <= 1e3 * options.tol && F.norm() <= 1e-15)) {
      // Accept only the assembly mode of the + branch of IK (l_i0^T d_i0 < 0 for every leg).
      for (int i = 0; i < 3; ++i) {
        const Vec3 rel = geom.P(i) * p + geom.b() * geom.r(i) - C[i];
        if (!(rel.dot(geom.d0(i)) < 0.0)) {
          throw KinematicsError(KinematicsError::Kind::NotConverged,
                                "forward kinematics converged to another assembly mode (leg " +
                                    std::to_string(i + 1) + ") at p = " + vec_str(p) +
                                    " m from guess " + vec_str(guess) + " m, q = " + vec_str(q) +
                                    " m");
        }
      }
      return {p, it};
    }
  }
  throw KinematicsError(KinematicsError::Kind::NotConverged,
                        "forward kinematics did not converge in " +
                            std::to_string(options.max_iter) + " iterations for q = " + vec_str(q) +
                            " m from guess " + vec_str(guess) + " m (last p = " + vec_str(p) +
                            " m)");
}

}  // namespace pkmlab::prc3
