// PBRC's Lyapunov function evaluated on a closed-loop run (solvers/closed_loop.*): the
// derivation below bounds its derivative, the run must obey it sample by sample, and end in the
// ultimate bound.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/controllers/pbrc.hpp"
#include "core/machines/prc3/helix.hpp"
#include "core/plant.hpp"
#include "solvers/closed_loop.hpp"
#include "tests/solvers/closed_loop_fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using namespace testing;

// ------------------------------------------------------------------------------------------------
// PBRC's Lyapunov function on the run.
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

Lyapunov pbrc_lyapunov(const Sample& s, const Trajectory& traj, const Machine& plant_model,
                       const Vec3& theta0, const PbrcParams& p, Mat3* M_out = nullptr) {
  const TrajectoryPoint d = traj.sample(s.t);
  const Vec3 xdot = d.v - s.edot;
  const auto ks = plant_model.create_state();
  plant_model.kinematics(s.x, *ks);
  TaskSpaceDynamics td;
  plant_model.task_space_dynamics(*ks, xdot, td);
  const Vec3 r = s.edot + p.Lambda * s.e;
  Lyapunov out;
  out.V = 0.5 * r.dot(td.M * r) + p.Lambda * p.K * s.e.squaredNorm();
  out.W = p.K * s.edot.squaredNorm() + p.Lambda * p.K * p.Lambda * s.e.squaredNorm();
  const Vec3 v = d.v + p.Lambda * s.e, a = d.a + p.Lambda * s.edot;
  Regressor Yr;
  plant_model.regressor(*ks, xdot, a, v, Yr);
  EXPECT_EQ(Yr.cols(), 3);  // the 3-PRC's theta = [m_s, m_p, m_l] (Eq. 45)
  const Mat3 Y = Yr;
  const Vec3 xi = Y.transpose() * r;
  const Vec3 dtheta = (p.d / std::max(xi.norm(), p.eps)) * xi;
  out.robust = -r.dot(Y * (theta0 + dtheta - Vec3(plant_model.theta())));
  out.xi_norm = xi.norm();
  if (M_out != nullptr) *M_out = td.M;
  return out;
}

TEST(PbrcLyapunov, VDecreasesOutsideTheBoundaryLayerAndEndsInTheUltimateBound) {
  const MachinePtr plant_model = controller_model(1.0);
  const SimplifiedPlant plant(plant_model);
  const PbrcParams p;  // K = 150, Lambda = 200, d = 1.17, eps = 0.5
  const PassivityBasedRobustController pbrc(controller_model(0.85), p);
  const Vec3 theta0 = pbrc.theta0();
  const double theta_err = (theta0 - Vec3(plant_model->theta())).norm();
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
    L.push_back(pbrc_lyapunov(s, traj, *plant_model, theta0, p, &M));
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

}  // namespace
}  // namespace pkmlab
