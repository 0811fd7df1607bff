// The controllers' bandwidth rules (Controller::bandwidth_hz, the gain optimisation's bandwidth
// constraint) against closed forms: the roots of each loop's characteristic polynomial written
// out here, with the model's mass matrix computed on its own where the rule takes its maximum
// along the trajectory.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/control.hpp"
#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/controllers/pd_gravity.hpp"
#include "core/controllers/ridc.hpp"
#include "core/errors.hpp"
#include "core/machines/prc3/helix.hpp"
#include "tests/core/controller_fixtures.hpp"

namespace pkmlab {
namespace {

using namespace testing;

double bandwidth(const Controller& c, const Trajectory& traj, int samples) {
  const std::optional<double> hz = c.bandwidth_hz(BandwidthContext{&traj, 2.0, samples});
  EXPECT_TRUE(hz.has_value()) << c.name();
  return hz.value_or(NAN);
}

// max |s| over the roots of s^2 + d s + k = 0 (the quadratic formula).
double fastest_root(double k, double d) {
  const std::complex<double> disc = std::sqrt(std::complex<double>(d * d - 4.0 * k, 0.0));
  return std::max(std::abs(0.5 * (-d + disc)), std::abs(0.5 * (-d - disc)));
}

// The smallest eigenvalue of the controller model's M_x along Eq. 21 (n + 1 samples over 2 s).
std::vector<double> mass_eigenvalues_along(const Machine& model, const Trajectory& traj, int n) {
  std::vector<double> out;
  const auto s = model.create_state();
  for (int k = 0; k <= n; ++k) {
    const TrajectoryPoint pt = traj.sample(2.0 * k / n);
    model.kinematics(pt.p, *s);
    TaskSpaceDynamics d;
    model.task_space_dynamics(*s, pt.v, d);
    const Vec3 mu = Eigen::SelfAdjointEigenSolver<Mat3>(d.M).eigenvalues();
    out.insert(out.end(), {mu(0), mu(1), mu(2)});
  }
  return out;
}

// IDC: omega_n for zeta <= 1 (the paper's rule), the faster real pole above.
TEST(ControllerBandwidth, IdcBandwidthIsItsFastestPole) {
  const HelixTrajectory traj(geom().h0());
  const MachinePtr cm = controller_model(0.8);
  for (double zeta : {0.3, 0.7, 1.0, 2.0}) {
    IdcGains gains;
    gains.omega_n = 2 * kPi * 2.5;
    gains.zeta = zeta;
    const InverseDynamicsController c(cm, gains);
    const double expected = zeta <= 1 ? 2.5 : 2.5 * (zeta + std::sqrt(zeta * zeta - 1.0));
    EXPECT_NEAR(bandwidth(c, traj, 11), expected, 1e-12) << "zeta " << zeta;
  }
}

// PBRC without its robust term (d = 0): the poles are -Lambda and those of M^-1 (C + K); C is
// small along Eq. 21, so the bandwidth is max(Lambda, K / min_t lambda_min(M)) to within a few
// percent (M from the controller's model, computed here on its own).
TEST(ControllerBandwidth, PbrcBandwidthWithoutRobustTermIsLambdaOrKOverM) {
  const HelixTrajectory traj(geom().h0());
  const MachinePtr cm = controller_model(0.8);
  const std::vector<double> mu = mass_eigenvalues_along(*cm, traj, 100);
  const double m_min = *std::min_element(mu.begin(), mu.end());
  for (const auto& [K, L] :
       {std::pair{60.0, 10.0}, std::pair{300.0, 15.0}, std::pair{20.0, 30.0}}) {
    PbrcParams p;
    p.K = K;
    p.Lambda = L;
    p.d = 0.0;
    const PassivityBasedRobustController c(cm, p);
    const double expected = std::max(L, K / m_min) / (2 * kPi);
    EXPECT_NEAR(bandwidth(c, traj, 101) / expected, 1.0, 0.03) << "K " << K << ", Lambda " << L;
  }
  // The robust term in its boundary layer adds gain: the paper's d = 1.17, eps = 0.5 raise it.
  PbrcParams p;
  p.Lambda = 10.0;
  const double with_d = bandwidth(PassivityBasedRobustController(cm, p), traj, 51);
  p.d = 0.0;
  EXPECT_GT(with_d, bandwidth(PassivityBasedRobustController(cm, p), traj, 51));
}

// RIDC in its boundary layer: r = (rho_0 / eps) B^T Q E = g (q2 e + q3 e_dot) with the
// hand-solved Q of the PD loop and rho_0 = (alpha X_M + M_M Phi) / (1 - alpha) (Eq. 42 at
// E = 0), so the loop is e'' + (K_D + g q3) e' + (K_P + g q2) e = 0.
TEST(ControllerBandwidth, RidcBandwidthIsThePdLoopWithTheBoundaryLayersGain) {
  const HelixTrajectory traj(geom().h0());
  for (const int variant : {1, 2})
    for (const double eps : {0.2, 1.0, 5.0}) {
      RidcParams p;
      p.bounds = RidcBounds::paper(variant);
      p.eps = eps;
      const RobustInverseDynamicsController c(controller_model(0.8), p);
      const RidcBounds& b = p.bounds;
      const double rho0 = (b.alpha * b.X_M + b.M_M * b.Phi) / (1 - b.alpha);
      const double g = rho0 / eps;
      const Lyap2 q = lyap2(kKp, kKd, p.P_scale);
      const double expected = fastest_root(kKp + g * q.q2, kKd + g * q.q3) / (2 * kPi);
      EXPECT_NEAR(bandwidth(c, traj, 11), expected, 1e-12 * expected)
          << "RIDC(" << variant << "), eps " << eps;
      EXPECT_GT(expected, 3.0);  // the robust term always adds gain
    }
}

// PD + gravity: M e'' + K_d e' + K_p e = 0 decouples along the eigenvectors of M (symmetric), so
// the poles at each point are the roots of s^2 + (K_d / mu) s + K_p / mu for the eigenvalues mu
// of M; the bandwidth is their largest modulus along Eq. 21. An underdamped and an overdamped
// gain set (distinct roots, where an eigensolver is accurate).
TEST(ControllerBandwidth, PdGravityBandwidthFollowsTheModelsInertiaAlongTheTrajectory) {
  const HelixTrajectory traj(geom().h0());
  const MachinePtr cm = controller_model(1.2);
  const int n = 10;
  const std::vector<double> mu = mass_eigenvalues_along(*cm, traj, n);
  for (const auto& [kp, kd] : {std::pair{1000.0, 10.0}, std::pair{100.0, 500.0}}) {
    double expected = 0;
    for (double m : mu) expected = std::max(expected, fastest_root(kp / m, kd / m));
    expected /= 2 * kPi;
    const PdGravityController c(cm, PdGravityGains{kp, kd});
    EXPECT_NEAR(bandwidth(c, traj, n + 1), expected, 1e-9 * expected) << "kp " << kp;
  }
}

// Rules along a trajectory need one and at least two samples; a controller without a rule says
// so.
TEST(ControllerBandwidth, BadContextsAreRefusedAndControllersWithoutARuleSaySo) {
  const HelixTrajectory traj(geom().h0());
  const MachinePtr cm = controller_model(0.8);
  const PassivityBasedRobustController pbrc(cm);
  const PdGravityController pd(cm);
  for (const Controller* c : std::initializer_list<const Controller*>{&pbrc, &pd}) {
    expect_parameter_error(
        [&] {
          (void)c->bandwidth_hz(BandwidthContext{&traj, 2.0, 1});
        },
        "optimise_gains.bandwidth_samples");
    EXPECT_THROW((void)c->bandwidth_hz(BandwidthContext{nullptr, 2.0, 11}), Error) << c->name();
  }
  const InverseDynamicsController idc(cm);
  const RobustInverseDynamicsController ridc(cm);
  for (const Controller* c : std::initializer_list<const Controller*>{&idc, &ridc, &pbrc, &pd}) {
    EXPECT_NE(c->bandwidth_rule(), "none") << c->name();
    EXPECT_FALSE(c->bandwidth_rule().empty()) << c->name();
  }
  struct NoRule final : Controller {
    explicit NoRule(MachinePtr m) : Controller(std::move(m), "no_rule") {}
    JointVector joint_forces(const ControlInput&, ControllerData&) const override {
      return Vec3::Zero();
    }
    std::string name() const override { return "no_rule"; }
  };
  const NoRule none(cm);
  EXPECT_FALSE(none.bandwidth_hz(BandwidthContext{&traj, 2.0, 11}).has_value());
  EXPECT_EQ(none.bandwidth_rule(), "none");
}

}  // namespace
}  // namespace pkmlab
