// The controllers (docs/MODEL.md section 5) against independent computations: the linear error
// dynamics of exact feedback linearisation (IDC), the PBRC robust term written out from its
// formulas with a regressor built column by column from the model, the hand-derived inertia at
// home (PD + gravity), and refused parameters. RIDC: test_ridc.cpp; the bandwidth rules:
// test_controller_bandwidth.cpp; every declared range of the structs validated by a declaration
// they convert to: test_declared_validation.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/controllers/pd_gravity.hpp"
#include "core/controllers/ridc.hpp"
#include "core/errors.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "tests/core/controller_fixtures.hpp"
#include "tests/support/fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using namespace testing;

// ---------------------------------------------------------------------------------------------
// 1. IDC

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
    const MachinePtr cm = controller_model(factor);
    InverseDynamicsController idc(cm, IdcGains{});
    const auto data = idc.create_data();
    for_random_probes(rs, 100, [&](const Probe& pr) {
      const Vec3 f = idc.joint_forces(pr.in, *data);
      const Vec3 xddot = cm->simplified_forward_dynamics(pr.kin, pr.in.xdot, f);
      const Vec3 u = pr.in.desired.a + kKd * pr.error_dot + kKp * pr.error;
      EXPECT_LT(rel_err(xddot, u), 1e-12);
    });
  }
}

// ---------------------------------------------------------------------------------------------
// 2. PBRC

// Y built column by column from task_space_dynamics, independently of regressor(): Y theta is
// linear in theta = [m_s, m_p, m_l], and column k is M_x a + C_x v + G_x for theta = unit vector k,
// i.e. masses with m_s + (1 - w) m_l = [k == 0], m_p + 3 w m_l = [k == 1], m_l = [k == 2].
Mat3 regressor_by_columns(const prc3::State& s, const Vec3& xdot, const Vec3& a, const Vec3& v,
                          double w = 0.58) {
  Mat3 Y;
  for (int k = 0; k < 3; ++k) {
    prc3::SimplifiedModel m;
    m.mass_factor_w = w;
    const double ml = k == 2 ? 1.0 : 0.0;
    m.masses = {(k == 1 ? 1.0 : 0.0) - 3 * w * ml, (k == 0 ? 1.0 : 0.0) - (1 - w) * ml, ml};
    TaskSpaceDynamics d;
    prc3::task_space_dynamics(geom(), m, s, xdot, d);
    Y.col(k) = d.M * a + d.C * v + d.G;
  }
  return Y;
}

TEST(Pbrc, LargeErrorSaturatesWithNormD) {
  const MachinePtr cm = controller_model();
  const PbrcParams params;  // K 150, Lambda 200, d 1.17, eps 0.5
  PassivityBasedRobustController pbrc(cm, params);
  const Vec3 x = geom().home() + Vec3(0.03, -0.02, -0.01), xdot(0.1, 0.05, -0.2);
  const Vec3 e(0.002, -0.001, 0.003), e_dot(0.02, 0.01, -0.03), xdd_d(1.0, -0.5, 0.3);
  Probe pr(x, xdot, e, e_dot, xdd_d);
  const Vec3 v = pr.in.desired.v + 200 * e, a = xdd_d + 200 * e_dot, r = e_dot + 200 * e;
  const Mat3 Y = regressor_by_columns(pr.kin, xdot, a, v);
  const Vec3 xi = Y.transpose() * r;
  ASSERT_GT(xi.norm(), 5 * params.eps);

  const auto data = pbrc.create_data();
  const Vec3 f = pbrc.joint_forces(pr.in, *data);
  const ControlDiagnostics d = data->diagnostics;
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
  const MachinePtr cm = controller_model();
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

  const auto data = pbrc.create_data();
  const Vec3 f = pbrc.joint_forces(pr.in, *data);
  const ControlDiagnostics d = data->diagnostics;
  EXPECT_FALSE(d.saturated);
  const Vec3 dtheta = 1.17 * xi / 0.5;
  EXPECT_LT(rel_err(d.robust_term, dtheta), 1e-10);
  EXPECT_LT(d.robust_term.norm(), 1.17);
  const Vec3 f_x = Y * (Vec3(cm->theta()) + dtheta) + 150 * r;
  EXPECT_LT(rel_err(Vec3(pr.kin.J.transpose() * f), f_x), 1e-12);
}

// With d = 0 the robust term vanishes and PBRC is Eq. 47: f_x = M^ a + C^ v + G^ + K r.
TEST(Pbrc, WithoutRobustTermIsTheModelPlusKr) {
  testing::RandomStates rs(42);
  const MachinePtr cm = controller_model(1.2);
  PbrcParams params;
  params.d = 0.0;
  params.K = 90.0;
  params.Lambda = 35.0;
  PassivityBasedRobustController pbrc(cm, params);
  const auto data = pbrc.create_data();
  for_random_probes(rs, 100, [&](const Probe& pr) {
    const Vec3 f = pbrc.joint_forces(pr.in, *data);
    EXPECT_EQ(data->diagnostics.robust_term, Vec3::Zero());
    const Vec3 e = pr.error, e_dot = pr.error_dot;
    const Vec3 v = pr.in.desired.v + 35.0 * e, a = pr.in.desired.a + 35.0 * e_dot;
    const Vec3 r = e_dot + 35.0 * e;
    TaskSpaceDynamics d;
    cm->task_space_dynamics(pr.kin, pr.in.xdot, d);
    const Vec3 f_x = d.M * a + d.C * v + d.G + 90.0 * r;
    EXPECT_LT(rel_err(Vec3(pr.kin.J.transpose() * f), f_x), 1e-12);
  });
}

// ---------------------------------------------------------------------------------------------
// 3. PD + gravity

TEST(PdGravity, AtRestOnTheTargetGivesTheModelsStaticForces) {
  testing::RandomStates rs(43);
  const MachinePtr cm = controller_model();
  PdGravityController pd(cm);
  const auto data = pd.create_data();
  for (int k = 0; k < 50; ++k) {
    const Vec3 x = rs.position(geom());
    Probe pr(x, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), rs.vector(3.0));
    const Vec3 f = pd.joint_forces(pr.in, *data);
    const Vec3 f_static = cm->simplified_inverse_dynamics(pr.kin, Vec3::Zero(), Vec3::Zero());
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
  const MachinePtr cm = controller_model(f);
  const PdGravityController pd(cm);
  EXPECT_NEAR(pd.gains().kp, kKp * m_eff, 1e-12 * kKp * m_eff);
  EXPECT_NEAR(pd.gains().kd, kKd * m_eff, 1e-12 * kKd * m_eff);

  // Off the target: J^T f = K_p e + K_d e_dot + G^_x.
  testing::RandomStates rs(44);
  PdGravityController pd2(cm, PdGravityGains{1000.0, 60.0});
  const auto data = pd2.create_data();
  for_random_probes(rs, 20, [&](const Probe& pr) {
    TaskSpaceDynamics d;
    cm->task_space_dynamics(pr.kin, pr.in.xdot, d);
    const Vec3 f_x = 1000.0 * pr.error + 60.0 * pr.error_dot + d.G;
    EXPECT_LT(rel_err(Vec3(pr.kin.J.transpose() * pd2.joint_forces(pr.in, *data)), f_x), 1e-12);
  });
}

// ---------------------------------------------------------------------------------------------
// 4. Bad parameters

TEST(ControllerParameters, BadValuesAreRefusedNamingTheField) {
  const MachinePtr cm = controller_model();
  auto ridc_with = [&](const std::function<void(RidcParams&)>& change) {
    RidcParams p;
    change(p);
    RobustInverseDynamicsController c(cm, p);
  };
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.alpha = 1.0; }); },
                         "ridc.alpha");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.alpha = 1.5; }); },
                         "ridc.alpha");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.alpha = -0.1; }); },
                         "ridc.alpha");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.eps = 0.0; }); }, "ridc.eps");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.eps = -0.2; }); }, "ridc.eps");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.P_scale = 0.0; }); },
                         "ridc.P_scale");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.pd.omega_n = -1.0; }); },
                         "ridc.omega_n_hz");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.pd.zeta = -1.0; }); }, "ridc.zeta");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.M_M = -0.23; }); },
                         "ridc.M_M");
  expect_parameter_error([&] { ridc_with([](RidcParams& p) { p.bounds.Phi = std::nan(""); }); },
                         "ridc.Phi");
  expect_parameter_error([] { RidcBounds::paper(3); }, "ridc.variant");

  expect_parameter_error(
      [&] {
        InverseDynamicsController c(cm, IdcGains{-18.8, 1.0});
      },
      "idc.omega_n_hz");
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
      "pd_gravity.omega_n_hz");

  // The controller's model is validated too (a machine with w outside [0, 1] is not built); a
  // controller without a model is refused.
  expect_parameter_error(
      [&] { InverseDynamicsController c(cm->with_parameter("model.mass_factor_w", 1.5)); },
      "model.mass_factor_w");
  EXPECT_THROW(PassivityBasedRobustController c(MachinePtr{}), Error);
  EXPECT_THROW(InverseDynamicsController c(MachinePtr{}), Error);
  EXPECT_THROW(RobustInverseDynamicsController c(MachinePtr{}), Error);
  EXPECT_THROW(PdGravityController c(MachinePtr{}, PdGravityGains{1.0, 1.0}), Error);
  // A missing kinematic state is an error, not a crash.
  InverseDynamicsController idc(cm);
  const auto data = idc.create_data();
  ControlInput in;
  EXPECT_THROW(idc.joint_forces(in, *data), Error);
}

}  // namespace
}  // namespace pkmlab
