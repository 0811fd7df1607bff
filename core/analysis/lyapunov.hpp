// The continuous Lyapunov equation A^T Q + Q A = -P (RIDC's Q, paper Eq. 38 after
// Sciavicco-Siciliano). Solved once, at controller construction; never in the ODE right-hand side.
#pragma once

#include "core/types.hpp"

namespace pkmlab {

// Solves A^T Q + Q A = -P for Q by the Kronecker form
//   (I (x) A^T + A^T (x) I) vec(Q) = -vec(P)   (36 x 36, full-pivoting LU).
// Throws pkmlab::Error if A or P is not finite, if A is not Hurwitz (some eigenvalue with real part
// >= 0: then no positive definite solution exists), if the 36 x 36 system is singular, or if the
// solution does not satisfy the equation to 1e-9 ||P|| (ill-conditioned). For symmetric P the
// returned Q is exactly symmetric (symmetrised); for A Hurwitz and P positive definite it is
// positive definite.
// Up to 2 kMaxDof states (a task space's error and its rate).
using LyapunovMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 12, 12>;
LyapunovMatrix solve_lyapunov(const LyapunovMatrix& A, const LyapunovMatrix& P);
inline Mat6 solve_lyapunov(const Mat6& A, const Mat6& P) {
  return solve_lyapunov(LyapunovMatrix(A), LyapunovMatrix(P));
}

}  // namespace pkmlab
