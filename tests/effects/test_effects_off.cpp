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
  const auto same = [](const auto& v, const auto& w) {
    return v.size() == w.size() &&
           std::memcmp(v.data(), w.data(), static_cast<std::size_t>(v.size()) * sizeof(double)) == 0;
  };
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const Sample &p = a.samples[k], &q = b.samples[k];
    // t, and every value of x, e, e_dot and f (the machine's sizes).
    if (std::memcmp(&p.t, &q.t, sizeof p.t) != 0 || !same(p.x, q.x) || !same(p.e, q.e) ||
        !same(p.edot, q.edot) || !same(p.f, q.f))
      ++differing;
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
