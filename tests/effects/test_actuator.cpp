// Issue 13, actuator dynamics and limits: a saturated actuator never exceeds its limit. At random
// states and commands far beyond the limit, EffectsPlant::actuator_force stays within it for each
// arrangement of the chain (limit; rate limit + limit; limit + lag; all three), and the plant's
// acceleration is the plain plant's under the clamped force (written out here). Along a closed
// loop whose limit is below the forces the controller asks for, the force applied (the lag's
// state, and actuator_force of the recorded command and states) never exceeds it. The time a
// tracking run reports saturated is the number of output samples whose command exceeds the
// limit (counted here from the recorded commands) over the output rate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/controllers/idc.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/tracking.hpp"
#include "tests/effects/effects_fixtures.hpp"
#include "tests/support/machines.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

class Actuator : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    m_ = default_machine(GetParam());
    sc_ = testing::scales_of(*m_);
  }
  MachinePtr m_;
  testing::MachineScales sc_;
};

JointVector clamped(const JointVector& f, double L) { return f.cwiseMax(-L).cwiseMin(L); }

// nq values at `at` of z.
JointVector joints_at(const std::vector<double>& z, int at, int nq) {
  JointVector v(nq);
  for (int i = 0; i < nq; ++i) v(i) = z[static_cast<std::size_t>(at + i)];
  return v;
}

TEST_P(Actuator, ForceStaysWithinTheLimitForLargeCommands) {
  const double L = 2.0 * sc_.force;
  const int nq = m_->nq();
  struct Chain {
    const char* name;
    double rate, bandwidth;
  };
  for (const Chain& c : {Chain{"limit", 0, 0}, Chain{"rate_limit", 1e3 * L, 0},
                         Chain{"lag", 0, 50.0}, Chain{"rate_limit_lag", 1e3 * L, 50.0}}) {
    SCOPED_TRACE(c.name);
    effects::PlantEffects e;
    e.actuator.force_limit = L;
    e.actuator.rate_limit = c.rate;
    e.actuator.bandwidth_hz = c.bandwidth;
    auto p = testing::effects_plant(m_, e);
    RigidBodyPlant plain(m_);
    const effects::EffectsLayout& lay = p->layout();
    testing::MachineStates states(*m_, 4242u);
    std::mt19937_64 rng(5u);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> z(static_cast<std::size_t>(p->state_size()), 0.0), zdot(z.size(), 0.0);
    int saturated = 0;
    for (int k = 0; k < 200; ++k) {
      testing::MachineState st = states.next();
      // Commands up to 1e6 x the limit, and states (the rate limiter's, the lag's) up to 100 x.
      const double scale = std::pow(10.0, 6.0 * (0.5 + 0.5 * u(rng))) * L;
      JointVector cmd(nq);
      if (nq == 3) {
        // (As the 3-DOF test drew it, in Vec3: the order of the draws is the order in which the
        // compiler evaluates the constructor's arguments.)
        cmd = Vec3(scale * u(rng), scale * u(rng), scale * u(rng));
      } else {
        for (int i = 0; i < nq; ++i) cmd(i) = scale * u(rng);
      }
      for (double& v : z) v = 100.0 * L * u(rng);
      const JointVector fa = p->actuator_force(cmd, z.data());
      EXPECT_LE(fa.cwiseAbs().maxCoeff(), L);
      if (p->saturated(cmd, z.data())) ++saturated;
      // What the plant receives: the last stage's value (the command, the rate-limited state or
      // the lag's state) clamped to the limit.
      JointVector last = cmd;
      if (lay.rate >= 0) last = joints_at(z, lay.rate, nq);
      if (lay.lag >= 0) last = joints_at(z, lay.lag, nq);
      const JointVector expected = clamped(last, L);
      EXPECT_EQ(fa, expected);
      const TaskVector a = p->dynamics(0.0, *st.s, st.xdot, cmd, z.data(), zdot.data());
      const TaskVector a_plain = plain.acceleration(*st.s, st.xdot, expected);
      EXPECT_LE((a - a_plain).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + a_plain.cwiseAbs().maxCoeff()));
      if (lay.lag >= 0) {
        // The lag is driven by the saturated (rate-limited) command: never beyond the limit.
        const JointVector drive = clamped(lay.rate >= 0 ? joints_at(z, lay.rate, nq) : cmd, L);
        const double w = 2.0 * kPi * c.bandwidth;
        for (int i = 0; i < nq; ++i)
          EXPECT_NEAR(zdot[lay.lag + i], w * (drive(i) - z[lay.lag + i]), 1e-12 * w * 200.0 * L);
      }
    }
    EXPECT_GT(saturated, 150) << "the commands hardly saturated";
  }
}

// A closed loop whose limit is 85 % of the largest force the ideal loop asks for.
TEST_P(Actuator, ClosedLoopNeverExceedsTheLimit) {
  InverseDynamicsController c(m_);
  auto traj = m_->default_trajectory();
  SimulationOptions o;
  o.t_end = 1.0;
  o.record_states = true;
  ClosedLoopSimulator sim;
  RigidBodyPlant plain(m_);
  const SimulationResult ideal = sim.run(plain, c, *traj, o);
  ASSERT_TRUE(ideal.ok) << ideal.failure_message;
  double peak = 0;
  for (const Sample& s : ideal.samples) peak = std::max(peak, s.f.cwiseAbs().maxCoeff());
  const double L = 0.85 * peak;
  for (ControlMode mode : {ControlMode::Continuous, ControlMode::Sampled}) {
    SCOPED_TRACE(mode == ControlMode::Continuous ? "continuous" : "sampled");
    effects::PlantEffects e;
    e.actuator.force_limit = L;
    e.actuator.bandwidth_hz = 200.0;
    auto p = testing::effects_plant(m_, e);
    o.mode = mode;
    const SimulationResult r = sim.run(*p, c, *traj, o);
    ASSERT_TRUE(r.ok) << r.failure_message;
    ASSERT_EQ(r.states_per_sample, p->state_size());
    const int lag = p->layout().lag;
    ASSERT_GE(lag, 0);
    int commands_beyond = 0;
    double worst_applied = 0, worst_state = 0;
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
      const double* z = r.states.data() + k * static_cast<std::size_t>(r.states_per_sample);
      if (r.samples[k].f.cwiseAbs().maxCoeff() > L) ++commands_beyond;
      worst_applied =
          std::max(worst_applied, p->actuator_force(r.samples[k].f, z).cwiseAbs().maxCoeff());
      for (int i = 0; i < m_->nq(); ++i)
        worst_state = std::max(worst_state, std::abs(z[lag + i]));
    }
    EXPECT_GT(commands_beyond, 0) << "the loop never asked for more than the limit";
    EXPECT_LE(worst_applied, L);
    // The lag's state itself (driven by a force within the limit) stays within it to the
    // integrator's tolerance.
    EXPECT_LE(worst_state, L * (1.0 + 1e-6))
        << "lag state beyond the limit by " << worst_state / L - 1.0;
    RecordProperty("lag_state_over_limit", testing::sci(worst_state / L - 1.0));
  }
}

TEST_P(Actuator, SaturatedTimeIsTheTimeTheCommandExceedsTheLimit) {
  InverseDynamicsController c(m_);
  auto traj = m_->default_trajectory();
  SimulationOptions o;
  o.t_end = 1.0;
  ClosedLoopSimulator sim;
  RigidBodyPlant plain(m_);
  const TrackingOutcome ideal = run_tracking(sim, plain, c, *traj, o, 1.0);
  ASSERT_TRUE(ideal.ok()) << ideal.failure_message();
  EXPECT_FALSE(ideal.saturated_s) << "a plant without a force limit reports saturation";
  double peak = 0;
  for (const Sample& s : ideal.run.samples) peak = std::max(peak, s.f.cwiseAbs().maxCoeff());
  for (const double fraction : {0.9, 2.0}) {
    SCOPED_TRACE(fraction);
    const double L = fraction * peak;
    effects::PlantEffects e;
    e.actuator.force_limit = L;  // no rate limit: the saturation acts on the command itself
    auto p = testing::effects_plant(m_, e);
    ASSERT_TRUE(plant_saturates(*p));
    const TrackingOutcome r = run_tracking(sim, *p, c, *traj, o, 1.0);
    ASSERT_TRUE(r.ok()) << r.failure_message();
    ASSERT_TRUE(r.saturated_s);
    long beyond = 0;
    for (const Sample& s : r.run.samples)
      if (s.f.cwiseAbs().maxCoeff() > L) ++beyond;
    EXPECT_EQ(*r.saturated_s, static_cast<double>(beyond) / o.output_rate_hz);
    if (fraction < 1.0) {
      EXPECT_GT(beyond, 0);
    } else {
      EXPECT_EQ(beyond, 0);
    }
  }
  effects::PlantEffects lag_only;
  lag_only.actuator.bandwidth_hz = 100.0;
  auto lagged = testing::effects_plant(m_, lag_only);
  EXPECT_FALSE(plant_saturates(*lagged));
  EXPECT_FALSE(run_tracking(sim, *lagged, c, *traj, o, 1.0).saturated_s);
}

INSTANTIATE_TEST_SUITE_P(Machines, Actuator, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
