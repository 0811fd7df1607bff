#include "core/machines/leg_kinematics.hpp"

#include <Eigen/SVD>
#include <cstdio>

namespace pkmlab {

std::string vec_text(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%.9g, %.9g, %.9g]", v.x(), v.y(), v.z());
  return buf;
}

void finish_leg_jacobian(const Vec3& p, const Vec3& lambda, const Mat3& Jx, double scale,
                         const SingularityLimits& limits, const char* lambda_name, Mat3& J,
                         Mat3& J_inv) {
  const double min_lambda = lambda.cwiseAbs().minCoeff();
  if (min_lambda < limits.min_abs_lambda) {
    throw KinematicsError(KinematicsError::Kind::Singular,
                          "singular configuration at p = " + vec_text(p) + " m: min |" +
                              lambda_name + "| = " + std::to_string(min_lambda) + " < " +
                              std::to_string(limits.min_abs_lambda));
  }
  const double det = Jx.determinant();
  if (std::abs(det) < limits.min_abs_det_jx) {
    throw KinematicsError(KinematicsError::Kind::Singular,
                          "singular configuration at p = " + vec_text(p) +
                              " m: |det J_x| = " + std::to_string(std::abs(det)) + " < " +
                              std::to_string(limits.min_abs_det_jx));
  }
  J = (lambda * scale).cwiseInverse().asDiagonal() * Jx;
  J_inv = J.inverse();
}

SingularityMeasures leg_singularity_measures(const Vec3& lambda, const Mat3& Jx, const Mat3& J) {
  SingularityMeasures m;
  m.min_abs_lambda = lambda.cwiseAbs().minCoeff();
  m.det_jx = Jx.determinant();
  Eigen::JacobiSVD<Mat3> svd(J);
  const Vec3 sv = svd.singularValues();
  m.cond_j = sv(2) > 0 ? sv(0) / sv(2) : INFINITY;
  return m;
}

}  // namespace pkmlab
