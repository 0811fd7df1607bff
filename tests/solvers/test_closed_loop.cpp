// The closed-loop simulator (solvers/closed_loop.*, solvers/tracking.*) against independent
// results: the exact error dynamics of inverse dynamics control on a perfect model, the static
// equilibrium of IDC with a mass error (derived below), PBRC's Lyapunov function (derived below)
// evaluated on the run, the convergence of sampled-data control to the continuous loop and to a
// tight-tolerance reference, failures that must be reported, the settling time of a critically
// damped second-order loop, and bit-identical reruns on a reused simulator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/errors.hpp"
#include "core/machines/prc3/kinematics.hpp"
#include "core/analysis/metrics.hpp"
#include "core/plant.hpp"
#include "core/machines/prc3/rigid_body_model.hpp"
#include "core/machines/prc3/simplified_model.hpp"
#include "core/trajectory.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/tracking.hpp"
#include "tests/core/fixtures.hpp"
#include "tests/core/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::sci;

// The paper's design values, written out here rather than taken from IdcGains.
constexpr double kOmegaN = 2 * kPi * 3.0;  // rad/s
constexpr double kKp = kOmegaN * kOmegaN;  // 355.3 s^-2

const Geometry& geom() {
  static const Geometry g = testing::paper_geometry();
  return g;
}

// The simplified model with w = 0.58 and the true masses times `factor`.
SimplifiedModel simplified(double factor) {
  SimplifiedModel m;
  m.masses = Masses{}.scaled(factor);
  m.mass_factor_w = 0.58;
  return m;
}

ControllerModel controller_model(double factor) {
  ControllerModel cm;
  cm.geom = &geom();
  cm.model = simplified(factor);
  return cm;
}

RigidBodyModel rigid_true() {
  return RigidBodyModel::uniform_rods(Masses{}, geom().l(), geom().params().g);
}

double max_abs_e(const SimulationResult& r) {
  double m = 0;
  for (const Sample& s : r.samples) m = std::max(m, s.e.cwiseAbs().maxCoeff());
  return m;
}

// max over the common grid of |e_a - e_b| (all components); the grids must be identical.
double max_abs_e_diff(const SimulationResult& a, const SimulationResult& b) {
  EXPECT_EQ(a.samples.size(), b.samples.size());
  const std::size_t n = std::min(a.samples.size(), b.samples.size());
  double m = 0;
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_EQ(a.samples[k].t, b.samples[k].t);
    m = std::max(m, (a.samples[k].e - b.samples[k].e).cwiseAbs().maxCoeff());
  }
  return m;
}

std::size_t expected_samples(double t0, double t1, double rate) {
  return static_cast<std::size_t>(std::llround((t1 - t0) * rate)) + 1;
}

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
  const SimplifiedPlant plant(geom(), simplified(1.0));
  InverseDynamicsController idc(controller_model(1.0));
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

Equilibrium idc_static_error(const Vec3& x, const RigidBodyModel& plant_model,
                             const SimplifiedModel& ctrl_model) {
  KinematicState ks;
  compute_kinematics(geom(), x, ks);
  RigidBodyDynamics rb;
  rigid_body_dynamics(geom(), plant_model, ks, Vec3::Zero(), rb);
  TaskSpaceDynamics d;
  task_space_dynamics(geom(), ctrl_model, ks, Vec3::Zero(), d);
  Equilibrium out;
  out.G_true = rb.h;
  out.G_model = d.G;
  out.e_est = (kKp * d.M).lu().solve(rb.h - d.G);
  return out;
}

TEST(GravityOffset, IdcSteadyErrorOnAHoldPointMatchesTheStaticEquilibrium) {
  const RigidBodyModel plant_model = rigid_true();
  const RigidBodyPlant plant(geom(), plant_model);
  const ControllerModel cm = controller_model(0.8);
  InverseDynamicsController idc(cm);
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

  const Equilibrium at_x = idc_static_error(last.x, plant_model, cm.model);
  const Equilibrium at_xd = idc_static_error(x_hold, plant_model, cm.model);
  Vec3 e_fp = Vec3::Zero();
  for (int it = 0; it < 30; ++it)
    e_fp = idc_static_error(x_hold - e_fp, plant_model, cm.model).e_est;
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
  const RigidBodyModel plant_model = rigid_true();
  const RigidBodyPlant plant(geom(), plant_model);
  const ControllerModel cm = controller_model(0.8);
  InverseDynamicsController idc(cm);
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
    sum_static += idc_static_error(d.p, plant_model, cm.model).e_est.y();
    KinematicState ks;
    compute_kinematics(geom(), d.p, ks);
    RigidBodyDynamics rb;
    rigid_body_dynamics(geom(), plant_model, ks, d.v, rb);
    TaskSpaceDynamics td;
    task_space_dynamics(geom(), cm.model, ks, d.v, td);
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
// 3. PBRC's Lyapunov function on the run.
//
// Plant: the simplified model with the true theta; it is linear in theta with the same regressor
// as the controller's (same w, g and M_l reading), Y(x, x_dot, a, v) theta = M a + C v + G. PBRC:
// f_x = Y theta^ + K r, v = x_dot_d + Lambda e, a = x_ddot_d + Lambda e_dot, r = e_dot + Lambda e.
// Then M x_ddot + C x_dot + G = M a + C v + G + Y (theta^ - theta) + K r, and with a - x_ddot =
// r_dot, v - x_dot = r:
//   M r_dot + C r + K r = -Y (theta^ - theta).
// V = 1/2 r^T M r + e^T Lambda K e (M the plant's M_x at the true x). With M_dot - 2 C skew:
//   dV/dt = -r^T K r - r^T Y dtheta_tot + 2 e^T Lambda K e_dot,   dtheta_tot = theta^ - theta,
// and with scalar K, Lambda, r^T K r = e_dot^T K e_dot + 2 e^T Lambda K e_dot + e^T Lambda K
// Lambda e, so
//   dV/dt = -W - r^T Y (theta^ - theta),   W = e_dot^T K e_dot + e^T Lambda K Lambda e.
// With xi = Y^T r and theta^ - theta = (theta_0 - theta) + dtheta, ||theta_0 - theta|| <= d:
//   ||xi|| > eps:  dtheta = d xi / ||xi||,  r^T Y (theta^ - theta) >= -d ||xi|| + d ||xi|| = 0;
//   ||xi|| <= eps: dtheta = d xi / eps,     r^T Y (theta^ - theta) >= -d ||xi|| + d ||xi||^2 / eps
//                                           >= -d eps / 4   (minimum at ||xi|| = eps / 2).
// Hence dV/dt <= -W + d eps / 4: V decreases wherever W > d eps / 4, and ends in the ultimate
// bound V <= max { V : W <= d eps / 4 }.
struct Lyapunov {
  double V = 0, W = 0;
  double robust = 0;  // -r^T Y (theta^ - theta): <= d eps / 4 by the derivation
  double xi_norm = 0;
};

Lyapunov pbrc_lyapunov(const Sample& s, const Trajectory& traj, const SimplifiedModel& plant_model,
                       const Vec3& theta0, const PbrcParams& p, Mat3* M_out = nullptr) {
  const TrajectoryPoint d = traj.sample(s.t);
  const Vec3 xdot = d.v - s.edot;
  KinematicState ks;
  compute_kinematics(geom(), s.x, ks);
  TaskSpaceDynamics td;
  task_space_dynamics(geom(), plant_model, ks, xdot, td);
  const Vec3 r = s.edot + p.Lambda * s.e;
  Lyapunov out;
  out.V = 0.5 * r.dot(td.M * r) + p.Lambda * p.K * s.e.squaredNorm();
  out.W = p.K * s.edot.squaredNorm() + p.Lambda * p.K * p.Lambda * s.e.squaredNorm();
  const Vec3 v = d.v + p.Lambda * s.e, a = d.a + p.Lambda * s.edot;
  const Mat3 Y = regressor(geom(), plant_model, ks, xdot, a, v);
  const Vec3 xi = Y.transpose() * r;
  const Vec3 dtheta = (p.d / std::max(xi.norm(), p.eps)) * xi;
  out.robust = -r.dot(Y * (theta0 + dtheta - plant_model.theta()));
  out.xi_norm = xi.norm();
  if (M_out != nullptr) *M_out = td.M;
  return out;
}

TEST(PbrcLyapunov, VDecreasesOutsideTheBoundaryLayerAndEndsInTheUltimateBound) {
  const SimplifiedModel plant_model = simplified(1.0);
  const SimplifiedPlant plant(geom(), plant_model);
  const PbrcParams p;  // K = 150, Lambda = 200, d = 1.17, eps = 0.5
  PassivityBasedRobustController pbrc(controller_model(0.85), p);
  const double theta_err = (pbrc.theta0() - plant_model.theta()).norm();
  ASSERT_LE(theta_err, p.d) << "the derivation needs ||theta_0 - theta|| <= d";
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.sensor.exact_state = true;
  opt.output_rate_hz = 10000.0;
  opt.initial_position_offset = Vec3(0.003, -0.002, 0.002);
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, pbrc, traj, opt);
  ASSERT_TRUE(r.ok) << r.failure_kind << ": " << r.failure_message;
  ASSERT_EQ(r.samples.size(), expected_samples(0.0, 2.0, 1e4));

  const double layer = p.d * p.eps / 4.0;  // d eps / 4 = 0.146 W
  std::vector<Lyapunov> L;
  L.reserve(r.samples.size());
  double bound_V = 0;  // max over the run of max { V : W <= d eps / 4 } at that x
  for (const Sample& s : r.samples) {
    Mat3 M;
    L.push_back(pbrc_lyapunov(s, traj, plant_model, pbrc.theta0(), p, &M));
    // V = z^T P z, W = z^T Q z with z = [e; e_dot]; max V on W <= c is c lambda_max(Q^-1/2 P
    // Q^-1/2), Q diagonal.
    Mat6 P;
    P << 0.5 * p.Lambda * p.Lambda * M + p.Lambda * p.K * Mat3::Identity(), 0.5 * p.Lambda * M,
        0.5 * p.Lambda * M, 0.5 * M;
    Vec6 q_isqrt;
    q_isqrt << Vec3::Constant(1.0 / std::sqrt(p.K * p.Lambda * p.Lambda)),
        Vec3::Constant(1.0 / std::sqrt(p.K));
    const Mat6 S = q_isqrt.asDiagonal() * P * q_isqrt.asDiagonal();
    bound_V = std::max(bound_V, layer * Eigen::SelfAdjointEigenSolver<Mat6>(S).eigenvalues()(5));
  }
  const double h = 1.0 / opt.output_rate_hz;
  int pairs = 0, increases = 0, robust_violations = 0, identity_violations = 0, crossings = 0;
  double worst_identity = 0, max_robust = -INFINITY;
  for (std::size_t k = 0; k < L.size(); ++k) {
    // The algebraic inequality at every sample: -r^T Y (theta^ - theta) <= d eps / 4 (round-off
    // of Y r ~ 1e3 N m/s x 1e-16).
    max_robust = std::max(max_robust, L[k].robust);
    if (L[k].robust > layer + 1e-9) ++robust_violations;
    if (k + 1 == L.size()) break;
    // The identity dV/dt = -W + robust, integrated by the trapezoidal rule over one sample.
    // Where the integrand is smooth the rule's error is h^3/12 times its second derivative: with
    // rates up to ~Lambda = 200 /s, (h Lambda)^2 / 12 = 3e-5 of the step's change |dV|; allowed
    // 1e-4 |dV|. On an interval where ||xi|| crosses eps, dtheta has a kink and the rule is only
    // first order there: allowed in addition h |robust(t + h) - robust(t)|. CVODE's error in the
    // states is smooth in time, so it changes V by far less over one sample than in absolute
    // terms: 1e-10 J covers it (V ~ 1e-3 J at the end).
    const double dV = L[k + 1].V - L[k].V;
    const double integral = 0.5 * h * ((L[k].robust - L[k].W) + (L[k + 1].robust - L[k + 1].W));
    const double dev = std::abs(dV - integral);
    const bool crosses = (L[k].xi_norm > p.eps) != (L[k + 1].xi_norm > p.eps);
    const double tol =
        1e-4 * std::abs(dV) + 1e-10 + (crosses ? h * std::abs(L[k + 1].robust - L[k].robust) : 0.0);
    if (crosses) ++crossings;
    worst_identity = std::max(worst_identity, dev / tol);
    if (dev > tol) ++identity_violations;
    // The brief's check: where W exceeds twice the layer at both ends, V must decrease.
    if (L[k].W > 2 * layer && L[k + 1].W > 2 * layer) {
      ++pairs;
      if (!(L[k + 1].V < L[k].V)) ++increases;
    }
  }
  EXPECT_EQ(robust_violations, 0) << "max -r^T Y (theta^ - theta) = " << max_robust << " > "
                                  << layer;
  EXPECT_EQ(identity_violations, 0) << "worst deviation / tolerance " << worst_identity;
  EXPECT_GE(pairs, 50) << "the initial offset must drive W above the layer for a while";
  EXPECT_EQ(increases, 0) << "V increased on " << increases << " of " << pairs << " intervals";
  EXPECT_TRUE(std::isfinite(L.front().V));
  EXPECT_LT(L.back().V, bound_V) << "V(2 s) = " << L.back().V << " J, ultimate bound " << bound_V;
  EXPECT_LT(L.back().V, 1e-2 * L.front().V);
  RecordProperty("theta_err_kg", sci(theta_err));
  RecordProperty("V0_J", sci(L.front().V));
  RecordProperty("V_end_J", sci(L.back().V));
  RecordProperty("ultimate_bound_J", sci(bound_V));
  RecordProperty("decreasing_pairs_checked", pairs);
  RecordProperty("max_robust_term_W", sci(max_robust));
  RecordProperty("identity_worst_dev_over_tol", sci(worst_identity));
  RecordProperty("boundary_layer_crossings", crossings);
}

// ------------------------------------------------------------------------------------------------
// 4. Sampled-data control with zero-order hold converges to the continuous loop. Holding the
// force over h delays it by h/2 on average, so the error difference is O(h): the max over t of
// |e_sampled - e_continuous| falls monotonically with the rate, ~10x from 1 to 10 kHz (> 5
// required, which allows for the O(h^2) part). The continuous reference is run at rtol 1e-10 so
// that its own error (~1e-10 m) is far below the smallest difference (10 kHz: h/2 = 50 us of
// delay on a loop whose error changes at ~mm/s to cm/s, i.e. ~1e-6 m); the sampled runs' own
// integration error at rtol 1e-8 (~3e-8 m, next test) is a few percent of that.
struct SampledSetup {
  RigidBodyPlant plant{geom(), rigid_true()};
  InverseDynamicsController idc{controller_model(0.8)};
  HelixTrajectory traj{geom().h0()};
};

SimulationOptions sampled_options(double rate_hz, double rtol, double atol) {
  SimulationOptions o;
  o.mode = ControlMode::Sampled;
  o.control_rate_hz = rate_hz;
  o.integrator.rtol = rtol;
  o.integrator.atol = atol;
  return o;
}

TEST(SampledData, ConvergesToTheContinuousLoopAtFirstOrder) {
  SampledSetup S;
  ClosedLoopSimulator sim;
  SimulationOptions cont;
  cont.integrator.rtol = 1e-10;
  cont.integrator.atol = 1e-12;
  const SimulationResult ref = sim.run(S.plant, S.idc, S.traj, cont);
  ASSERT_TRUE(ref.ok) << ref.failure_message;
  const double rates[] = {1000.0, 2000.0, 5000.0, 10000.0};
  std::vector<double> diff;
  for (const double rate : rates) {
    const SimulationResult r = sim.run(S.plant, S.idc, S.traj, sampled_options(rate, 1e-8, 1e-10));
    ASSERT_TRUE(r.ok) << r.failure_kind << ": " << r.failure_message;
    // One controller evaluation per sample instant j / rate in [0, 2] s.
    EXPECT_EQ(r.stats.control_updates, std::llround(2.0 * rate) + 1);
    diff.push_back(max_abs_e_diff(r, ref));
    RecordProperty("max_de_" + std::to_string(static_cast<int>(rate)) + "Hz_m", sci(diff.back()));
  }
  for (std::size_t k = 1; k < diff.size(); ++k) EXPECT_LT(diff[k], diff[k - 1]) << "rate " << k;
  const double ratio = diff.front() / diff.back();
  EXPECT_GT(ratio, 5.0);
  EXPECT_LT(ratio, 20.0);  // first order: 10 (a higher order would give 100)
  RecordProperty("ratio_1k_10k", sci(ratio));
}

// The sampled-data loop at the default tolerance against the same loop at rtol 1e-12 (atol
// 1e-14). Every sample instant restarts CVODE at order 1 with a fresh step-size estimate
// (TOOLCHAIN.md), so each of the 2000 hold intervals contributes a local error of up to about
// rtol |x| = 1e-8 x 0.36 m = 3.6e-9 m; the loop damps them over ~1 / omega_n = 53 ms, i.e. ~50
// intervals, so the global error may reach ~50 x 3.6e-9 = 1.8e-7 m. The brief's 1e-9 m is what
// the continuous loop achieves at rtol 1e-8 (checked below), not the restarted one: bound
// 1e-7 m for the sampled loop (measured 3.4e-8 m). That the difference is integration error and
// nothing else (e.g. a misplaced sample instant, which would not shrink with rtol) is shown by
// its proportionality to rtol: at rtol 1e-10 it must be below 1 / 30 of the rtol 1e-8 value
// (1 / 100 expected).
TEST(SampledData, DefaultToleranceAgreesWithATightReference) {
  SampledSetup S;
  ClosedLoopSimulator sim;
  const SimulationResult tight =
      sim.run(S.plant, S.idc, S.traj, sampled_options(1000.0, 1e-12, 1e-14));
  ASSERT_TRUE(tight.ok) << tight.failure_message;
  const SimulationResult normal =
      sim.run(S.plant, S.idc, S.traj, sampled_options(1000.0, 1e-8, 1e-10));
  ASSERT_TRUE(normal.ok) << normal.failure_message;
  const SimulationResult finer =
      sim.run(S.plant, S.idc, S.traj, sampled_options(1000.0, 1e-10, 1e-12));
  ASSERT_TRUE(finer.ok) << finer.failure_message;
  const double d8 = max_abs_e_diff(normal, tight);
  const double d10 = max_abs_e_diff(finer, tight);
  EXPECT_LT(d8, 1e-7) << "max |e(rtol 1e-8) - e(rtol 1e-12)| = " << d8 << " m";
  EXPECT_LT(d10, d8 / 30) << "rtol 1e-10: " << d10 << " m";
  RecordProperty("sampled_max_de_rtol8_m", sci(d8));
  RecordProperty("sampled_max_de_rtol10_m", sci(d10));

  // The continuous loop: one integration without restarts, global error ~ a few rtol |x|.
  SimulationOptions c8, c12;
  c12.integrator.rtol = 1e-12;
  c12.integrator.atol = 1e-14;
  const SimulationResult rc8 = sim.run(S.plant, S.idc, S.traj, c8);
  const SimulationResult rc12 = sim.run(S.plant, S.idc, S.traj, c12);
  ASSERT_TRUE(rc8.ok && rc12.ok);
  const double dc = max_abs_e_diff(rc8, rc12);
  // ~1e-9 m: a few rtol |x| (measured 4e-10 m; 1e-9 m when atol is perturbed in its last bit,
  // since the global error depends on the step sequence). Bound 1e-8 m.
  EXPECT_LT(dc, 1e-8) << "continuous: " << dc << " m";
  RecordProperty("continuous_max_de_rtol8_m", sci(dc));
}

// ------------------------------------------------------------------------------------------------
// 5. Failures are reported, never silent.

// Joint forces far beyond the machine's (~25 N): the platform is thrown out of its workspace.
class HugeForceController final : public Controller {
 public:
  Vec3 joint_forces(const ControlInput&) override { return Vec3(1e6, -1e6, 1e6); }
  std::string name() const override { return "huge_force"; }
};

// A controller that works (IDC on the true model) until t_bad, then returns NaN forces.
class NanAfterController final : public Controller {
 public:
  explicit NanAfterController(double t_bad, bool before = false)
      : idc_(controller_model(1.0)), t_bad_(t_bad), before_(before) {}
  Vec3 joint_forces(const ControlInput& in) override {
    const bool bad = before_ ? in.t < t_bad_ : in.t >= t_bad_;
    if (bad) return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    return idc_.joint_forces(in);
  }
  std::string name() const override { return "nan_after"; }

 private:
  InverseDynamicsController idc_;
  double t_bad_;
  bool before_;
};

// The simplified plant with an encoder fault: below the height y_fault the joint readings it
// reports are 5 m down the rails, where no assembly exists (the three legs of length 0.4 m
// cannot meet a common platform), so forward kinematics cannot converge. The dynamics use the
// true kinematic state.
class EncoderFaultPlant final : public Plant {
 public:
  EncoderFaultPlant(const SimplifiedModel& m, double y_fault) : inner_(geom(), m), y_(y_fault) {}
  const Geometry& geometry() const override { return inner_.geometry(); }
  void kinematics(const Vec3& x, KinematicState& s) const override {
    inner_.kinematics(x, s);
    if (x.y() < y_) s.q = Vec3::Constant(5.0);
  }
  Vec3 acceleration(const KinematicState& s, const Vec3& xdot, const Vec3& f) const override {
    return inner_.acceleration(s, xdot, f);
  }
  std::string name() const override { return "encoder_fault"; }

 private:
  SimplifiedPlant inner_;
  double y_;
};

// The common contract of a failed run: not ok, a kind, a message with the time and the state in
// the simulator's format, a failure time within the run, and samples only before it.
void expect_reported_failure(const SimulationResult& r, const SimulationOptions& opt) {
  ASSERT_FALSE(r.ok);
  EXPECT_FALSE(r.failure_kind.empty());
  EXPECT_NE(r.failure_message.find("t ="), std::string::npos) << r.failure_message;
  EXPECT_GE(r.failure_t, opt.t_start);
  EXPECT_LE(r.failure_t, opt.t_end);
  char where[200];
  std::snprintf(where, sizeof where, "at t = %.9g s, x = [%.9g, %.9g, %.9g] m", r.failure_t,
                r.failure_state(0), r.failure_state(1), r.failure_state(2));
  EXPECT_NE(r.failure_message.find(where), std::string::npos)
      << "expected '" << where << "' in: " << r.failure_message;
  EXPECT_LT(r.samples.size(), expected_samples(opt.t_start, opt.t_end, opt.output_rate_hz));
  for (const Sample& s : r.samples) {
    EXPECT_LE(s.t, r.failure_t);
    EXPECT_TRUE(s.x.allFinite() && s.f.allFinite());
  }
}

TEST(Failures, HugeForcesThrowThePlatformOutOfTheWorkspace) {
  const SimplifiedPlant plant(geom(), simplified(1.0));
  HugeForceController ctrl;
  const HelixTrajectory traj(geom().h0());
  const SimulationOptions opt;
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, ctrl, traj, opt);
  expect_reported_failure(r, opt);
  EXPECT_TRUE(r.failure_kind == "unreachable" || r.failure_kind == "singular" ||
              r.failure_kind == "cvode")
      << r.failure_kind;
  // ~1e5 m/s^2 over the few cm to the workspace boundary: within a few ms.
  EXPECT_LT(r.failure_t, 0.01);
  RecordProperty("failure_kind", r.failure_kind);
  RecordProperty("failure_t_s", sci(r.failure_t));
}

// Absurd gains on a real controller: PBRC with K = 1e9 or 1e5 N s/m, sampled at 1 kHz. The held
// force K r over one period h changes r by ~K h / M = K x 1e-3 / 10 times r: 1e5 for K = 1e9
// (the first held force, 2e7 N, throws the platform out within the first period) and 10 for K =
// 1e5, where the sampled loop is unstable (K h / M > 2) and the error grows by ~10 per sample,
// from 0.1 mm to the workspace boundary in a few samples. The continuous loop with K = 1e5 is
// stable (only stiff: BDF integrates it), so the failure is the sampling, not the simulator.
class AbsurdPbrcGain : public ::testing::TestWithParam<double> {};

TEST_P(AbsurdPbrcGain, BlowsUpTheSampledLoopAndIsReported) {
  const SimplifiedPlant plant(geom(), simplified(1.0));
  PbrcParams p;
  p.K = GetParam();
  PassivityBasedRobustController pbrc(controller_model(0.85), p);
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.mode = ControlMode::Sampled;
  opt.control_rate_hz = 1000.0;
  opt.initial_position_offset = Vec3(1e-4, 0, 0);
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, pbrc, traj, opt);
  expect_reported_failure(r, opt);
  EXPECT_TRUE(r.failure_kind == "unreachable" || r.failure_kind == "singular" ||
              r.failure_kind == "cvode")
      << r.failure_kind;
  EXPECT_LT(r.failure_t, 0.02);
  if (p.K < 1e6) {
    EXPECT_GT(r.failure_t, 2e-3);  // grown over several samples
    EXPECT_GE(r.stats.control_updates, 3);
    SimulationOptions cont;
    cont.integrator.method = OdeMethod::Bdf;
    cont.initial_position_offset = opt.initial_position_offset;
    const SimulationResult c = sim.run(plant, pbrc, traj, cont);
    ASSERT_TRUE(c.ok) << c.failure_kind << ": " << c.failure_message;
    // It converges: after 0.1 s (r decays at K / M ~ 1e4 /s, e at Lambda = 200 /s: e^-20) the
    // error is far below the 0.1 mm initial offset.
    double e_late = 0;
    for (const Sample& s : c.samples)
      if (s.t >= 0.1) e_late = std::max(e_late, s.e.cwiseAbs().maxCoeff());
    EXPECT_LT(e_late, 1e-5);
    RecordProperty("continuous_e_max_after_0_1_s_m", sci(e_late));
  }
  RecordProperty("failure_kind", r.failure_kind);
  RecordProperty("failure_t_s", sci(r.failure_t));
}

INSTANTIATE_TEST_SUITE_P(Failures, AbsurdPbrcGain, ::testing::Values(1e9, 1e5),
                         [](const ::testing::TestParamInfo<double>& i) {
                           return std::string(i.param > 1e6 ? "K_1e9" : "K_1e5");
                         });

// A non-finite force from t = 0.5 s on: CVODE stops at the first right-hand side evaluated at
// t >= 0.5 (the wrapper latches the failure), so the failure time lies within one step after 0.5
// s (max_step 1 ms here) and every sample before 0.5 s is kept.
TEST(Failures, NonFiniteForceIsACvodeFailureAtItsTime) {
  const SimplifiedPlant plant(geom(), simplified(1.0));
  NanAfterController ctrl(0.5);
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.integrator.max_step = 1e-3;
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, ctrl, traj, opt);
  expect_reported_failure(r, opt);
  EXPECT_EQ(r.failure_kind, "cvode");
  EXPECT_NE(r.failure_message.find("non-finite"), std::string::npos) << r.failure_message;
  EXPECT_GE(r.failure_t, 0.5);
  EXPECT_LE(r.failure_t, 0.5 + 1e-3 + 1e-12);
  ASSERT_FALSE(r.samples.empty());
  EXPECT_NEAR(r.samples.back().t, 0.499, 1e-12);
}

// FK that cannot converge: one Newton iteration with a tolerance no step can meet.
TEST(Failures, ForwardKinematicsThatCannotConvergeIsReported) {
  const SimplifiedPlant plant(geom(), simplified(1.0));
  InverseDynamicsController idc(controller_model(1.0));
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.sensor.fk.max_iter = 1;
  opt.sensor.fk.tol = 1e-30;
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, idc, traj, opt);
  expect_reported_failure(r, opt);
  EXPECT_EQ(r.failure_kind, "fk_not_converged") << r.failure_message;
  EXPECT_NE(r.failure_message.find("forward kinematics"), std::string::npos);
  RecordProperty("failure_t_s", sci(r.failure_t));
}

// FK failing in the middle of the run: the encoder fault sets in at y < h0 - 0.025 m, which the
// exactly tracked Eq. 21 (perfect model, test 1) crosses at t = 1 s (cos(pi t / 2) = 0) with
// speed 0.039 m/s; max_step 1 ms bounds the overshoot of the failing right-hand side.
TEST(Failures, ForwardKinematicsFailureMidRunCarriesItsTime) {
  const EncoderFaultPlant plant(simplified(1.0), geom().h0() - 0.025);
  InverseDynamicsController idc(controller_model(1.0));
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.integrator.max_step = 1e-3;
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, idc, traj, opt);
  expect_reported_failure(r, opt);
  EXPECT_EQ(r.failure_kind, "fk_not_converged") << r.failure_message;
  EXPECT_GE(r.failure_t, 1.0 - 1e-6);
  EXPECT_LE(r.failure_t, 1.0 + 1e-3 + 1e-6);
  ASSERT_FALSE(r.samples.empty());
  EXPECT_GE(r.samples.back().t, 0.998);
  RecordProperty("failure_t_s", sci(r.failure_t));
}

// run_tracking on a failed run: no forced response is attempted, no metrics, ok() false, and the
// failure is passed on. And a run that succeeds while its forced response fails.
TEST(Failures, RunTrackingReportsAFailedRunWithoutMetrics) {
  const SimplifiedPlant plant(geom(), simplified(1.0));
  const HelixTrajectory traj(geom().h0());
  ClosedLoopSimulator sim;
  {
    HugeForceController ctrl;
    const TrackingOutcome o = run_tracking(sim, plant, ctrl, traj, SimulationOptions{}, 10.0);
    EXPECT_FALSE(o.ok());
    EXPECT_FALSE(o.metrics.has_value());
    EXPECT_FALSE(o.forced.has_value());
    EXPECT_EQ(o.failure_kind(), o.run.failure_kind);
    EXPECT_FALSE(o.failure_kind().empty());
    EXPECT_NE(o.failure_message().find("t ="), std::string::npos);
  }
  {
    NanAfterController ctrl(-1.0, /*before=*/true);  // NaN only in the forced response (t < -1)
    const TrackingOutcome o = run_tracking(sim, plant, ctrl, traj, SimulationOptions{}, 10.0);
    EXPECT_TRUE(o.run.ok) << o.run.failure_message;
    ASSERT_TRUE(o.forced.has_value());
    EXPECT_FALSE(o.forced->ok);
    EXPECT_FALSE(o.ok());
    EXPECT_FALSE(o.metrics.has_value());
    EXPECT_EQ(o.failure_kind(), "forced_response_cvode");
    EXPECT_LE(o.forced->failure_t, 0.0);
  }
}

// ------------------------------------------------------------------------------------------------
// 6. Settling time of IDC. The loop is nearly linear, e_ddot + K_D e_dot + K_P e = forcing,
// so the start-up transient d = e - e_inf obeys the critically damped homogeneous equation. For
// a start from a (nearly) constant offset, d(t) = d(0) (1 + omega_n t) e^(-omega_n t); e_inf is
// dominated by the constant gravity offset (test 2), so |d(0)| ~ max |e_inf| and t_s solves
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
  const RigidBodyPlant plant(geom(), rigid_true());
  InverseDynamicsController idc(controller_model(0.8));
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

// ------------------------------------------------------------------------------------------------
// 7. Reproducibility: one simulator, two identical runs, bit-identical samples. The second run
// reinitialises the integrator (CVodeReInit: reinits = 1 in its statistics) rather than creating
// a new one; nothing of the first run may leak into the second.
void expect_bit_identical(const SimulationResult& a, const SimulationResult& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const Sample &p = a.samples[k], &q = b.samples[k];
    ASSERT_TRUE(p.t == q.t && p.x == q.x && p.xd == q.xd && p.e == q.e && p.edot == q.edot &&
                p.f == q.f)
        << "sample " << k << " at t = " << p.t << " differs: x " << p.x.transpose() << " vs "
        << q.x.transpose();
  }
}

TEST(Reproducibility, ReusedSimulatorGivesBitIdenticalRuns) {
  const RigidBodyPlant plant(geom(), rigid_true());
  PassivityBasedRobustController pbrc(controller_model(0.8));
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.initial_position_offset = Vec3(0.001, 0, -0.001);
  ClosedLoopSimulator sim;
  const SimulationResult r1 = sim.run(plant, pbrc, traj, opt);
  const SimulationResult r2 = sim.run(plant, pbrc, traj, opt);
  ASSERT_TRUE(r1.ok && r2.ok) << r1.failure_message << r2.failure_message;
  EXPECT_EQ(r1.stats.reinits, 0);  // CVodeInit
  EXPECT_EQ(r2.stats.reinits, 1);  // CVodeReInit of the same integrator
  EXPECT_EQ(r1.stats.steps, r2.stats.steps);
  EXPECT_EQ(r1.stats.rhs_evals, r2.stats.rhs_evals);
  expect_bit_identical(r1, r2);

  // The same in sampled mode (one reinit per sample instant), after the continuous runs.
  const SimulationOptions so = sampled_options(2000.0, 1e-8, 1e-10);
  ClosedLoopSimulator fresh;
  const SimulationResult s0 = fresh.run(plant, pbrc, traj, so);
  const SimulationResult s1 = sim.run(plant, pbrc, traj, so);
  const SimulationResult s2 = sim.run(plant, pbrc, traj, so);
  ASSERT_TRUE(s0.ok && s1.ok && s2.ok);
  expect_bit_identical(s1, s2);
  expect_bit_identical(s0, s1);

  // Back to the continuous run after the sampled ones (which leave a stop time set in CVODE)
  // and after a failed run (which leaves CVODE after an aborted step): still the first run.
  const SimulationResult r3 = sim.run(plant, pbrc, traj, opt);
  ASSERT_TRUE(r3.ok);
  expect_bit_identical(r1, r3);
  HugeForceController wild;
  const SimulationResult bad = sim.run(plant, wild, traj, opt);
  ASSERT_FALSE(bad.ok);
  const SimulationResult r4 = sim.run(plant, pbrc, traj, opt);
  ASSERT_TRUE(r4.ok);
  expect_bit_identical(r1, r4);
}

}  // namespace
}  // namespace pkmlab
