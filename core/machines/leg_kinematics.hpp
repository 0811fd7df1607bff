// What the kinematics of every machine of pkmlab's kind share: three legs, each an actuated point
// joined to the platform by a distal link of constant length, so that the legs' closure
// equations ||platform point_i(p) - actuated point_i(q_i)|| = l give
//   J_x q-rows: the links' directions u_i^T,   lambda_i: u_i^T d(actuated point_i)/dq_i / scale,
//   q_dot = J x_dot,  J = diag(scale lambda)^-1 J_x,
// singular where a lambda_i or det J_x vanishes; and forward kinematics by Newton-Raphson on the
// closure residuals. Each machine's kinematics.cpp computes its u_i, lambda_i and residuals and
// calls these.
#pragma once

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/machine.hpp"

namespace pkmlab {

// "[x, y, z]" with 9 significant digits, for messages.
std::string vec_text(const Vec3& v);

// The refusals of finish_leg_jacobian (out of line: the hot path only compares).
[[noreturn]] void throw_singular_lambda(const Vec3& p, double min_lambda, double limit,
                                        const char* lambda_name);
[[noreturn]] void throw_singular_jx(const Vec3& p, double det, double limit);

// Checks the legs' lambda (named `lambda_name` in the message, e.g. "u_i^T t_i") and det J_x
// against `limits` (KinematicsError Singular at p), then J = diag(scale lambda)^-1 J_x and
// J_inv = J^-1. Inline: it runs in every right-hand side.
inline void finish_leg_jacobian(const Vec3& p, const Vec3& lambda, const Mat3& Jx, double scale,
                                const SingularityLimits& limits, const char* lambda_name,
                                Eigen::Map<Mat3> J, Eigen::Map<Mat3> J_inv) {
  const double min_lambda = lambda.cwiseAbs().minCoeff();
  if (min_lambda < limits.min_abs_lambda)
    throw_singular_lambda(p, min_lambda, limits.min_abs_lambda, lambda_name);
  const double det = Jx.determinant();
  if (std::abs(det) < limits.min_abs_det_jx) throw_singular_jx(p, det, limits.min_abs_det_jx);
  J = (lambda * scale).cwiseInverse().asDiagonal() * Jx;
  J_inv = J.inverse();
}

// min |lambda_i|, det J_x and the condition number of J.
SingularityMeasures leg_singularity_measures(const Vec3& lambda, const Mat3& Jx, const Mat3& J);

// Newton-Raphson on the closure residuals F(p) (residual(p, F, DF) fills F and its Jacobian DF)
// from `guess`, until |dp| <= options.tol (or 1e3 tol with |F| <= 1e-15); accept(p) then throws
// KinematicsError (NotConverged) for another assembly mode. |det DF| below det_floor is singular.
// q_unit names the joints' unit in messages ("m", "rad").
template <class Residual, class Accept>
FkResult newton_forward_kinematics(const Vec3& q, const Vec3& guess, const FkOptions& options,
                                   double det_floor, const char* q_unit, Residual&& residual,
                                   Accept&& accept) {
  Vec3 p = guess;
  for (int it = 1; it <= options.max_iter; ++it) {
    Vec3 F;
    Mat3 DF;
    residual(p, F, DF);
    // 3 x 3: the closed-form inverse (cofactors) also gives the determinant.
    double det = 0;
    bool invertible = false;
    Mat3 DF_inv;
    DF.computeInverseAndDetWithCheck(DF_inv, det, invertible, 0.0);
    if (!invertible || !std::isfinite(det) || std::abs(det) < det_floor) {
      throw KinematicsError(KinematicsError::Kind::Singular,
                            "forward kinematics: singular Newton Jacobian at iteration " +
                                std::to_string(it) + ", p = " + vec_text(p) +
                                " m, q = " + vec_text(q) + " " + q_unit);
    }
    const Vec3 dp = -(DF_inv * F);
    p += dp;
    if (!p.allFinite()) break;
    if (dp.norm() <= options.tol || (dp.norm() <= 1e3 * options.tol && F.norm() <= 1e-15)) {
      accept(p);
      return {p, it};
    }
  }
  throw KinematicsError(KinematicsError::Kind::NotConverged,
                        "forward kinematics did not converge in " +
                            std::to_string(options.max_iter) +
                            " iterations for q = " + vec_text(q) + " " + q_unit + " from guess " +
                            vec_text(guess) + " m (last p = " + vec_text(p) + " m)");
}

}  // namespace pkmlab
