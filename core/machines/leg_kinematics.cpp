#include "core/machines/leg_kinematics.hpp"

#include <Eigen/SVD>
#include <cstdio>

namespace pkmlab {

std::string vec_text(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%.9g, %.9g, %.9g]", v.x(), v.y(), v.z());
  return buf;
}

void throw_singular_lambda(const Vec3& p, double min_lambda, double limit,
                           const char* lambda_name) {
  throw KinematicsError(KinematicsError::Kind::Singular,
                        "singular configuration at p = " + vec_text(p) + " m: min |" + lambda_name +
                            "| = " + std::to_string(min_lambda) + " < " + std::to_string(limit));
}

void throw_singular_jx(const Vec3& p, double det, double limit) {
  throw KinematicsError(KinematicsError::Kind::Singular,
                        "singular configuration at p = " + vec_text(p) + " m: |det J_x| = " +
                            std::to_string(std::abs(det)) + " < " + std::to_string(limit));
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
