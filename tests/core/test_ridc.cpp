// Robust inverse dynamics control (RIDC, paper Eqs. 32-44) against independent computations:
// the closed-form 2 x 2 Lyapunov solution, the robust term written out from its formula in and
// out of the boundary layer, the paper's bounds, and the bounds of Eq. 42 along Eq. 21: X_M
// against the analytic acceleration, and alpha, Phi, M_M exact for a plant whose mass matrix is
// an exact multiple of the model's.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/controllers/ridc.hpp"
#include "core/errors.hpp"
#include "core/machines/prc3/helix.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "tests/core/controller_fixtures.hpp"
#include "tests/support/fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using namespace testing;

TEST(Ridc, QIsTheClosedFormLyapunovSolution) {
  const RobustInverseDynamicsController ridc(controller_model());
  const Lyap2 q = lyap2(kKp, kKd, 10.0);
  Mat6 Q_expected;
  Q_expected << q.q1 * Mat3::Identity(), q.q2 * Mat3::Identity(), q.q2 * Mat3::Identity(),
      q.q3 * Mat3::Identity();
  EXPECT_LT((ridc.Q() - Q_expected).norm(), 1e-12 * Q_expected.norm());
  EXPECT_NEAR(ridc.K_norm(), std::sqrt(kKp * kKp + kKd * kKd), 1e-12 * kKp);
}

// The values of one RIDC probe: the measured x, x_dot, the errors e, e_dot and x_ddot_d.
struct RidcProbeValues {
  Vec3 x, xdot, e, e_dot, xdd_d;
};

// RIDC with default parameters on the controller's model at one probe: E = [e; e_dot], mu from
// the closed-form Q, rho of Eq. 42 (and the controller's own rho(E)), the diagnostics, and
// x_ddot with the plant equal to the controller's model.
struct RidcAnswer {
  RidcProbeValues v;
  RidcParams params;
  Vec6 E = Vec6::Zero();
  Vec3 mu = Vec3::Zero(), xddot = Vec3::Zero();
  double rho = 0, controller_rho = 0;
  ControlDiagnostics d;
};

RidcAnswer ridc_answer(const RidcProbeValues& v) {
  RidcAnswer a;
  a.v = v;
  const MachinePtr cm = controller_model();
  const RobustInverseDynamicsController ridc(cm, a.params);
  const Probe pr(v.x, v.xdot, v.e, v.e_dot, v.xdd_d);
  a.E << v.e, v.e_dot;
  a.mu = mu_formula(a.E);
  const auto data = ridc.create_data();
  const Vec3 f = ridc.joint_forces(pr.in, *data);
  a.d = data->diagnostics;
  a.rho = rho_formula(a.params.bounds, a.E);
  a.controller_rho = ridc.rho(a.E);
  a.xddot = cm->simplified_forward_dynamics(pr.kin, v.xdot, f);
  return a;
}

TEST(Ridc, LargeErrorSaturatesWithNormRho) {
  const RidcAnswer a =
      ridc_answer({geom().home() + Vec3(0.01, -0.005, 0.02), Vec3(0.05, -0.1, 0.02),
                   Vec3(0.1, -0.2, 0.05), Vec3(3.0, 6.0, -9.0), Vec3(0.5, -1.0, 0.2)});
  ASSERT_GT(a.mu.norm(), 5 * a.params.eps);
  const double rho = a.rho, mu_norm = a.mu.norm();
  EXPECT_TRUE(a.d.saturated);
  EXPECT_NEAR(a.d.robust_norm_arg, mu_norm, 1e-12 * mu_norm);
  EXPECT_NEAR(a.d.robust_term.norm(), rho, 1e-12 * rho);
  EXPECT_LT(rel_err(a.d.robust_term, Vec3(rho * a.mu / mu_norm)), 1e-12);
  EXPECT_NEAR(a.controller_rho, rho, 1e-12 * rho);

  // The force: with the plant equal to the controller's model, x_ddot = u + r.
  const Vec3 expected = a.v.xdd_d + kKd * a.v.e_dot + kKp * a.v.e + rho * a.mu / mu_norm;
  EXPECT_LT(rel_err(a.xddot, expected), 1e-12);
}

TEST(Ridc, SmallErrorIsInTheBoundaryLayer) {
  const RidcAnswer a =
      ridc_answer({geom().home() + Vec3(-0.02, 0.01, 0.0), Vec3(0.1, 0.0, -0.05),
                   Vec3(1e-4, -2e-4, 5e-5), Vec3(1e-3, 2e-3, -1e-3), Vec3(0.0, 1.0, 0.0)});
  const double eps = a.params.eps;
  ASSERT_LT(a.mu.norm(), 0.1 * eps);
  EXPECT_FALSE(a.d.saturated);
  EXPECT_LT(rel_err(a.d.robust_term, Vec3(a.rho * a.mu / eps)), 1e-12);
  EXPECT_LT(a.d.robust_term.norm(), a.rho);
  const Vec3 expected = a.v.xdd_d + kKd * a.v.e_dot + kKp * a.v.e + a.rho * a.mu / eps;
  EXPECT_LT(rel_err(a.xddot, expected), 1e-12);
}

TEST(Ridc, RobustTermIsContinuousAcrossTheBoundaryLayer) {
  RidcParams params;
  RobustInverseDynamicsController ridc(controller_model(), params);
  const Vec3 x = geom().home(), xdot = Vec3::Zero();
  Vec6 E0;
  E0 << 0.003, -0.001, 0.002, 0.4, -0.7, 0.3;
  const double s_star = params.eps / mu_formula(E0).norm();  // ||mu(s E0)|| = s ||mu(E0)||
  const auto data = ridc.create_data();
  auto r_at = [&](double s, bool& saturated) {
    Probe pr(x, xdot, s * E0.head<3>(), s * E0.tail<3>(), Vec3::Zero());
    ridc.joint_forces(pr.in, *data);
    saturated = data->diagnostics.saturated;
    return Vec3(data->diagnostics.robust_term);
  };
  bool sat_in = true, sat_out = false;
  const Vec3 r_in = r_at(s_star * (1 - 1e-9), sat_in);
  const Vec3 r_out = r_at(s_star * (1 + 1e-9), sat_out);
  EXPECT_FALSE(sat_in);
  EXPECT_TRUE(sat_out);
  const double rho = rho_formula(params.bounds, s_star * E0);
  EXPECT_NEAR(r_in.norm(), rho, 1e-8 * rho);
  EXPECT_LT((r_in - r_out).norm(), 1e-8 * rho);
}

TEST(Ridc, PaperVariantsDifferOnlyInMM) {
  const RidcBounds b1 = RidcBounds::paper(1), b2 = RidcBounds::paper(2);
  EXPECT_EQ(b1.X_M, 1.24);
  EXPECT_EQ(b1.alpha, 0.85);
  EXPECT_EQ(b1.M_M, 0.23);
  EXPECT_EQ(b1.Phi, 30.06);
  EXPECT_EQ(b2.X_M, b1.X_M);
  EXPECT_EQ(b2.alpha, b1.alpha);
  EXPECT_EQ(b2.Phi, b1.Phi);
  EXPECT_EQ(b2.M_M, 1.38);
  // The defaults are RIDC(1).
  const RidcParams p;
  EXPECT_EQ(p.bounds.M_M, b1.M_M);
  EXPECT_EQ(p.eps, 0.2);
  EXPECT_EQ(p.P_scale, 10.0);
  // rho grows by (M_M2 - M_M1) Phi / (1 - alpha) between the two.
  RidcParams p2;
  p2.bounds = b2;
  const RobustInverseDynamicsController r1(controller_model(), p), r2(controller_model(), p2);
  Vec6 E;
  E << 0.001, 0.002, 0.003, 0.01, 0.02, 0.03;
  EXPECT_NEAR(r2.rho(E) - r1.rho(E), (1.38 - 0.23) * 30.06 / 0.15, 1e-9);
}

// max ||x_ddot_d|| of Eq. 21 by hand: with A = D = 0.025,
//   a_x = A pi^2 (-4 sin 2 pi t + sin pi t),  a_z = A pi^2 (-4 sin 2 pi t - sin pi t),
//   a_y = -D (pi^2 / 4) cos(pi t / 2),
// so ||a||^2 = A^2 pi^4 (32 sin^2 2 pi t + 2 sin^2 pi t) + D^2 pi^4 cos^2(pi t / 2) / 16.
double max_helix_acceleration(double t0, double t1, int n) {
  const double A = 0.025, D = 0.025, pi4 = std::pow(kPi, 4);
  double best = 0;
  for (int k = 0; k <= n; ++k) {
    const double t = t0 + (t1 - t0) * k / n;
    const double s2 = std::sin(2 * kPi * t), s1 = std::sin(kPi * t), ch = std::cos(kPi * t / 2);
    best = std::max(best, A * A * pi4 * (32 * s2 * s2 + 2 * s1 * s1) + D * D * pi4 * ch * ch / 16);
  }
  return std::sqrt(best);
}

TEST(Ridc, BoundsAlongThePapersTrajectory) {
  const HelixTrajectory traj(geom().h0());
  const MachinePtr plant = paper_machine();  // legs as uniform rods
  const double X_M_exact = max_helix_acceleration(0.0, 2.0, 400000);
  for (double factor : {0.8, 1.2}) {
    const RidcBounds b =
        compute_ridc_bounds(*plant, *controller_model(factor), traj, 0.0, 2.0, 20001);
    EXPECT_NEAR(b.X_M, X_M_exact, 1e-6 * X_M_exact);
    EXPECT_LT(b.alpha, 1.0);
    // The masses are off by 20 % and the leg model differs: alpha is near 0.2, not near 0 or 1.
    EXPECT_GT(b.alpha, 0.1);
    EXPECT_LT(b.alpha, 0.4);
    EXPECT_GT(b.M_M, 0.0);
    EXPECT_GT(b.Phi, 0.0);
    const std::string tag = factor < 1 ? "factor_0.8" : "factor_1.2";
    RecordProperty("ridc_" + tag + "_X_M", std::to_string(b.X_M));
    RecordProperty("ridc_" + tag + "_alpha", std::to_string(b.alpha));
    RecordProperty("ridc_" + tag + "_M_M", std::to_string(b.M_M));
    RecordProperty("ridc_" + tag + "_Phi", std::to_string(b.Phi));
    // The bounds make a valid controller.
    RidcParams p;
    p.bounds = b;
    EXPECT_NO_THROW(RobustInverseDynamicsController(controller_model(factor), p));
  }
}

// A plant whose mass matrix and h are exactly 1/factor times the model's (two-point-mass legs at
// the model's w, MODEL.md section 3): then I - M^-1 M^ = (1 - factor) I, alpha = |1 - factor|,
// Phi = |1 - factor| max ||H||, M_M = max 1 / lambda_min(M).
TEST(Ridc, BoundsAreExactForAPlantProportionalToTheModel) {
  const HelixTrajectory traj(geom().h0());
  const MachinePtr plant = paper_machine()->with_lumped_prototype();  // point-mass legs at 0.58
  prc3::SimplifiedModel truth;
  truth.mass_factor_w = 0.58;
  const int n = 401;
  double max_H = 0, max_Minv = 0;
  for (int k = 0; k < n; ++k) {
    const TrajectoryPoint pt = traj.sample(2.0 * k / (n - 1));
    prc3::State s;
    prc3::compute_kinematics(geom(), pt.p, s);
    TaskSpaceDynamics d;
    prc3::task_space_dynamics(geom(), truth, s, pt.v, d);
    max_H = std::max(max_H, (d.C * pt.v + d.G).norm());
    max_Minv =
        std::max(max_Minv, 1.0 / Eigen::SelfAdjointEigenSolver<Mat3>(d.M).eigenvalues().minCoeff());
  }
  for (double factor : {0.8, 1.2, 1.0}) {
    const RidcBounds b = compute_ridc_bounds(*plant, *controller_model(factor), traj, 0.0, 2.0, n);
    EXPECT_NEAR(b.alpha, std::abs(1 - factor), 1e-12);
    EXPECT_NEAR(b.Phi, std::abs(1 - factor) * max_H, 1e-11 * max_H);
    EXPECT_NEAR(b.M_M, max_Minv, 1e-12 * max_Minv);
  }
}

TEST(Ridc, BoundsRefuseAnUncertaintyTooLargeForTheDesign) {
  const HelixTrajectory traj(geom().h0());
  const MachinePtr plant = paper_machine();  // legs as uniform rods
  // M^ about 2.5 M: ||I - M^-1 M^|| about 1.5 >= 1.
  try {
    compute_ridc_bounds(*plant, *controller_model(2.5), traj, 0.0, 2.0, 101);
    ADD_FAILURE() << "alpha >= 1 accepted";
  } catch (const ParameterError&) {
    ADD_FAILURE() << "expected the design error, not a parameter error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("impossible"), std::string::npos) << e.what();
  }
  expect_parameter_error(
      [&] { compute_ridc_bounds(*plant, *controller_model(), traj, 0.0, 2.0, 1); },
      "ridc.bounds.samples");
  expect_parameter_error(
      [&] { compute_ridc_bounds(*plant, *controller_model(), traj, 1.0, 1.0, 10); },
      "ridc.bounds.t1");
}

}  // namespace
}  // namespace pkmlab
