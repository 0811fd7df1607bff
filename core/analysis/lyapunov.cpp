#include "core/analysis/lyapunov.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace pkmlab {

LyapunovMatrix solve_lyapunov(const LyapunovMatrix& A, const LyapunovMatrix& P) {
  if (!A.allFinite()) throw Error("solve_lyapunov: A has non-finite entries");
  if (!P.allFinite()) throw Error("solve_lyapunov: P has non-finite entries");

  const int n = static_cast<int>(A.rows());
  if (A.cols() != n || P.rows() != n || P.cols() != n || n < 1)
    throw Error("solve_lyapunov: A and P must be square and of one size");
  Eigen::EigenSolver<Eigen::MatrixXd> eig(Eigen::MatrixXd(A), /*computeEigenvectors=*/false);
  if (eig.info() != Eigen::Success)
    throw Error("solve_lyapunov: the eigenvalues of A could not be computed");
  const double max_re = eig.eigenvalues().real().maxCoeff();
  if (!(max_re < 0.0))
    throw Error("solve_lyapunov: A is not Hurwitz (largest real part of an eigenvalue = " +
                ParameterError::format_value(max_re) +
                " >= 0); A^T Q + Q A = -P has no positive definite solution");

  // Column-major vec: vec(A^T Q) = (I (x) A^T) vec(Q), vec(Q A) = (A^T (x) I) vec(Q).
  // Block (i, j) of the n^2 x n^2 operator: [i == j] A^T + A(j, i) I.
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n * n, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      auto blk = L.block(n * i, n * j, n, n);
      blk.diagonal().array() += A(j, i);
      if (i == j) blk += A.transpose();
    }
  const Eigen::MatrixXd Pd = P;
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(Pd.data(), n * n);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(L);
  if (!lu.isInvertible())
    throw Error(
        "solve_lyapunov: the Kronecker system is singular (A has eigenvalues "
        "lambda_i + lambda_j = 0)");
  const Eigen::VectorXd q = lu.solve(rhs);
  LyapunovMatrix Q = Eigen::Map<const Eigen::MatrixXd>(q.data(), n, n);
  if ((P - P.transpose()).norm() == 0.0) Q = 0.5 * (Q + Q.transpose()).eval();

  const double res = (A.transpose() * Q + Q * A + P).norm();
  if (!(res <= 1e-9 * std::max(P.norm(), 1e-300)))
    throw Error("solve_lyapunov: ill-conditioned, residual ||A^T Q + Q A + P|| = " +
                ParameterError::format_value(res) +
                " for ||P|| = " + ParameterError::format_value(P.norm()));
  return Q;
}

}  // namespace pkmlab
