// Failures of the closed loop are reported, never silent: the platform thrown out of its
// workspace, a sampled loop made unstable by absurd gains, non-finite forces, forward kinematics
// that cannot converge (from the start, or mid-run through an encoder fault), and run_tracking
// on a failed run or a failed forced response.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/machines/prc3/helix.hpp"
#include "core/plant.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/tracking.hpp"
#include "tests/solvers/closed_loop_fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using namespace testing;

// ------------------------------------------------------------------------------------------------
// Failures are reported, never silent.

// HugeForceController (closed_loop_fixtures.hpp): joint forces far beyond the machine's (~25 N).

// A controller that works (IDC on the true model) until t_bad, then returns NaN forces.
class NanAfterController final : public Controller {
 public:
  explicit NanAfterController(double t_bad, bool before = false)
      : Controller(controller_model(1.0), "nan_after"),
        idc_(controller_model(1.0)),
        t_bad_(t_bad),
        before_(before) {}
  std::unique_ptr<ControllerData> create_data() const override { return idc_.create_data(); }
  JointVector joint_forces(const ControlInput& in, ControllerData& data) const override {
    const bool bad = before_ ? in.t < t_bad_ : in.t >= t_bad_;
    if (bad) return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    return idc_.joint_forces(in, data);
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
  EncoderFaultPlant(MachinePtr m, double y_fault) : inner_(std::move(m)), y_(y_fault) {}
  const Machine& machine() const override { return inner_.machine(); }
  void kinematics(const TaskPose& x, KinematicState& s) const override {
    inner_.kinematics(x, s);
    if (x.y() < y_) s.q = Vec3::Constant(5.0);
  }
  TaskVector acceleration(const KinematicState& s, const TaskVector& xdot,
                          const JointVector& f) const override {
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

// A failure of the given kind, reported as above, at a time within [t_lo, t_hi].
void expect_failure_within(const SimulationResult& r, const SimulationOptions& opt,
                           const std::string& kind, double t_lo, double t_hi) {
  expect_reported_failure(r, opt);
  EXPECT_EQ(r.failure_kind, kind) << r.failure_message;
  EXPECT_GE(r.failure_t, t_lo);
  EXPECT_LE(r.failure_t, t_hi);
}

// A run that threw the platform out of its workspace (or stopped the integrator on the way)
// before t_by: reported as above, with its kind and time recorded.
void expect_thrown_out(const SimulationResult& r, const SimulationOptions& opt, double t_by) {
  expect_reported_failure(r, opt);
  EXPECT_TRUE(r.failure_kind == "unreachable" || r.failure_kind == "singular" ||
              r.failure_kind == "joint_limit" || r.failure_kind == "cvode")
      << r.failure_kind;
  EXPECT_LT(r.failure_t, t_by);
  ::testing::Test::RecordProperty("failure_kind", r.failure_kind);
  ::testing::Test::RecordProperty("failure_t_s", sci(r.failure_t));
}

TEST(Failures, HugeForcesThrowThePlatformOutOfTheWorkspace) {
  const SimplifiedPlant plant(controller_model(1.0));
  const HugeForceController ctrl;
  const HelixTrajectory traj(geom().h0());
  const SimulationOptions opt;
  ClosedLoopSimulator sim;
  // ~1e5 m/s^2 over the few cm to the workspace boundary: within a few ms.
  expect_thrown_out(sim.run(plant, ctrl, traj, opt), opt, 0.01);
}

// Absurd gains on a real controller: PBRC with K = 1e7 (the largest its declaration admits) or
// 1e5 N s/m, sampled at 1 kHz. The held force K r over one period h changes r by ~K h / M =
// K x 1e-3 / 10 times r: 1e3 for K = 1e7 (the platform is thrown out within a few periods) and
// 10 for K = 1e5, where the sampled loop is unstable (K h / M > 2) and the error grows by ~10 per
// sample, from 0.1 mm to the workspace boundary in a few samples. The continuous loop with K = 1e5
// is stable (only stiff: BDF integrates it), so the failure is the sampling, not the simulator.
class AbsurdPbrcGain : public ::testing::TestWithParam<double> {};

TEST_P(AbsurdPbrcGain, BlowsUpTheSampledLoopAndIsReported) {
  const SimplifiedPlant plant(controller_model(1.0));
  PbrcParams p;
  p.K = GetParam();
  const PassivityBasedRobustController pbrc(controller_model(0.85), p);
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.mode = ControlMode::Sampled;
  opt.control_rate_hz = 1000.0;
  opt.initial_position_offset = Vec3(1e-4, 0, 0);
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, pbrc, traj, opt);
  expect_thrown_out(r, opt, 0.02);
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
}

INSTANTIATE_TEST_SUITE_P(Failures, AbsurdPbrcGain, ::testing::Values(1e7, 1e5),
                         [](const ::testing::TestParamInfo<double>& i) {
                           return std::string(i.param > 1e6 ? "K_1e7" : "K_1e5");
                         });

// A non-finite force from t = 0.5 s on: CVODE stops at the first right-hand side evaluated at
// t >= 0.5 (the wrapper latches the failure), so the failure time lies within one step after 0.5
// s (max_step 1 ms here) and every sample before 0.5 s is kept.
TEST(Failures, NonFiniteForceIsACvodeFailureAtItsTime) {
  const SimplifiedPlant plant(controller_model(1.0));
  const NanAfterController ctrl(0.5);
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.integrator.max_step = 1e-3;
  ClosedLoopSimulator sim;
  const SimulationResult r = sim.run(plant, ctrl, traj, opt);
  expect_failure_within(r, opt, "cvode", 0.5, 0.5 + 1e-3 + 1e-12);
  EXPECT_NE(r.failure_message.find("non-finite"), std::string::npos) << r.failure_message;
  ASSERT_FALSE(r.samples.empty());
  EXPECT_NEAR(r.samples.back().t, 0.499, 1e-12);
}

// FK that cannot converge: one Newton iteration with a tolerance no step can meet.
TEST(Failures, ForwardKinematicsThatCannotConvergeIsReported) {
  const SimplifiedPlant plant(controller_model(1.0));
  const InverseDynamicsController idc(controller_model(1.0));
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
// exactly tracked Eq. 21 (PerfectModel, test_closed_loop.cpp) crosses at t = 1 s (cos(pi t / 2) =
// 0) with speed 0.039 m/s; max_step 1 ms bounds the overshoot of the failing right-hand side. The
// faulty readings (5 m) lie outside the sliders' range, which the simulator's joint-limit check
// reports first ("joint_limit", at the same time); without it the failure is forward kinematics'.
TEST(Failures, ForwardKinematicsFailureMidRunCarriesItsTime) {
  const EncoderFaultPlant plant(controller_model(1.0), geom().h0() - 0.025);
  const InverseDynamicsController idc(controller_model(1.0));
  const HelixTrajectory traj(geom().h0());
  SimulationOptions opt;
  opt.integrator.max_step = 1e-3;
  ClosedLoopSimulator sim;
  expect_failure_within(sim.run(plant, idc, traj, opt), opt, "joint_limit", 1.0 - 1e-6,
                        1.0 + 1e-3 + 1e-6);
  opt.joint_limits = false;
  const SimulationResult r = sim.run(plant, idc, traj, opt);
  expect_failure_within(r, opt, "fk_not_converged", 1.0 - 1e-6, 1.0 + 1e-3 + 1e-6);
  ASSERT_FALSE(r.samples.empty());
  EXPECT_GE(r.samples.back().t, 0.998);
  RecordProperty("failure_t_s", sci(r.failure_t));
}

// run_tracking on a failed run: no forced response is attempted, no metrics, ok() false, and the
// failure is passed on. And a run that succeeds while its forced response fails.
TEST(Failures, RunTrackingReportsAFailedRunWithoutMetrics) {
  const SimplifiedPlant plant(controller_model(1.0));
  const HelixTrajectory traj(geom().h0());
  ClosedLoopSimulator sim;
  {
    const HugeForceController ctrl;
    const TrackingOutcome o = run_tracking(sim, plant, ctrl, traj, SimulationOptions{}, 10.0);
    EXPECT_FALSE(o.ok());
    EXPECT_FALSE(o.metrics.has_value());
    EXPECT_FALSE(o.forced.has_value());
    EXPECT_EQ(o.failure_kind(), o.run.failure_kind);
    EXPECT_FALSE(o.failure_kind().empty());
    EXPECT_NE(o.failure_message().find("t ="), std::string::npos);
  }
  {
    const NanAfterController ctrl(-1.0,
                                  /*before=*/true);  // NaN only in the forced response (t < -1)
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

}  // namespace
}  // namespace pkmlab
