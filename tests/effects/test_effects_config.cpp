// Issue 13: the configuration's plant factory (experiments/config/effects.hpp make_effects_plant)
// returns the plain plant, unwrapped, when no effect is on, and its closed loop is the plain
// plant's bit for bit; with an effect on it decorates.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>

#include "core/controllers/idc.hpp"
#include "experiments/config/effects.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/scenario.hpp"
#include "solvers/closed_loop.hpp"
#include "tests/effects/effects_fixtures.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab {
namespace {

// Every value of v and w (of one size), bit for bit.
template <class V>
bool same_bits(const V& v, const V& w) {
  return v.size() == w.size() &&
         std::memcmp(v.data(), w.data(), static_cast<std::size_t>(v.size()) * sizeof(double)) == 0;
}

class EffectsConfigOff : public ::testing::TestWithParam<std::string> {};

TEST_P(EffectsConfigOff, NothingOnReturnsThePlainPlant) {
  const MachinePtr m = default_machine(GetParam());
  const EffectsConfig cfg;  // every effect off by default
  ASSERT_FALSE(cfg.any());
  for (const std::string name : {"rigid", "simplified"}) {
    SCOPED_TRACE(name);
    auto p = make_effects_plant(name, m, cfg.plant);
    auto plain = make_plant(name, m);
    EXPECT_EQ(dynamic_cast<const effects::EffectsPlant*>(p.get()), nullptr);
    EXPECT_EQ(p->name(), plain->name());
    EXPECT_EQ(p->state_size(), 0);
    EXPECT_EQ(&p->machine(), m.get());  // the machine itself, not a copy
  }
  // And an effect on decorates it.
  effects::PlantEffects e;
  e.actuator.bandwidth_hz = 100.0;
  auto d = make_effects_plant("rigid", m, e);
  ASSERT_NE(dynamic_cast<const effects::EffectsPlant*>(d.get()), nullptr);
  EXPECT_EQ(d->state_size(), m->nq());  // the lag's output, one per actuated joint
}

TEST_P(EffectsConfigOff, ClosedLoopIsBitIdenticalToThePlainPlant) {
  const MachinePtr m = default_machine(GetParam());
  auto p = make_effects_plant("rigid", m, effects::PlantEffects{});
  RigidBodyPlant plain(m);
  InverseDynamicsController c(m);
  auto traj = m->default_trajectory();
  SimulationOptions o;
  o.t_end = 0.5;
  ClosedLoopSimulator sim;
  const SimulationResult a = sim.run(plain, c, *traj, o);
  const SimulationResult b = sim.run(*p, c, *traj, o);
  ASSERT_TRUE(a.ok && b.ok);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    ASSERT_TRUE(same_bits(a.samples[k].x, b.samples[k].x)) << "k = " << k;
    ASSERT_TRUE(same_bits(a.samples[k].f, b.samples[k].f)) << "k = " << k;
  }
}

// A configuration without [effects.*] sections: nothing on, the Scenario's plant unwrapped, and
// its closed loop (the Scenario's options) the plain plant's bit for bit.
TEST_P(EffectsConfigOff, ScenarioWithoutEffectSectionsUsesThePlainPlant) {
  const std::string text = "[machine]\ntype = \"" + GetParam() + "\"\n";
  SimulationConfig cfg = read_simulation_config(TomlTable::parse(text, "effects_off.toml"));
  ASSERT_FALSE(cfg.effects.any());
  cfg.sim.t_end = 0.5;
  const Scenario sc(cfg);
  EXPECT_EQ(dynamic_cast<const effects::EffectsPlant*>(&sc.plant()), nullptr);
  RigidBodyPlant plain(sc.machine());
  InverseDynamicsController c(sc.machine());
  ClosedLoopSimulator sim;
  const SimulationResult a = sim.run(plain, c, sc.trajectory(), sc.options());
  const SimulationResult b = sim.run(sc.plant(), c, sc.trajectory(), sc.options());
  ASSERT_TRUE(a.ok && b.ok);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    ASSERT_TRUE(same_bits(a.samples[k].x, b.samples[k].x)) << "k = " << k;
    ASSERT_TRUE(same_bits(a.samples[k].f, b.samples[k].f)) << "k = " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Machines, EffectsConfigOff, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
