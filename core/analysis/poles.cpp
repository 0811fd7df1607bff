#include "core/analysis/poles.hpp"

#include <Eigen/Eigenvalues>

namespace pkmlab {

double max_pole(const Mat3& S, const Mat3& D) {
  Mat6 A = Mat6::Zero();
  A.topRightCorner<3, 3>() = Mat3::Identity();
  A.bottomLeftCorner<3, 3>() = -S;
  A.bottomRightCorner<3, 3>() = -D;
  return Eigen::EigenSolver<Mat6>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

double max_pole(double k, double d) {
  const double disc = d * d - 4.0 * k;
  if (disc <= 0.0) return std::sqrt(k);  // complex pair (or double root) of modulus sqrt(k)
  return 0.5 * (std::abs(d) + std::sqrt(disc));
}

double slowest_decay(const Mat3& S, const Mat3& D) {
  Mat6 A = Mat6::Zero();
  A.topRightCorner<3, 3>() = Mat3::Identity();
  A.bottomLeftCorner<3, 3>() = -S;
  A.bottomRightCorner<3, 3>() = -D;
  return -Eigen::EigenSolver<Mat6>(A, false).eigenvalues().real().maxCoeff();
}

double slowest_decay(double k, double d) {
  const double disc = d * d - 4.0 * k;
  if (disc <= 0.0) return 0.5 * d;  // a complex pair (or double root): -Re = d / 2
  return 0.5 * (d - std::sqrt(disc));
}

}  // namespace pkmlab
