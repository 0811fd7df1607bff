// The continuous Lyapunov equation (core/analysis/lyapunov.hpp, RIDC's Q) against its residual
// for random Hurwitz matrices, the hand-solved 2 x 2 equation of the decoupled PD loop, and
// matrices that are not Hurwitz.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "core/analysis/lyapunov.hpp"
#include "core/errors.hpp"
#include "tests/core/controller_fixtures.hpp"

namespace pkmlab {
namespace {

using namespace testing;

TEST(Lyapunov, ResidualAndPositiveDefiniteForRandomHurwitzMatrices) {
  std::mt19937_64 rng(40);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random_mat = [&] {
    Mat6 X;
    for (int i = 0; i < 36; ++i) X.data()[i] = u(rng);
    return X;
  };
  for (int k = 0; k < 50; ++k) {
    // Negative definite symmetric part plus a skew part: Hurwitz.
    const Mat6 R = random_mat(), S = random_mat();
    const Mat6 A = -(R * R.transpose() + 0.1 * Mat6::Identity()) + 3.0 * (S - S.transpose());
    const Mat6 W = random_mat();
    const Mat6 P = W * W.transpose() + Mat6::Identity();
    const Mat6 Q = solve_lyapunov(A, P);
    EXPECT_LE((A.transpose() * Q + Q * A + P).norm(), 1e-10 * P.norm());
    EXPECT_LE((Q - Q.transpose()).norm(), 1e-14 * Q.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(Q).eigenvalues().minCoeff(), 0.0);
  }
  // And RIDC's A with P = 10 I.
  const Mat6 A = pd_state_matrix(kKp, kKd);
  const Mat6 P = 10.0 * Mat6::Identity();
  const Mat6 Q = solve_lyapunov(A, P);
  EXPECT_LE((A.transpose() * Q + Q * A + P).norm(), 1e-10 * P.norm());
  EXPECT_EQ((Q - Q.transpose()).norm(), 0.0);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(Q).eigenvalues().minCoeff(), 0.0);
}

TEST(Lyapunov, DecoupledPdLoopMatchesTheHandSolved2x2Equation) {
  for (double kp : {kKp, 1.0, 50.0})
    for (double kd : {kKd, 0.5, 12.0})
      for (double p : {10.0, 1.0}) {
        const Mat6 Q = solve_lyapunov(pd_state_matrix(kp, kd), p * Mat6::Identity());
        const Lyap2 q = lyap2(kp, kd, p);
        const Mat3 I = Mat3::Identity();
        const double scale = std::abs(q.q1);
        EXPECT_LT((Q.topLeftCorner<3, 3>() - q.q1 * I).norm(), 1e-12 * scale);
        EXPECT_LT((Q.topRightCorner<3, 3>() - q.q2 * I).norm(), 1e-12 * scale);
        EXPECT_LT((Q.bottomLeftCorner<3, 3>() - q.q2 * I).norm(), 1e-12 * scale);
        EXPECT_LT((Q.bottomRightCorner<3, 3>() - q.q3 * I).norm(), 1e-12 * scale);
      }
}

TEST(Lyapunov, RefusesMatricesThatAreNotHurwitz) {
  const Mat6 P = Mat6::Identity();
  EXPECT_THROW(solve_lyapunov(Mat6::Zero(), P), Error);                // eigenvalues 0
  EXPECT_THROW(solve_lyapunov(Mat6::Identity(), P), Error);            // unstable
  EXPECT_THROW(solve_lyapunov(pd_state_matrix(kKp, 0.0), P), Error);   // undamped: +-i omega
  EXPECT_THROW(solve_lyapunov(pd_state_matrix(-1.0, 2.0), P), Error);  // saddle
  Mat6 A = -Mat6::Identity();
  A(2, 2) = std::nan("");
  EXPECT_THROW(solve_lyapunov(A, P), Error);
}
}  // namespace
}  // namespace pkmlab
