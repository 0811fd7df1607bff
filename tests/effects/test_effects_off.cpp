// Issue 13, "each effect off reproduces today's results to the byte": an EffectsPlant with nothing
// on (forced around the plain plant, although the configuration never wraps it) and one whose
// only effect cannot act (a force limit far above any force) give the plain rigid plant's closed
// loop bit for bit, continuous and sampled, on every machine.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>

#include "core/controllers/idc.hpp"
#include "solvers/closed_loop.hpp"
#include "tests/effects/effects_fixtures.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab {
namespace {

// Every recorded double of two runs, bit for bit.
void expect_bit_identical(const SimulationResult& a, const SimulationResult& b) {
  ASSERT_TRUE(a.ok) << a.failure_message;
  ASSERT_TRUE(b.ok) << b.failure_message;
  ASSERT_EQ(a.samples.size(), b.samples.size());
  ASSERT_GT(a.samples.size(), 10u);
  std::size_t differing = 0;
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const Sample &p = a.samples[k], &q = b.samples[k];
    const double pa[] = {p.t,       p.x(0),    p.x(1),    p.x(2), p.e(0), p.e(1), p.e(2),
                         p.edot(0), p.edot(1), p.edot(2), p.f(0), p.f(1), p.f(2)};
    const double qa[] = {q.t,       q.x(0),    q.x(1),    q.x(2), q.e(0), q.e(1), q.e(2),
                         q.edot(0), q.edot(1), q.edot(2), q.f(0), q.f(1), q.f(2)};
    if (std::memcmp(pa, qa, sizeof pa) != 0) ++differing;
  }
  EXPECT_EQ(differing, 0u) << "samples differ in their bits";
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  EXPECT_EQ(a.stats.rhs_evals, b.stats.rhs_evals);
}

class EffectsOff : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { m_ = default_machine(GetParam()); }
  // The IDC loop (the machine's own simplified model) on `plant`, over 0.5 s.
  SimulationResult run(const Plant& plant, ControlMode mode) {
    InverseDynamicsController c(m_);
    auto traj = m_->default_trajectory();
    SimulationOptions o;
    o.t_end = 0.5;
    o.mode = mode;
    o.control_rate_hz = 1000.0;
    ClosedLoopSimulator sim;
    return sim.run(plant, c, *traj, o);
  }
  MachinePtr m_;
};

TEST_P(EffectsOff, DecoratorWithNothingOnIsBitIdentical) {
  const effects::PlantEffects none;
  ASSERT_FALSE(none.any());
  RigidBodyPlant plain(m_);
  auto wrapped = testing::effects_plant(m_, none);
  EXPECT_EQ(wrapped->state_size(), 0);
  EXPECT_EQ(wrapped->fastest_rate_rad_s(), plain.fastest_rate_rad_s());
  for (ControlMode mode : {ControlMode::Continuous, ControlMode::Sampled}) {
    SCOPED_TRACE(mode == ControlMode::Continuous ? "continuous" : "sampled");
    expect_bit_identical(run(plain, mode), run(*wrapped, mode));
  }
}

TEST_P(EffectsOff, ForceLimitThatNeverActsIsBitIdentical) {
  effects::PlantEffects e;
  e.actuator.force_limit = 1e12;  // far beyond any force of the loop
  ASSERT_TRUE(e.any());
  RigidBodyPlant plain(m_);
  auto wrapped = testing::effects_plant(m_, e);
  EXPECT_EQ(wrapped->state_size(), 0);
  for (ControlMode mode : {ControlMode::Continuous, ControlMode::Sampled}) {
    SCOPED_TRACE(mode == ControlMode::Continuous ? "continuous" : "sampled");
    expect_bit_identical(run(plain, mode), run(*wrapped, mode));
  }
}

INSTANTIATE_TEST_SUITE_P(Machines, EffectsOff, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
