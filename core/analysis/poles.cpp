#include "core/analysis/poles.hpp"

#include <Eigen/Eigenvalues>

namespace pkmlab {

namespace {

// The eigenvalues of [[0, I], [-S, -D]] (2 n of them): in fixed-size arithmetic for n = 3.
Eigen::VectorXcd second_order_poles(const TaskMatrix& S, const TaskMatrix& D) {
  const auto n = S.rows();
  if (n == 3) {
    Mat6 A = Mat6::Zero();
    A.topRightCorner<3, 3>() = Mat3::Identity();
    A.bottomLeftCorner<3, 3>() = -Mat3(S);
    A.bottomRightCorner<3, 3>() = -Mat3(D);
    return Eigen::EigenSolver<Mat6>(A, false).eigenvalues();
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -S;
  A.bottomRightCorner(n, n) = -D;
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
}

}  // namespace

double max_pole(const TaskMatrix& S, const TaskMatrix& D) {
  return second_order_poles(S, D).cwiseAbs().maxCoeff();
}

double max_pole(double k, double d) {
  const double disc = d * d - 4.0 * k;
  if (disc <= 0.0) return std::sqrt(k);  // complex pair (or double root) of modulus sqrt(k)
  return 0.5 * (std::abs(d) + std::sqrt(disc));
}

double slowest_decay(const TaskMatrix& S, const TaskMatrix& D) {
  return -second_order_poles(S, D).real().maxCoeff();
}

double slowest_decay(double k, double d) {
  const double disc = d * d - 4.0 * k;
  if (disc <= 0.0) return 0.5 * d;  // a complex pair (or double root): -Re = d / 2
  return 0.5 * (d - std::sqrt(disc));
}

}  // namespace pkmlab
