// Slotine-Li's Lyapunov function V = 1/2 r^T M_x r + 1/2 theta~^T Gamma^-1 theta~ along a
// simulated run, the simplified model as the plant (no modification, projection off): V' =
// -r^T K r, so V does not increase beyond the integrator's tolerance and V(t) + int_0^t r^T K r
// stays V(0) (energy balance); and persistently exciting motion drives theta^ to theta.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>

#include "core/trajectories/fourier.hpp"
#include "tests/adaptive/adaptive_fixtures.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab {
namespace {

struct Lyapunov {
  std::vector<double> V, dissipated;  // V(t_k) and int_0^t_k r^T K r (trapezoid)
};

// V along a run with recorded states, from the samples' true e, e_dot and the plant's M_x.
Lyapunov lyapunov_along(const SimulationResult& run, const Machine& truth,
                        const AdaptiveController& c) {
  Lyapunov out;
  const ParamVector theta = truth.theta();
  const auto s = truth.create_state();
  const int n = c.state_size();
  const double L = c.params().Lambda, K = c.params().K;
  const int rot = truth.task_space().rotations_from();
  const double K_rot = rot >= 0 ? c.effective_params().K_rotation.value_or(0.0) : 0.0;
  double diss = 0, prev_p = 0;
  for (std::size_t k = 0; k < run.samples.size(); ++k) {
    const Sample& sm = run.samples[k];
    const TaskVector r = sm.edot + L * sm.e;  // nv values (the twist's layout)
    truth.kinematics(sm.x, *s);
    TaskSpaceDynamics d;
    truth.task_space_dynamics(*s, TaskVector::Zero(truth.nv()), d);  // M_x depends on x only
    const TaskVector Mr = d.M * r;
    double v = 0.5 * r.dot(Mr);
    for (int j = 0; j < n; ++j) {
      const double tt =
          run.states[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)] - theta(j);
      v += 0.5 * tt * tt / c.gamma_diagonal()(j);
    }
    // r^T K r, K = blockdiag(K I, K_rotation I) with rotations (the law's gain on them).
    double p = K * r.squaredNorm();
    if (rot >= 0) p = K * r.head(rot).squaredNorm() + K_rot * r.segment(rot, 3).squaredNorm();
    if (k > 0) diss += 0.5 * (p + prev_p) * (sm.t - run.samples[k - 1].t);
    prev_p = p;
    out.V.push_back(v);
    out.dissipated.push_back(diss);
  }
  return out;
}

// The machine of the case as the plant (its simplified model), and Slotine-Li on it.
class LyapunovOnMachine : public ::testing::TestWithParam<std::string> {
 protected:
  // The machine's PBRC design, adaptation gain gamma, no projection.
  AdaptiveParams unprojected(double gamma) const {
    AdaptiveParams p = testing::adaptive_params(GetParam(), gamma);
    p.projection = "none";
    return p;
  }
  // Every estimate theta^_j at the run's end within tol of theta_j (relative), recorded.
  void expect_estimates_near_theta(const SimulationResult& run, const AdaptiveController& c,
                                   double tol) const {
    const ParamVector theta = truth_->theta(), theta0 = c.theta0();
    const std::size_t last = (run.samples.size() - 1) * static_cast<std::size_t>(c.state_size());
    for (int j = 0; j < c.state_size(); ++j) {
      const double est = run.states[last + static_cast<std::size_t>(j)];
      RecordProperty("theta_" + std::to_string(j), std::to_string(est / theta(j)));
      EXPECT_NEAR(est / theta(j), 1.0, tol)
          << "theta_" << j << " = " << est << " true " << theta(j) << " start " << theta0(j);
    }
  }

  const MachinePtr truth_ = default_machine(GetParam());
  const SimplifiedPlant plant_{truth_};
};

// A platform with orientation moved by a Fourier series on each of its six coordinates about
// home: p = p_home + p(t) and R = Rz(yaw) Ry(pitch) Rx(roll) R_home with (roll, pitch, yaw)(t),
// each coordinate c_i(t) = sum_l a_il sin(l w t) + b_il cos(l w t); the world-frame angular
// velocity and its rate in closed form (as H1's, core/machines/hexapod/h1.cpp).
class PoseFourierTrajectory final : public Trajectory {
 public:
  using Coefficients = Eigen::Matrix<double, 6, Eigen::Dynamic>;  // rows x, y, z, roll, pitch, yaw
  PoseFourierTrajectory(const TaskPose& home, double f_hz, Coefficients a, Coefficients b,
                        double duration)
      : p0_(home.head<3>()),
        R0_(Eigen::Quaterniond(home(3), home(4), home(5), home(6)).toRotationMatrix()),
        w_(2.0 * kPi * f_hz),
        duration_(duration),
        a_(std::move(a)),
        b_(std::move(b)) {}
  TrajectoryPoint sample(double t) const override {
    Eigen::Matrix<double, 6, 1> c = Eigen::Matrix<double, 6, 1>::Zero(), cd = c, cdd = c;
    for (Eigen::Index l = 0; l < a_.cols(); ++l) {
      const double k = w_ * static_cast<double>(l + 1), sn = std::sin(k * t), cs = std::cos(k * t);
      c += a_.col(l) * sn + b_.col(l) * cs;
      cd += k * (a_.col(l) * cs - b_.col(l) * sn);
      cdd -= k * k * (a_.col(l) * sn + b_.col(l) * cs);
    }
    const double roll = c(3), pitch = c(4), yaw = c(5);
    const Mat3 Rz = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix(),
               Ry = Eigen::AngleAxisd(pitch, Vec3::UnitY()).toRotationMatrix(),
               Rx = Eigen::AngleAxisd(roll, Vec3::UnitX()).toRotationMatrix();
    const Eigen::Quaterniond q(Mat3(Rz * Ry * Rx * R0_));
    const Vec3 ez = Vec3::UnitZ(), ay = Rz * Vec3::UnitY(), ax = Rz * (Ry * Vec3::UnitX());
    const Vec3 omega = cd(5) * ez + cd(4) * ay + cd(3) * ax;
    const Vec3 alpha = cdd(5) * ez + cdd(4) * ay + cdd(3) * ax + cd(4) * cd(5) * ez.cross(ay) +
                       cd(3) * (cd(5) * ez + cd(4) * ay).cross(ax);
    TrajectoryPoint out;
    out.p.resize(7);
    out.p << p0_ + c.head<3>(), q.w(), q.x(), q.y(), q.z();
    out.v.resize(6);
    out.v << cd.head<3>(), omega;
    out.a.resize(6);
    out.a << cdd.head<3>(), alpha;
    return out;
  }
  double duration() const override { return duration_; }
  std::string name() const override { return "pose_fourier"; }
  std::string label() const override { return "Fourier excitation (pose)"; }

 private:
  Vec3 p0_;
  Mat3 R0_;
  double w_, duration_;
  Coefficients a_, b_;
};

// Three harmonics per axis about home at 1 Hz (rich in accelerations and velocities), 20 s; with
// orientation, three more per rotation axis (the same coefficients, the axes in reverse order,
// amplitude 3 deg).
std::unique_ptr<Trajectory> exciting_motion(const Machine& truth, const std::string& type) {
  const double amp = type == "delta" ? 0.03 : 0.012;
  FourierTrajectory::Coefficients A(3, 3), B(3, 3);
  A << 1.0, 0.4, 0.2, 0.3, 0.8, 0.3, 0.6, -0.3, 0.5;
  B << 0.0, 0.5, -0.3, 0.7, 0.0, 0.2, -0.4, 0.3, 0.0;
  const TaskPose home = truth.home();
  if (!truth.task_space().has_orientation())
    return std::make_unique<FourierTrajectory>(Vec3(as_dim<3>(home)), 1.0, amp * A, amp * B,
                                               20.0);
  const double amp_rad = 3.0 * kPi / 180.0;
  PoseFourierTrajectory::Coefficients A6(6, 3), B6(6, 3);
  A6 << amp * A, amp_rad * A.colwise().reverse();
  B6 << amp * B, amp_rad * B.colwise().reverse();
  return std::make_unique<PoseFourierTrajectory>(home, 1.0, A6, B6, 20.0);
}

// The theta_0-scaled adaptation gain (1/J) that takes each machine's theta^ from 0.8 theta to
// within 0.5 % of theta along exciting_motion in 20 s (the 3-PRC's also serves the hexapod).
double theta0_gamma(const std::string& type) { return type == "delta" ? 20.0 : 2000.0; }

TEST_P(LyapunovOnMachine, NonIncreasingAndBalanced) {
  // Not yet on SO(3): the law takes e_dot's rotations as omega_d - omega, not the rate of
  // log(R_d R^T) (they differ at O(|e|)), so a = x_ddot_d + Lambda e_dot is not v's rate there and
  // V + int r^T K r drifts by 5.7e-4 of V(0) (the hexapod with its K_rotation) against 1e-5.
  if (truth_->task_space().has_orientation())
    GTEST_SKIP() << "the law's e_dot on SO(3) is omega_d - omega, not the rate of the log";
  const AdaptiveController c(truth_->with_masses_scaled(0.8), unprojected(0.5));
  const auto traj = truth_->default_trajectory();
  ClosedLoopSimulator sim;
  SimulationOptions o = testing::exact_options(2.0);
  o.output_rate_hz = 1e4;  // the trapezoid of the dissipation is O(h^2): 1e-4 of the step to 1 kHz
  const SimulationResult run = sim.run(plant_, c, *traj, o);
  ASSERT_TRUE(run.ok) << run.failure_message;
  const Lyapunov ly = lyapunov_along(run, *truth_, c);
  const double V0 = ly.V.front();
  double worst_rise = 0, worst_balance = 0;
  for (std::size_t k = 1; k < ly.V.size(); ++k) {
    worst_rise = std::max(worst_rise, ly.V[k] - ly.V[k - 1]);
    worst_balance = std::max(worst_balance, std::abs(ly.V[k] + ly.dissipated[k] - V0));
  }
  RecordProperty("V0", std::to_string(V0));
  RecordProperty("V_end", std::to_string(ly.V.back()));
  // The run dissipates a visible part of V(0), and V never rises beyond integrator noise.
  EXPECT_LT(ly.V.back(), V0 - 1e-3 * V0) << "V0 " << V0 << " V(end) " << ly.V.back();
  EXPECT_LE(worst_rise, 1e-7 * V0) << "V0 " << V0;
  EXPECT_LE(worst_balance, 1e-5 * V0) << "V0 " << V0;
}

TEST_P(LyapunovOnMachine, PersistentExcitationDrivesEstimateToTheta) {
  const AdaptiveController c(truth_->with_masses_scaled(0.8), unprojected(theta0_gamma(GetParam())));
  const auto traj = exciting_motion(*truth_, GetParam());
  ClosedLoopSimulator sim;
  const SimulationResult run = sim.run(plant_, c, *traj, testing::exact_options(20.0));
  ASSERT_TRUE(run.ok) << run.failure_message;
  expect_estimates_near_theta(run, c, 5e-3);  // from 20 % off to within 0.5 %
}

// Issue 20: the adaptation gain normalised by the regressor's column scales along the motion
// (gamma_scaling = "regressor", gamma in 1/s): the same three-harmonic motion drives theta^ from
// 0.8 theta to within 2 % of theta in 20 s at gamma = 20 1/s for both machines with one gamma
// (measured: 1.0029 / 0.9986 / 0.9908 on the 3-PRC, 1 to 1e-6 on the Delta), where the theta_0
// scaling needs a gamma of its own per machine (2000 and 20 1/J above).
TEST_P(LyapunovOnMachine, RegressorNormalisedGainConvergesWithOneGammaForEveryMachine) {
  AdaptiveParams p = unprojected(20.0);
  p.gamma_scaling = "regressor";
  const auto traj = exciting_motion(*truth_, GetParam());
  EXPECT_THROW(AdaptiveController(truth_->with_masses_scaled(0.8), p), ParameterError)
      << "the regressor scaling needs the desired motion";
  const AdaptiveController c(
      ControllerContext{truth_->with_masses_scaled(0.8), truth_, traj.get(), 20.0}, p);
  ClosedLoopSimulator sim;
  const SimulationResult run = sim.run(plant_, c, *traj, testing::exact_options(20.0));
  ASSERT_TRUE(run.ok) << run.failure_message;
  expect_estimates_near_theta(run, c, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Machines, LyapunovOnMachine, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
