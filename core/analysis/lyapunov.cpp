#include "core/analysis/lyapunov.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace pkmlab {

Mat6 solve_lyapunov(const Mat6& A, const Mat6& P) {
  if (!A.allFinite()) throw Error("solve_lyapunov: A has non-finite entries");
  if (!P.allFinite()) throw Error("solve_lyapunov: P has non-finite entries");

  Eigen::EigenSolver<Mat6> eig(A, /*computeEigenvectors=*/false);
  if (eig.info() != Eigen::Success)
    throw Error("solve_lyapunov: the eigenvalues of A could not be computed");
  const double max_re = eig.eigenvalues().real().maxCoeff();
  if (!(max_re < 0.0))
    throw Error("solve_lyapunov: A is not Hurwitz (largest real part of an eigenvalue = " +
                ParameterError::format_value(max_re) +
                " >= 0); A^T Q + Q A = -P has no positive definite solution");

  // Column-major vec: vec(A^T Q) = (I (x) A^T) vec(Q), vec(Q A) = (A^T (x) I) vec(Q).
  // Block (i, j) of the 36 x 36 operator: [i == j] A^T + A(j, i) I.
  using Mat36 = Eigen::Matrix<double, 36, 36>;
  using Vec36 = Eigen::Matrix<double, 36, 1>;
  Mat36 L = Mat36::Zero();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      auto blk = L.block<6, 6>(6 * i, 6 * j);
      blk.diagonal().array() += A(j, i);
      if (i == j) blk += A.transpose();
    }
  const Vec36 rhs = -Eigen::Map<const Vec36>(P.data());
  const Eigen::FullPivLU<Mat36> lu(L);
  if (!lu.isInvertible())
    throw Error(
        "solve_lyapunov: the Kronecker system is singular (A has eigenvalues "
        "lambda_i + lambda_j = 0)");
  const Vec36 q = lu.solve(rhs);
  Mat6 Q = Eigen::Map<const Mat6>(q.data());
  if ((P - P.transpose()).norm() == 0.0) Q = 0.5 * (Q + Q.transpose()).eval();

  const double res = (A.transpose() * Q + Q * A + P).norm();
  if (!(res <= 1e-9 * std::max(P.norm(), 1e-300)))
    throw Error("solve_lyapunov: ill-conditioned, residual ||A^T Q + Q A + P|| = " +
                ParameterError::format_value(res) +
                " for ||P|| = " + ParameterError::format_value(P.norm()));
  return Q;
}

}  // namespace pkmlab
