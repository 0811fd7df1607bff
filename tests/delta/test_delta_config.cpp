// The Delta through the registry and the configuration reader: experiments/configs/delta.toml
// describes the default machine (every value as its spec's default, key by key), a file with only
// the type gives the same machine, and a bad value is reported at its configuration path.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "core/machines/registry.hpp"
#include "experiments/config/machine.hpp"
#include "tests/delta/delta_support.hpp"

namespace pkmlab::delta {
namespace {

std::string source_dir() {
  const char* d = std::getenv("PKMLAB_SOURCE_DIR");
  return d ? d : ".";
}

TEST(DeltaConfig, ConfigFileDescribesTheDefaultMachine) {
  const MachineConfig cfg = load_machine_config(source_dir() + "/experiments/configs/delta.toml");
  EXPECT_EQ(cfg.type, "delta");
  ASSERT_NE(cfg.machine, nullptr);
  EXPECT_EQ(cfg.machine->type(), "delta");
  const ParameterSet& p = cfg.machine->parameters();
  const ParameterSpecs& specs = *parameter_specs();
  ASSERT_EQ(p.size(), specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i)
    EXPECT_EQ(p.at(i), specs[i].default_value) << specs[i].name;
  // The registry's default machine is the same.
  EXPECT_EQ(default_machine("delta")->parameters().values(), p.values());
  const MachineConfig minimal = parse_machine_config("[machine]\ntype = \"delta\"\n", "minimal");
  EXPECT_EQ(minimal.machine->parameters().values(), p.values());
}

TEST(DeltaConfig, BadValueIsReportedAtItsPath) {
  try {
    (void)parse_machine_config("[machine]\ntype = \"delta\"\n[masses]\nm_platform = -2.0\n", "bad");
    ADD_FAILURE() << "a negative platform mass was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "masses.m_platform") << e.what();
    EXPECT_EQ(e.line(), 4u) << e.what();
  }
  try {
    (void)parse_machine_config("[machine]\ntype = \"delta\"\nl2 = 0.5\n", "bad");
    ADD_FAILURE() << "a forearm too short to reach home was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "machine.l2") << e.what();
  }
}

}  // namespace
}  // namespace pkmlab::delta
