// Shared by the controller tests: the paper's design values written out (not taken from the
// controllers' structs), the controllers' model of the paper's machine, a probe of one measured
// state and desired motion, and the hand-solved 2 x 2 Lyapunov equation of the PD loop.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/control.hpp"
#include "core/controllers/ridc.hpp"
#include "core/errors.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "tests/support/fixtures.hpp"

namespace pkmlab::testing {

// The paper's design values, written out here rather than taken from IdcGains.
inline constexpr double kOmegaN = 2 * kPi * 3.0;
inline constexpr double kKp = kOmegaN * kOmegaN;  // 355.3
inline constexpr double kKd = 2 * 1.0 * kOmegaN;  // 37.7

inline const prc3::Geometry& geom() { return paper_machine()->geometry(); }

// The controller's model: w = 0.58 and the true masses times `factor`.
inline MachinePtr controller_model(double factor = 0.8) { return paper_model(factor, 0.58); }

// A measured state (x, x_dot) and the desired motion x_d = x + e, x_dot_d = x_dot + e_dot (the
// errors kept as given: error, error_dot).
struct Probe {
  prc3::State kin;
  ControlInput in;
  Vec3 error = Vec3::Zero(), error_dot = Vec3::Zero();
  Probe(const Vec3& x, const Vec3& xdot, const Vec3& e, const Vec3& e_dot, const Vec3& xdd_d)
      : error(e), error_dot(e_dot) {
    prc3::compute_kinematics(geom(), x, kin);
    in.t = 0.3;
    in.x = x;
    in.xdot = xdot;
    in.kin = &kin;
    in.desired.p = x + e;
    in.desired.v = xdot + e_dot;
    in.desired.a = xdd_d;
  }
  Probe(const Probe&) = delete;
  Probe& operator=(const Probe&) = delete;
};

// Calls f(probe) for n probes drawn from rs in this order: x = rs.position(geom()), x_dot
// (components up to 0.3 m/s), e (0.01 m), e_dot (0.1 m/s), x_ddot_d (3 m/s^2).
template <class F>
void for_random_probes(RandomStates& rs, int n, F&& f) {
  for (int k = 0; k < n; ++k) {
    const Vec3 x = rs.position(geom()), xdot = rs.vector(0.3);
    const Vec3 e = rs.vector(0.01), e_dot = rs.vector(0.1), xdd_d = rs.vector(3.0);
    const Probe pr(x, xdot, e, e_dot, xdd_d);
    f(pr);
  }
}

// Closed-form solution of A2^T Q2 + Q2 A2 = -p I for A2 = [[0, 1], [-kp, -kd]], solved by hand:
// with Q2 = [[q1, q2], [q2, q3]] the (1,1), (2,2) and (1,2) entries give
//   -2 kp q2 = -p,   2 (q2 - kd q3) = -p,   q1 - kd q2 - kp q3 = 0.
struct Lyap2 {
  double q1, q2, q3;
};
inline Lyap2 lyap2(double kp, double kd, double p) {
  const double q2 = p / (2 * kp);
  const double q3 = p * (1 + kp) / (2 * kp * kd);
  return {kd * q2 + kp * q3, q2, q3};
}

inline Mat6 pd_state_matrix(double kp, double kd) {
  Mat6 A = Mat6::Zero();
  A.topRightCorner<3, 3>() = Mat3::Identity();
  A.bottomLeftCorner<3, 3>() = -kp * Mat3::Identity();
  A.bottomRightCorner<3, 3>() = -kd * Mat3::Identity();
  return A;
}

// rho of Eq. 42 with ||[K_P I, K_D I]||_2 = sqrt(K_P^2 + K_D^2) (K K^T = (K_P^2 + K_D^2) I).
inline double rho_formula(const RidcBounds& b, const Vec6& E) {
  const double K_norm = std::sqrt(kKp * kKp + kKd * kKd);
  return (b.alpha * b.X_M + b.alpha * K_norm * E.norm() + b.M_M * b.Phi) / (1 - b.alpha);
}

// mu = B^T Q E = q2 e + q3 e_dot from the closed-form Q (P = p I).
inline Vec3 mu_formula(const Vec6& E, double p = 10.0) {
  const Lyap2 q = lyap2(kKp, kKd, p);
  return q.q2 * E.head<3>() + q.q3 * E.tail<3>();
}

template <class F>
void expect_parameter_error(F&& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no ParameterError for " << field;
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

}  // namespace pkmlab::testing
