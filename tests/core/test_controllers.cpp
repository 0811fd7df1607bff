// The controllers (MODEL.md section 5) against independent computations: the closed-form 2 x 2
// Lyapunov solution, the linear error dynamics of exact feedback linearisation, the RIDC and PBRC
// robust terms written out from their formulas, the hand-derived inertia at home, the analytic
// acceleration of Eq. 21, and a plant whose mass matrix is an exact multiple of the model's.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/controllers/pd_gravity.hpp"
#include "core/controllers/ridc.hpp"
#include "core/errors.hpp"
#include "core/analysis/lyapunov.hpp"
#include "core/machines/prc3/rigid_body_model.hpp"
#include "core/machines/prc3/simplified_model.hpp"
#include "core/trajectory.hpp"
#include "tests/core/fixtures.hpp"
#include "tests/core/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::rel_err;

// The paper's design values, written out here rather than taken from IdcGains.
constexpr double kOmegaN = 2 * kPi * 3.0;
constexpr double kKp = kOmegaN * kOmegaN;  // 355.3
constexpr double kKd = 2 * 1.0 * kOmegaN;  // 37.7

const Geometry& geom() {
  static const Geometry g = testing::paper_geometry();
  return g;
}

// The controller's model: w = 0.58 and the true masses times `factor`.
ControllerModel controller_model(double factor = 0.8) {
  ControllerModel cm;
  cm.geom = &geom();
  cm.model.masses = Masses{}.scaled(factor);
  cm.model.mass_factor_w = 0.58;
  return cm;
}

// A measured state (x, x_dot) and the desired motion x_d = x + e, x_dot_d = x_dot + e_dot.
struct Probe {
  KinematicState kin;
  ControlInput in;
  Probe(const Vec3& x, const Vec3& xdot, const Vec3& e, const Vec3& e_dot, const Vec3& xdd_d) {
    compute_kinematics(geom(), x, kin);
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

// Closed-form solution of A2^T Q2 + Q2 A2 = -p I for A2 = [[0, 1], [-kp, -kd]], solved by hand:
// with Q2 = [[q1, q2], [q2, q3]] the (1,1), (2,2) and (1,2) entries give
//   -2 kp q2 = -p,   2 (q2 - kd q3) = -p,   q1 - kd q2 - kp q3 = 0.
struct Lyap2 {
  double q1, q2, q3;
};
Lyap2 lyap2(double kp, double kd, double p) {
  const double q2 = p / (2 * kp);
  const double q3 = p * (1 + kp) / (2 * kp * kd);
  return {kd * q2 + kp * q3, q2, q3};
}

Mat6 pd_state_matrix(double kp, double kd) {
  Mat6 A = Mat6::Zero();
  A.topRightCorner<3, 3>() = Mat3::Identity();
  A.bottomLeftCorner<3, 3>() = -kp * Mat3::Identity();
  A.bottomRightCorner<3, 3>() = -kd * Mat3::Identity();
  return A;
}

// rho of Eq. 42 with ||[K_P I, K_D I]||_2 = sqrt(K_P^2 + K_D^2) (K K^T = (K_P^2 + K_D^2) I).
double rho_formula(const RidcBounds& b, const Vec6& E) {
  const double K_norm = std::sqrt(kKp * kKp + kKd * kKd);
  return (b.alpha * b.X_M + b.alpha * K_norm * E.norm() + b.M_M * b.Phi) / (1 - b.alpha);
}

// mu = B^T Q E = q2 e + q3 e_dot from the closed-form Q (P = p I).
Vec3 mu_formula(const Vec6& E, double p = 10.0) {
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

// ---------------------------------------------------------------------------------------------
// 1. Lyapunov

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

// ---------------------------------------------------------------------------------------------
// 2. IDC

TEST(Idc, GainsAreThePapers) {
  const IdcGains g;
  EXPECT_NEAR(g.kp(), 355.3, 0.05);  // Eq. 31
  EXPECT_NEAR(g.kd(), 37.7, 0.05);
  EXPECT_NEAR(g.kp(), kKp, 1e-12 * kKp);
  EXPECT_NEAR(g.kd(), kKd, 1e-12 * kKd);
}

// With the plant equal to the controller's model, feedback linearisation is exact:
// x_ddot = u = x_ddot_d + K_D e_dot + K_P e.
TEST(Idc, PerfectModelLinearisesTheLoop) {
  testing::RandomStates rs(41);
  for (double factor : {0.8, 1.0, 1.2}) {
    const ControllerModel cm = controller_model(factor);
    InverseDynamicsController idc(cm, IdcGains{});
    for (int k = 0; k < 100; ++k) {
      const Vec3 x = rs.position(geom()), xdot = rs.vector(0.3);
      const Vec3 e = rs.vector(0.01), e_dot = rs.vector(0.1), xdd_d = rs.vector(3.0);
      Probe pr(x, xdot, e, e_dot, xdd_d);
      const Vec3 f = idc.joint_forces(pr.in);
      const Vec3 xddot = simplified_forward_dynamics(geom(), cm.model, pr.kin, xdot, f);
      const Vec3 u = xdd_d + kKd * e_dot + kKp * e;
      EXPECT_LT(rel_err(xddot, u), 1e-12);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 3. RIDC

TEST(Ridc, QIsTheClosedFormLyapunovSolution) {
  const RobustInverseDynamicsController ridc(controller_model());
  const Lyap2 q = lyap2(kKp, kKd, 10.0);
  Mat6 Q_expected;
  Q_expected << q.q1 * Mat3::Identity(), q.q2 * Mat3::Identity(), q.q2 * Mat3::Identity(),
      q.q3 * Mat3::Identity();
  EXPECT_LT((ridc.Q() - Q_expected).norm(), 1e-12 * Q_expected.norm());
  EXPECT_NEAR(ridc.K_norm(), std::sqrt(kKp * kKp + kKd * kKd), 1e-12 * kKp);
}

TEST(Ridc, LargeErrorSaturatesWithNormRho) {
  const ControllerModel cm = controller_model();
  RidcParams params;
  RobustInverseDynamicsController ridc(cm, params);
  const Vec3 x = geom().home() + Vec3(0.01, -0.005, 0.02), xdot(0.05, -0.1, 0.02);
  const Vec3 e(0.1, -0.2, 0.05), e_dot(3.0, 6.0, -9.0), xdd_d(0.5, -1.0, 0.2);
  Probe pr(x, xdot, e, e_dot, xdd_d);
  Vec6 E;
  E << e, e_dot;
  const Vec3 mu = mu_formula(E);
  ASSERT_GT(mu.norm(), 5 * params.eps);

  const Vec3 f = ridc.joint_forces(pr.in);
  const ControlDiagnostics d = ridc.diagnostics();
  const double rho = rho_formula(params.bounds, E);
  EXPECT_TRUE(d.saturated);
  EXPECT_NEAR(d.robust_norm_arg, mu.norm(), 1e-12 * mu.norm());
  EXPECT_NEAR(d.robust_term.norm(), rho, 1e-12 * rho);
  EXPECT_LT(rel_err(d.robust_term, Vec3(rho * mu / mu.norm())), 1e-12);
  EXPECT_NEAR(ridc.rho(E), rho, 1e-12 * rho);

  // The force: with the plant equal to the controller's model, x_ddot = u + r.
  const Vec3 xddot = simplified_forward_dynamics(geom(), cm.model, pr.kin, xdot, f);
  const Vec3 expected = xdd_d + kKd * e_dot + kKp * e + rho * mu / mu.norm();
  EXPECT_LT(rel_err(xddot, expected), 1e-12);
}

TEST(Ridc, SmallErrorIsInTheBoundaryLayer) {
  const ControllerModel cm = controller_model();
  RidcParams params;
  RobustInverseDynamicsController ridc(cm, params);
  const Vec3 x = geom().home() + Vec3(-0.02, 0.01, 0.0), xdot(0.1, 0.0, -0.05);
  const Vec3 e(1e-4, -2e-4, 5e-5), e_dot(1e-3, 2e-3, -1e-3), xdd_d(0.0, 1.0, 0.0);
  Probe pr(x, xdot, e, e_dot, xdd_d);
  Vec6 E;
  E << e, e_dot;
  const Vec3 mu = mu_formula(E);
  ASSERT_LT(mu.norm(), 0.1 * params.eps);

  const Vec3 f = ridc.joint_forces(pr.in);
  const ControlDiagnostics d = ridc.diagnostics();
  const double rho = rho_formula(params.bounds, E);
  EXPECT_FALSE(d.saturated);
  EXPECT_LT(rel_err(d.robust_term, Vec3(rho * mu / params.eps)), 1e-12);
  EXPECT_LT(d.robust_term.norm(), rho);
  const Vec3 xddot = simplified_forward_dynamics(geom(), cm.model, pr.kin, xdot, f);
  const Vec3 expected = xdd_d + kKd * e_dot + kKp * e + rho * mu / params.eps;
  EXPECT_LT(rel_err(xddot, expected), 1e-12);
}

TEST(Ridc, RobustTermIsContinuousAcrossTheBoundaryLayer) {
  RidcParams params;
  RobustInverseDynamicsController ridc(controller_model(), params);
  const Vec3 x = geom().home(), xdot = Vec3::Zero();
  Vec6 E0;
  E0 << 0.003, -0.001, 0.002, 0.4, -0.7, 0.3;
  const double s_star = params.eps / mu_formula(E0).norm();  // ||mu(s E0)|| = s ||mu(E0)||
  auto r_at = [&](double s, bool& saturated) {
    Probe pr(x, xdot, s * E0.head<3>(), s * E0.tail<3>(), Vec3::Zero());
    ridc.joint_forces(pr.in);
    saturated = ridc.diagnostics().saturated;
    return Vec3(ridc.diagnostics().robust_term);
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
  const RigidBodyModel plant = RigidBodyModel::uniform_rods(Masses{}, 0.4, 9.807);
  const double X_M_exact = max_helix_acceleration(0.0, 2.0, 400000);
  for (double factor : {0.8, 1.2}) {
    const RidcBounds b =
        compute_ridc_bounds(geom(), plant, controller_model(factor), traj, 0.0, 2.0, 20001);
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
  const RigidBodyModel plant = RigidBodyModel::point_mass_legs(Masses{}, 0.58, 0.4, 9.807);
  SimplifiedModel truth;
  truth.mass_factor_w = 0.58;
  const int n = 401;
  double max_H = 0, max_Minv = 0;
  for (int k = 0; k < n; ++k) {
    const TrajectoryPoint pt = traj.sample(2.0 * k / (n - 1));
    KinematicState s;
    compute_kinematics(geom(), pt.p, s);
    TaskSpaceDynamics d;
    task_space_dynamics(geom(), truth, s, pt.v, d);
    max_H = std::max(max_H, (d.C * pt.v + d.G).norm());
    max_Minv =
        std::max(max_Minv, 1.0 / Eigen::SelfAdjointEigenSolver<Mat3>(d.M).eigenvalues().minCoeff());
  }
  for (double factor : {0.8, 1.2, 1.0}) {
    const RidcBounds b =
        compute_ridc_bounds(geom(), plant, controller_model(factor), traj, 0.0, 2.0, n);
    EXPECT_NEAR(b.alpha, std::abs(1 - factor), 1e-12);
    EXPECT_NEAR(b.Phi, std::abs(1 - factor) * max_H, 1e-11 * max_H);
    EXPECT_NEAR(b.M_M, max_Minv, 1e-12 * max_Minv);
  }
}

TEST(Ridc, BoundsRefuseAnUncertaintyTooLargeForTheDesign) {
  const HelixTrajectory traj(geom().h0());
  const RigidBodyModel plant = RigidBodyModel::uniform_rods(Masses{}, 0.4, 9.807);
  // M^ about 2.5 M: ||I - M^-1 M^|| about 1.5 >= 1.
  try {
    compute_ridc_bounds(geom(), plant, controller_model(2.5), traj, 0.0, 2.0, 101);
    ADD_FAILURE() << "alpha >= 1 accepted";
  } catch (const ParameterError&) {
    ADD_FAILURE() << "expected the design error, not a parameter error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("impossible"), std::string::npos) << e.what();
  }
  expect_parameter_error(
      [&] { compute_ridc_bounds(geom(), plant, controller_model(), traj, 0.0, 2.0, 1); },
      "ridc.bounds.samples");
  expect_parameter_error(
      [&] { compute_ridc_bounds(geom(), plant, controller_model(), traj, 1.0, 1.0, 10); },
      "ridc.bounds.t1");
}

// ---------------------------------------------------------------------------------------------
// 4. PBRC

// Y built column by column from task_space_dynamics, independently of regressor(): Y theta is
// linear in theta = [m_s, m_p, m_l], and column k is M_x a + C_x v + G_x for theta = unit vector k,
// i.e. masses with m_s + (1 - w) m_l = [k == 0], m_p + 3 w m_l = [k == 1], m_l = [k == 2].
Mat3 regressor_by_columns(const KinematicState& s, const Vec3& xdot, const Vec3& a, const Vec3& v,
                          double w = 0.58) {
  Mat3 Y;
  for (int k = 0; k < 3; ++k) {
    SimplifiedModel m;
    m.mass_factor_w = w;
    const double ml = k == 2 ? 1.0 : 0.0;
    m.masses = {(k == 1 ? 1.0 : 0.0) - 3 * w * ml, (k == 0 ? 1.0 : 0.0) - (1 - w) * ml, ml};
    TaskSpaceDynamics d;
    task_space_dynamics(geom(), m, s, xdot, d);
    Y.col(k) = d.M * a + d.C * v + d.G;
  }
  return Y;
}

TEST(Pbrc, LargeErrorSaturatesWithNormD) {
  const ControllerModel cm = controller_model();
  const PbrcParams params;  // K 150, Lambda 200, d 1.17, eps 0.5
  PassivityBasedRobustController pbrc(cm, params);
  const Vec3 x = geom().home() + Vec3(0.03, -0.02, -0.01), xdot(0.1, 0.05, -0.2);
  const Vec3 e(0.002, -0.001, 0.003), e_dot(0.02, 0.01, -0.03), xdd_d(1.0, -0.5, 0.3);
  Probe pr(x, xdot, e, e_dot, xdd_d);
  const Vec3 v = pr.in.desired.v + 200 * e, a = xdd_d + 200 * e_dot, r = e_dot + 200 * e;
  const Mat3 Y = regressor_by_columns(pr.kin, xdot, a, v);
  const Vec3 xi = Y.transpose() * r;
  ASSERT_GT(xi.norm(), 5 * params.eps);

  const Vec3 f = pbrc.joint_forces(pr.in);
  const ControlDiagnostics d = pbrc.diagnostics();
  EXPECT_TRUE(d.saturated);
  EXPECT_NEAR(d.robust_norm_arg, xi.norm(), 1e-10 * xi.norm());
  EXPECT_NEAR(d.robust_term.norm(), 1.17, 1e-12);
  const Vec3 dtheta = 1.17 * xi / xi.norm();
  EXPECT_LT(rel_err(d.robust_term, dtheta), 1e-10);
  const Vec3 theta0(1.297 * 0.8 + 0.42 * 0.906 * 0.8, 3.982 * 0.8 + 1.74 * 0.906 * 0.8,
                    0.906 * 0.8);
  EXPECT_LT(rel_err(pbrc.theta0(), theta0), 1e-14);
  const Vec3 f_x = Y * (theta0 + dtheta) + 150 * r;
  EXPECT_LT(rel_err(Vec3(pr.kin.J.transpose() * f), f_x), 1e-12);
}

TEST(Pbrc, SmallErrorIsInTheBoundaryLayer) {
  const ControllerModel cm = controller_model();
  const PbrcParams params;
  PassivityBasedRobustController pbrc(cm, params);
  const Vec3 x = geom().home() + Vec3(-0.01, 0.01, 0.03), xdot(-0.05, 0.0, 0.1);
  const Vec3 e(1e-6, -2e-6, 1e-6), e_dot(1e-5, 2e-5, -1e-5), xdd_d(0.2, 0.1, -0.4);
  Probe pr(x, xdot, e, e_dot, xdd_d);
  const Vec3 v = pr.in.desired.v + 200 * e, a = xdd_d + 200 * e_dot, r = e_dot + 200 * e;
  const Mat3 Y = regressor_by_columns(pr.kin, xdot, a, v);
  const Vec3 xi = Y.transpose() * r;
  ASSERT_LT(xi.norm(), 0.5 * params.eps);
  ASSERT_GT(xi.norm(), 0.0);

  const Vec3 f = pbrc.joint_forces(pr.in);
  const ControlDiagnostics d = pbrc.diagnostics();
  EXPECT_FALSE(d.saturated);
  const Vec3 dtheta = 1.17 * xi / 0.5;
  EXPECT_LT(rel_err(d.robust_term, dtheta), 1e-10);
  EXPECT_LT(d.robust_term.norm(), 1.17);
  const Vec3 f_x = Y * (cm.model.theta() + dtheta) + 150 * r;
  EXPECT_LT(rel_err(Vec3(pr.kin.J.transpose() * f), f_x), 1e-12);
}

// With d = 0 the robust term vanishes and PBRC is Eq. 47: f_x = M^ a + C^ v + G^ + K r.
TEST(Pbrc, WithoutRobustTermIsTheModelPlusKr) {
  testing::RandomStates rs(42);
  const ControllerModel cm = controller_model(1.2);
  PbrcParams params;
  params.d = 0.0;
  params.K = 90.0;
  params.Lambda = 35.0;
  PassivityBasedRobustController pbrc(cm, params);
  for (int k = 0; k < 100; ++k) {
    const Vec3 x = rs.position(geom()), xdot = rs.vector(0.3);
    const Vec3 e = rs.vector(0.01), e_dot = rs.vector(0.1), xdd_d = rs.vector(3.0);
    Probe pr(x, xdot, e, e_dot, xdd_d);
    const Vec3 f = pbrc.joint_forces(pr.in);
    EXPECT_EQ(pbrc.diagnostics().robust_term, Vec3::Zero());
    const Vec3 v = pr.in.desired.v + 35.0 * e, a = xdd_d + 35.0 * e_dot, r = e_dot + 35.0 * e;
    TaskSpaceDynamics d;
    task_space_dynamics(geom(), cm.model, pr.kin, xdot, d);
    const Vec3 f_x = d.M * a + d.C * v + d.G + 90.0 * r;
    EXPECT_LT(rel_err(Vec3(pr.kin.J.transpose() * f), f_x), 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// 5. PD + gravity

TEST(PdGravity, AtRestOnTheTargetGivesTheModelsStaticForces) {
  testing::RandomStates rs(43);
  const ControllerModel cm = controller_model();
  PdGravityController pd(cm);
  for (int k = 0; k < 50; ++k) {
    const Vec3 x = rs.position(geom());
    Probe pr(x, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), rs.vector(3.0));
    const Vec3 f = pd.joint_forces(pr.in);
    const Vec3 f_static =
        simplified_inverse_dynamics(geom(), cm.model, pr.kin, Vec3::Zero(), Vec3::Zero());
    EXPECT_LT(rel_err(f, f_static), 1e-13);
  }
}

// m_eff = trace(M_x(home)) / 3 by hand: at home every row of J is l_i0^T / lambda with
// ||l_i0|| = 1 and lambda = ((b - a) cos alpha - h0 sin alpha) / l, so trace(J^T J) = 3 / lambda^2;
// trace(s_0^T s_0) = 3. Hence m_eff = m_s / lambda^2 + m_p - w m_l (barred masses).
TEST(PdGravity, DefaultGainsComeFromIdcAndTheInertiaAtHome) {
  const double w = 0.58, f = 0.8;
  const double ms = f * (1.297 + (1 - w) * 0.906), mp = f * (3.982 + 3 * w * 0.906);
  const double a = 0.336, b = 0.152, l = 0.4, al = kPi / 6;
  const double h0 = std::sqrt(l * l - (a - b) * (a - b));
  const double lambda = ((b - a) * std::cos(al) - h0 * std::sin(al)) / l;
  const double m_eff = ms / (lambda * lambda) + mp - w * f * 0.906;
  const ControllerModel cm = controller_model(f);
  const PdGravityController pd(cm);
  EXPECT_NEAR(pd.gains().kp, kKp * m_eff, 1e-12 * kKp * m_eff);
  EXPECT_NEAR(pd.gains().kd, kKd * m_eff, 1e-12 * kKd * m_eff);

  // Off the target: J^T f = K_p e + K_d e_dot + G^_x.
  testing::RandomStates rs(44);
  PdGravityController pd2(cm, PdGravityGains{1000.0, 60.0});
  for (int k = 0; k < 20; ++k) {
    const Vec3 x = rs.position(geom()), xdot = rs.vector(0.3);
    const Vec3 e = rs.vector(0.01), e_dot = rs.vector(0.1);
    Probe pr(x, xdot, e, e_dot, rs.vector(3.0));
    TaskSpaceDynamics d;
    task_space_dynamics(geom(), cm.model, pr.kin, xdot, d);
    const Vec3 f_x = 1000.0 * e + 60.0 * e_dot + d.G;
    EXPECT_LT(rel_err(Vec3(pr.kin.J.transpose() * pd2.joint_forces(pr.in)), f_x), 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// 6. Bad parameters

TEST(ControllerParameters, BadValuesAreRefusedNamingTheField) {
  const ControllerModel cm = controller_model();
  auto ridc_with = [&](const std::function<void(RidcParams&)>& change) {
    RidcParams p;
    change(p);
    RobustInverseDynamicsController c(cm, p);
  };
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.alpha = 1.0; }); },
                         "ridc.bounds.alpha");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.alpha = 1.5; }); },
                         "ridc.bounds.alpha");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.alpha = -0.1; }); },
                         "ridc.bounds.alpha");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.eps = 0.0; }); }, "ridc.eps");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.eps = -0.2; }); }, "ridc.eps");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.P_scale = 0.0; }); },
                         "ridc.P_scale");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.pd.omega_n = -1.0; }); },
                         "ridc.pd.omega_n");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.pd.zeta = -1.0; }); },
                         "ridc.pd.zeta");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.M_M = -0.23; }); },
                         "ridc.bounds.M_M");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.Phi = std::nan(""); }); },
                         "ridc.bounds.Phi");
  expect_parameter_error([] { RidcBounds::paper(3); }, "ridc.variant");

  expect_parameter_error(
      [&] {
        InverseDynamicsController c(cm, IdcGains{-18.8, 1.0});
      },
      "idc.omega_n");
  expect_parameter_error([&] { InverseDynamicsController c(cm, IdcGains{18.8, 0.0}); }, "idc.zeta");

  auto pbrc_with = [&](const std::function<void(PbrcParams&)>& change) {
    PbrcParams p;
    change(p);
    PassivityBasedRobustController c(cm, p);
  };
  expect_parameter_error([&] { pbrc_with([](PbrcParams& p) { p.K = -150; }); }, "pbrc.K");
  expect_parameter_error([&] { pbrc_with([](PbrcParams& p) { p.Lambda = -200; }); }, "pbrc.Lambda");
  expect_parameter_error([&] { pbrc_with([](PbrcParams& p) { p.d = -1.17; }); }, "pbrc.d");
  expect_parameter_error([&] { pbrc_with([](PbrcParams& p) { p.eps = 0.0; }); }, "pbrc.eps");
  expect_parameter_error([&] { pbrc_with([](PbrcParams& p) { p.eps = -0.5; }); }, "pbrc.eps");

  expect_parameter_error(
      [&] {
        PdGravityController c(cm, PdGravityGains{-1.0, 10.0});
      },
      "pd_gravity.kp");
  expect_parameter_error(
      [&] {
        PdGravityController c(cm, PdGravityGains{1.0, -10.0});
      },
      "pd_gravity.kd");
  expect_parameter_error(
      [&] {
        PdGravityController c(cm, IdcGains{-1.0, 1.0});
      },
      "pd_gravity.omega_n");

  // The controller's model is validated too; a model without geometry is refused.
  ControllerModel bad = cm;
  bad.model.mass_factor_w = 1.5;
  expect_parameter_error([&] { InverseDynamicsController c(bad); }, "model.mass_factor_w");
  bad = cm;
  bad.geom = nullptr;
  EXPECT_THROW(PassivityBasedRobustController c(bad), Error);
  // A missing kinematic state is an error, not a crash.
  InverseDynamicsController idc(cm);
  ControlInput in;
  EXPECT_THROW(idc.joint_forces(in), Error);
}

}  // namespace
}  // namespace pkmlab
