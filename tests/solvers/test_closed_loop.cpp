// The closed-loop simulator (solvers/closed_loop.*, solvers/tracking.*) against results derived
// independently: the exact error dynamics of inverse dynamics control on a perfect model, the
// static equilibrium of IDC with a mass error (derived below), and the settling time of a
// critically damped second-order loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/controllers/idc.hpp"
#include "core/machines/prc3/helix.hpp"
#include "core/plant.hpp"
#include "core/trajectories/hold.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/tracking.hpp"
#include "tests/solvers/closed_loop_fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using namespace testing;

// ------------------------------------------------------------------------------------------------
// 1. Perfect model. With M^_x = M_x, C^_x = C_x, G^_x = G_x and the measured state equal to the
// true one (FK converged to 1e-14 m), the plant's forward dynamics x_ddot = M_x^-1 (J^T f - C_x
// x_dot - G_x) and IDC's f = J^-T (M_x u + C_x x_dot + G_x) give x_ddot = u exactly, i.e.
//   e_ddot + K_D e_dot + K_P e = 0,  e(0) = e_dot(0) = 0   =>   e(t) = 0 for all t.
// What remains is integration error: CVODE's local error is kept below rtol |x| + atol = 1e-8 x
// 0.36 m + 1e-10 = 4e-9 m, and the error dynamics are exponentially stable (critically damped,
// omega_n = 18.8 rad/s), so the local errors are damped rather than accumulated: a few 1e-9 m.
// The bound 1e-6 m leaves a factor of >= 100 over that and is still 1000 times below the
// 4.8 mm tracking error of the paper's IDC, so any model mismatch in the loop would show.
class PerfectModel : public ::testing::TestWithParam<bool> {};

TEST_P(PerfectModel, IdcTracksEq21ExactlyUpToIntegrationError) {
  const bool exact_state = GetParam();
  const SimplifiedPlant plant(controller_model(1.0));
  const InverseDynamicsController idc(controller_model(1.0));
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.sensor.exact_state = exact_state;
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, idc, traj, opt);
  ASSERT_TRUE(r.ok) << r.failure_kind << ": " << r.failure_message;
  ASSERT_EQ(r.samples.size(), expected_samples(0.0, 2.0, 1000.0));
  EXPECT_DOUBLE_EQ(r.samples.back().t, 2.0);
  const double e_max = max_abs_e(r);
  EXPECT_LT(e_max, 1e-6) << "max |e| = " << e_max << " m";
  if (!exact_state) {
    EXPECT_GT(r.stats.fk_calls, 0);  // FK really was in the loop
  } else {
    EXPECT_EQ(r.stats.fk_calls, 0);
  }
  RecordProperty("max_abs_e_m", sci(e_max));
}

INSTANTIATE_TEST_SUITE_P(Sensor, PerfectModel, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return std::string(i.param ? "exact_state" : "joint_fk");
                         });

// ------------------------------------------------------------------------------------------------
// 2. Gravity offset of IDC with a mass error.
//
// Plant (rigid body):  M(x) x_ddot + h(x, x_dot) = J^T f.
// IDC:                 J^T f = f_x = M^_x u + C^_x x_dot + G^_x,  u = x_ddot_d + K_D e_dot + K_P e.
// At rest on a hold point (x_dot = x_ddot = 0, x_dot_d = x_ddot_d = 0, e_dot = 0), with the
// measured x equal to the true one, h(x, 0) = G_true(x) is the plant's static task-space gravity
// load and the two equations give
//   M^_x(x) K_P e + G^_x(x) = G_true(x)   =>   e = (K_P M^_x(x))^-1 (G_true(x) - G^_x(x)),
// to be evaluated at the steady x = x_d - e. Three checks of the run's final error e(3 s):
//  - against the relation evaluated at the steady x the run reached. It is exact once the
//    transient has died: after 3 s of a critically damped loop the transient has decayed by
//    (1 + omega_n t) e^(-omega_n t) = 1e-23, and the integration error (rtol 1e-8) is ~1e-8
//    relative. Tolerance 1e-6 relative.
//  - against the a-priori prediction without the run: the fixed point e = e_est(x_d - e),
//    iterated from e = 0 (a contraction: d e_est / d x is ~1e-2, see below). Same tolerance.
//  - against the first iterate, e_est(x_d): it misses the shift (d e_est / d x) e of the
//    estimate over the ~5 mm between x_d and x. M^_x, G^_x and G_true vary on the machine's
//    length scale (~0.4 m), so the shift is of order 5 mm / 0.4 m ~ 1e-2 relative; tolerance
//    2e-2 (measured 8e-3), and the fixed point must beat it by orders of magnitude.
struct Equilibrium {
  Vec3 e_est;    // (K_P M^_x)^-1 (G_true - G^_x) at x
  Vec3 G_true;   // rigid h(x, 0)
  Vec3 G_model;  // controller's G^_x(x)
};

Equilibrium idc_static_error(const Vec3& x, const Machine& plant_model, const Machine& ctrl_model) {
  const auto ks = plant_model.create_state();
  plant_model.kinematics(x, *ks);
  RigidBodyDynamics rb;
  plant_model.prototype_dynamics(*ks, Vec3::Zero(), rb);
  TaskSpaceDynamics d;
  ctrl_model.task_space_dynamics(*ks, Vec3::Zero(), d);
  Equilibrium out;
  out.G_true = rb.h;
  out.G_model = d.G;
  out.e_est = (kKp * d.M).lu().solve(rb.h - d.G);
  return out;
}

TEST(GravityOffset, IdcSteadyErrorOnAHoldPointMatchesTheStaticEquilibrium) {
  const MachinePtr plant_model = rigid_true();
  const RigidBodyPlant plant(plant_model);
  const MachinePtr cm = controller_model(0.8);
  const InverseDynamicsController idc(cm);
  const Vec3 x_hold = geom().home() + Vec3(0.01, -0.01, 0.005);
  const HoldTrajectory hold(x_hold, 3.0);
  SimulationOptions opt;
  opt.t_end = 3.0;
  opt.output_rate_hz = 100.0;
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, idc, hold, opt);
  ASSERT_TRUE(r.ok) << r.failure_kind << ": " << r.failure_message;
  const Sample& last = r.samples.back();
  ASSERT_DOUBLE_EQ(last.t, 3.0);
  EXPECT_LT(last.edot.norm(), 1e-7);  // at rest (transient decayed by 1e-23)

  const Equilibrium at_x = idc_static_error(last.x, *plant_model, *cm);
  const Equilibrium at_xd = idc_static_error(x_hold, *plant_model, *cm);
  Vec3 e_fp = Vec3::Zero();
  for (int it = 0; it < 30; ++it) e_fp = idc_static_error(x_hold - e_fp, *plant_model, *cm).e_est;
  // The load is real: a 20 % mass underestimate leaves ~20 % of the gravity load uncompensated.
  ASSERT_GT(at_x.e_est.norm(), 1e-3);
  ASSERT_GT((at_x.G_true - at_x.G_model).norm(), 0.1 * at_x.G_true.norm());
  const double rel_x = testing::rel_err(last.e, at_x.e_est);
  const double rel_fp = testing::rel_err(last.e, e_fp);
  const double rel_xd = testing::rel_err(last.e, at_xd.e_est);
  EXPECT_LT(rel_x, 1e-6) << "e = " << last.e.transpose() << ", estimate at x "
                         << at_x.e_est.transpose();
  EXPECT_LT(rel_fp, 1e-6) << "e = " << last.e.transpose() << ", fixed point " << e_fp.transpose();
  EXPECT_LT(rel_xd, 2e-2) << "e = " << last.e.transpose() << ", estimate at x_d "
                          << at_xd.e_est.transpose();
  RecordProperty("steady_e_m", sci(last.e.norm()));
  RecordProperty("rel_err_estimate_at_x", sci(rel_x));
  RecordProperty("rel_err_fixed_point", sci(rel_fp));
  RecordProperty("rel_err_estimate_at_xd", sci(rel_xd));
}

// Along Eq. 21 the same balance acquires the trajectory's dynamic terms. With x_ddot = x_ddot_d
// - e_ddot:
//   M^_x (K_P e + K_D e_dot) + M e_ddot = (M - M^_x) x_ddot_d + h(x, x_dot) - C^_x x_dot - G^_x.
// The static estimate keeps only G_true - G^_x on the right and drops the left's derivatives.
// On [1, 2] s (the start-up transient has decayed by 1e-7) the mean of the dropped terms is
// small against the gravity offset: the mean accelerations of Eq. 21 over [1, 2] s are
// (0.157, 0.039, -0.157) m/s^2 (2 pi A for x and z, A = 0.025 m; 0.025 pi / 2 for y), 1.6 % of
// g, and the inertia error (M - M^_x) is 20 % of M as the gravity error is 20 % of G; the
// velocity products are ~|v|^2 / l = 0.3^2 / 0.4 = 0.2 m/s^2, another ~2 % of g at most. So the
// mean e_y may differ from the static estimate (evaluated along x_d) by a few percent:
// tolerance 5 %.
// A second, quasi-static estimate keeps the dynamic right-hand side at the desired state:
//   e_qs = (K_P M^_x)^-1 [(M - M^_x) x_ddot_d + h(x_d, x_dot_d) - C^_x x_dot_d - G^_x];
// it neglects (K_P M^_x)^-1 (M^_x K_D e_dot + M e_ddot) and the difference between x and x_d.
// Averaged over [1, 2] s the neglected terms are ~(K_D / K_P) (e(2) - e(1)) and
// (e_dot(2) - e_dot(1)) / K_P: with e_y changing by < 1 mm and e_dot_y by < 10 mm/s over the
// window, < 0.11 mm + 0.03 mm, i.e. < 3 % of the 5 mm offset, and the x-vs-x_d shift adds the
// ~1 % of the hold test above. Tolerance 3 % on the mean e_y (crude bounds: the measured
// agreement is several times better for both estimates, and better for this one).
TEST(GravityOffset, IdcMeanErrorAlongEq21MatchesTheStaticEstimate) {
  const MachinePtr plant_model = rigid_true();
  const RigidBodyPlant plant(plant_model);
  const MachinePtr cm = controller_model(0.8);
  const InverseDynamicsController idc(cm);
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, idc, traj, opt);
  ASSERT_TRUE(r.ok) << r.failure_kind << ": " << r.failure_message;
  double sum_e = 0, sum_static = 0, sum_qs = 0;
  int n = 0;
  for (const Sample& s : r.samples) {
    if (s.t < 1.0 - 1e-12) continue;
    const TrajectoryPoint d = traj.sample(s.t);
    sum_e += s.e.y();
    sum_static += idc_static_error(d.p, *plant_model, *cm).e_est.y();
    const auto ks = plant_model->create_state();
    plant_model->kinematics(d.p, *ks);
    RigidBodyDynamics rb;
    plant_model->prototype_dynamics(*ks, d.v, rb);
    TaskSpaceDynamics td;
    cm->task_space_dynamics(*ks, d.v, td);
    const Vec3 rhs = (rb.M - td.M) * d.a + rb.h - td.C * d.v - td.G;
    sum_qs += (kKp * td.M).lu().solve(rhs).y();
    ++n;
  }
  ASSERT_EQ(n, 1001);
  const double mean_e = sum_e / n, mean_static = sum_static / n, mean_qs = sum_qs / n;
  ASSERT_GT(std::abs(mean_static), 1e-3);
  const double rel_static = std::abs(mean_e - mean_static) / std::abs(mean_static);
  const double rel_qs = std::abs(mean_e - mean_qs) / std::abs(mean_qs);
  EXPECT_LT(rel_static, 0.05) << "mean e_y " << mean_e << " m, static estimate " << mean_static;
  EXPECT_LT(rel_qs, 0.03) << "mean e_y " << mean_e << " m, quasi-static estimate " << mean_qs;
  RecordProperty("mean_e_y_m", sci(mean_e));
  RecordProperty("static_estimate_m", sci(mean_static));
  RecordProperty("quasi_static_estimate_m", sci(mean_qs));
  RecordProperty("rel_err_static", sci(rel_static));
  RecordProperty("rel_err_quasi_static", sci(rel_qs));
}

// ------------------------------------------------------------------------------------------------
// 3. Settling time of IDC. The loop is nearly linear, e_ddot + K_D e_dot + K_P e = forcing,
// so the start-up transient d = e - e_inf obeys the critically damped homogeneous equation. For
// a start from a (nearly) constant offset, d(t) = d(0) (1 + omega_n t) e^(-omega_n t); e_inf is
// dominated by the constant gravity offset (test 2 above), so |d(0)| ~ max |e_inf| and t_s solves
// (1 + s) e^-s = 0.02, s = omega_n t_s = 5.83 (MODEL.md: 5.8 / omega_n = 0.31 s). The forcing's
// oscillating part and the ratio |d(0)| / max|e_inf| != 1 shift it: 20 % tolerance (brief).
double critically_damped_settling(double fraction) {
  double lo = 1.0, hi = 50.0;  // (1 + s) e^-s decreases for s > 0
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((1 + mid) * std::exp(-mid) > fraction ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(Metrics, IdcSettlingTimeIsThatOfACriticallyDampedLoop) {
  const RigidBodyPlant plant(rigid_true());
  const InverseDynamicsController idc(controller_model(0.8));
  const HelixTrajectory traj(geom().h0());
  ClosedLoopSimulator sim;
  const TrackingOutcome o = run_tracking(sim, plant, idc, traj, SimulationOptions{}, 10.0);
  ASSERT_TRUE(o.ok()) << o.failure_kind() << ": " << o.failure_message();
  ASSERT_TRUE(o.metrics->t_s.has_value());
  const double t_s = *o.metrics->t_s;
  const double expected = critically_damped_settling(0.02) / kOmegaN;
  EXPECT_NEAR(t_s, expected, 0.2 * expected) << "t_s = " << t_s << " s";
  // The window's e_max, recomputed from the samples themselves.
  double e_max = 0;
  for (const Sample& s : o.run.samples)
    if (s.t >= t_s) e_max = std::max(e_max, s.e.cwiseAbs().maxCoeff());
  EXPECT_DOUBLE_EQ(o.metrics->e_max, e_max);
  RecordProperty("t_s_s", sci(t_s));
  RecordProperty("expected_t_s_s", sci(expected));
  RecordProperty("e_max_mm", sci(1e3 * e_max));
}

}  // namespace
}  // namespace pkmlab
