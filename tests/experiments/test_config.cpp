// The configuration reader: the paper's file is Table 1, and every bad file is refused with a
// message that names the file, the position, the field and the value or the reason.
#include <gtest/gtest.h>

#include <initializer_list>
#include <numbers>
#include <string>

#include "core/machines/prc3/prc3_machine.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/config/toml.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

using testing::source_dir;

std::string paper_file() { return source_dir() + "/experiments/configs/paper.toml"; }

// The 3-PRC behind a configuration (the default [machine] type).
const prc3::Prc3Machine& prc3_of(const MachineConfig& c) {
  EXPECT_EQ(c.type, "prc3");
  EXPECT_EQ(c.machine->type(), "prc3");
  return dynamic_cast<const prc3::Prc3Machine&>(*c.machine);
}

// Table 1 of Li & Xu (2009), typed in from the paper.
void expect_table1(const MachineConfig& c) {
  ASSERT_NE(c.machine, nullptr);
  const prc3::Prc3Machine& m = prc3_of(c);
  const prc3::MachineParams& mp = m.geometry().params();
  EXPECT_EQ(mp.a, 0.336);
  EXPECT_EQ(mp.b, 0.152);
  EXPECT_EQ(mp.l, 0.400);
  EXPECT_EQ(mp.alpha, 30.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(mp.d_max, 0.310);
  EXPECT_EQ(mp.s_max, 0.250);
  EXPECT_EQ(mp.g, 9.807);
  for (const prc3::Masses* ms : {&mp.masses, &m.prototype().masses, &m.model().masses}) {
    EXPECT_EQ(ms->m_p, 3.982);
    EXPECT_EQ(ms->m_s, 1.297);
    EXPECT_EQ(ms->m_l, 0.906);
  }
  EXPECT_EQ(m.prototype().g, 9.807);
  EXPECT_EQ(m.model().g, 9.807);
  EXPECT_EQ(m.prototype().leg_com_fraction, 0.5);
  EXPECT_DOUBLE_EQ(m.prototype().leg_inertia, 0.906 * 0.4 * 0.4 / 12.0);
  EXPECT_EQ(m.model().mass_factor_w, 0.58);
  EXPECT_EQ(m.model().ml_reading, prc3::MlReading::Consistent);
  // The parameter set the machine was built from, by name (the derived inertia resolved).
  const ParameterSet& p = m.parameters();
  EXPECT_EQ(p["machine.alpha_deg"], 30.0);
  EXPECT_EQ(p["masses.m_p"], 3.982);
  EXPECT_DOUBLE_EQ(p["prototype.leg_inertia"], 0.906 * 0.4 * 0.4 / 12.0);
  EXPECT_EQ(p.choice("model.ml_reading"), "consistent");
}

// Parses `text`, expects a ConfigError whose message contains every one of `parts`.
ConfigError refused(const std::string& text, std::initializer_list<std::string> parts) {
  try {
    parse_machine_config(text, "bad.toml");
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts)
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    EXPECT_EQ(msg.rfind("bad.toml", 0), 0u) << msg;
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ConfigError: " << e.what();
    return ConfigError::general("", 0, 0, "");
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return ConfigError::general("", 0, 0, "");
}

// refused(text, parts), and the error names `field`.
void refused_naming(const std::string& field, const std::string& text,
                    std::initializer_list<std::string> parts) {
  EXPECT_EQ(refused(text, parts).field(), field);
}

TEST(MachineConfig, PaperFileIsTable1) {
  const MachineConfig c = load_machine_config(paper_file());
  expect_table1(c);
  EXPECT_EQ(c.source_file, paper_file());
}

TEST(MachineConfig, EmptyTextIsThePaper) {
  expect_table1(parse_machine_config("", "empty.toml"));
  expect_table1(parse_machine_config("# nothing\n[machine]\n[masses]\n", "sections.toml"));
}

TEST(MachineConfig, ValuesAndConversions) {
  const MachineConfig c = parse_machine_config(
      "[machine]\nalpha_deg = 45\ng = 10\nl = 0.5\n"
      "[masses]\nm_l = 1.2\n"
      "[model]\nmass_factor_w = 0.5\nml_reading = \"printed\"\n",
      "values.toml");
  const prc3::Prc3Machine& m = prc3_of(c);
  EXPECT_EQ(m.geometry().params().alpha, 45.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(m.geometry().params().g, 10.0);  // TOML integer accepted as a number
  EXPECT_EQ(m.prototype().g, 10.0);
  EXPECT_EQ(m.model().g, 10.0);
  EXPECT_EQ(m.gravity(), Vec3(0.0, -10.0, 0.0));
  EXPECT_EQ(m.model().masses.m_l, 1.2);
  EXPECT_EQ(m.prototype().masses.m_l, 1.2);
  EXPECT_DOUBLE_EQ(m.prototype().leg_inertia, 1.2 * 0.5 * 0.5 / 12.0);  // "rod" follows m_l, l
  EXPECT_EQ(m.model().mass_factor_w, 0.5);
  EXPECT_EQ(m.model().ml_reading, prc3::MlReading::Printed);

  const MachineConfig d =
      parse_machine_config("[prototype]\nleg_inertia = 0.02\nleg_com_fraction = 0.4\n", "p.toml");
  EXPECT_EQ(prc3_of(d).prototype().leg_inertia, 0.02);
  EXPECT_EQ(prc3_of(d).prototype().leg_com_fraction, 0.4);
  EXPECT_EQ(prc3_of(parse_machine_config("[prototype]\nleg_inertia = 0\n", "p.toml"))
                .prototype()
                .leg_inertia,
            0.0);
  // "rod" names the derived default explicitly.
  EXPECT_DOUBLE_EQ(prc3_of(parse_machine_config("[prototype]\nleg_inertia = \"rod\"\n", "p.toml"))
                       .prototype()
                       .leg_inertia,
                   0.906 * 0.4 * 0.4 / 12.0);
}

TEST(MachineConfigErrors, MalformedTomlHasLineAndColumn) {
  const ConfigError e = refused("[machine]\na = 0.336\nb = = 0.152\n", {"bad.toml:3:", "TOML"});
  EXPECT_EQ(e.line(), 3u);
  EXPECT_GT(e.column(), 0u);
  refused("[machine\n", {"bad.toml:1:"});
}

TEST(MachineConfigErrors, UnknownKeyInKnownSection) {
  const ConfigError e =
      refused("[machine]\na = 0.336\nfoo = 1\n", {"bad.toml:3:1", "unknown key 'machine.foo'"});
  EXPECT_EQ(e.field(), "machine.foo");
  EXPECT_EQ(e.file(), "bad.toml");
  refused("[prototype]\nleg_length = 0.4\n", {"unknown key 'prototype.leg_length'"});
  refused("[model]\nw = 0.5\n", {"unknown key 'model.w'"});
  // The first unknown key in file order.
  refused("[model]\nzz = 1\n[machine]\naa = 1\n", {"bad.toml:2:1", "model.zz"});
}

TEST(MachineConfigErrors, UnknownMachineType) {
  refused_naming("machine.type", "[machine]\ntype = \"octopod\"\n",
                 {"bad.toml:2:8", "field 'machine.type'", "octopod", "\"prc3\"", "\"delta\"",
                  "\"hexapod\""});
  const MachineConfig c = parse_machine_config("[machine]\ntype = \"prc3\"\n", "typed.toml");
  expect_table1(c);
}

TEST(MachineConfigErrors, UnknownSection) {
  refused("[controller]\nkp = 355.3\n", {"unknown key 'controller'"});
  refused("top = 1\n", {"bad.toml:1:1", "unknown key 'top'"});
  refused("[machine.extra]\nx = 1\n", {"unknown key 'machine.extra'"});
}

TEST(MachineConfigErrors, WrongType) {
  const ConfigError e =
      refused("[machine]\na = \"big\"\n",
              {"bad.toml:2:5", "field 'machine.a' = \"big\"", "expected a number", "got a string"});
  EXPECT_EQ(e.field(), "machine.a");
  EXPECT_EQ(e.value(), "\"big\"");
  refused("[masses]\nm_p = true\n", {"masses.m_p", "expected a number", "boolean"});
  refused("[model]\nml_reading = 1\n", {"model.ml_reading", "expected a string"});
  refused("machine = 3\n", {"field 'machine' = 3", "expected a table"});
  refused("[prototype]\nleg_inertia = true\n", {"prototype.leg_inertia", "\"rod\" or a number"});
}

TEST(MachineConfigErrors, NegativeMass) {
  refused_naming("masses.m_p", "[masses]\nm_p = -1.0\n",
                 {"bad.toml:2:7", "field 'masses.m_p' = -1", "positive"});
  refused("[masses]\nm_l = 0\n", {"masses.m_l", "positive"});
}

TEST(MachineConfigErrors, MassFactorOutOfRange) {
  refused("[model]\nmass_factor_w = 1.5\n",
          {"bad.toml:2:17", "field 'model.mass_factor_w' = 1.5", "[0, 1]"});
}

TEST(MachineConfigErrors, UnknownMlReading) {
  refused("[model]\nml_reading = \"foo\"\n",
          {"field 'model.ml_reading' = \"foo\"", "\"consistent\"", "\"printed\""});
  refused("[prototype]\nleg_inertia = \"stick\"\n",
          {"field 'prototype.leg_inertia' = \"stick\"", "\"rod\""});
}

TEST(MachineConfigErrors, LegTooShort) {
  refused_naming("machine.l", "[machine]\nl = 0.1\n",
                 {"bad.toml:2:5", "field 'machine.l' = 0.1", "too short"});
  // A default value that other values make invalid: named, without a position.
  refused("[machine]\na = 0.9\n", {"bad.toml: field 'machine.l' = 0.4 (default)", "too short"});
}

TEST(MachineConfigErrors, OtherPhysicalLimits) {
  refused("[machine]\nalpha_deg = 95\n", {"field 'machine.alpha_deg' = 95", "90 degrees"});
  refused("[machine]\ng = -9.807\n", {"field 'machine.g' = -9.807", "non-negative"});
  refused("[prototype]\nleg_com_fraction = 1.2\n",
          {"field 'prototype.leg_com_fraction' = 1.2", "[0, 1]"});
  refused("[prototype]\nleg_inertia = -0.01\n", {"field 'prototype.leg_inertia' = -0.01"});
}

TEST(MachineConfigErrors, NonFinite) {
  refused("[machine]\na = nan\n", {"bad.toml:2:5", "field 'machine.a' = nan", "finite"});
  refused("[masses]\nm_s = inf\n", {"field 'masses.m_s' = inf", "finite"});
  refused("[model]\nmass_factor_w = -inf\n", {"model.mass_factor_w", "-inf", "finite"});
}

TEST(MachineConfigErrors, MissingFile) {
  const std::string path = "/nonexistent/pkmlab/machine.toml";
  try {
    load_machine_config(path);
    FAIL() << "loaded a missing file";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
    EXPECT_EQ(e.file(), path);
  }
}

TEST(MachineConfigErrors, DirectoryIsNotAFile) {
  EXPECT_THROW(load_machine_config(source_dir()), ConfigError);
}

// The reader on its own, as later sections (controllers, studies) will use it.
TEST(TomlTable, RequiredOptionalAndFinish) {
  const TomlTable root = TomlTable::parse(
      "[sim]\ndt = 1e-3\nruns = 20\nname = \"mc\"\nplot = false\nmode = \"fast\"\n"
      "[sim.solver]\nrtol = 1e-8\n",
      "study.toml");
  const TomlTable sim = root.sub("sim");
  EXPECT_TRUE(sim.present());
  EXPECT_EQ(sim.path(), "sim");
  EXPECT_EQ(sim.positive("dt"), 1e-3);
  EXPECT_EQ(sim.integer_in("runs", 1, 100), 20);
  EXPECT_EQ(sim.string("name"), "mc");
  EXPECT_FALSE(sim.boolean("plot"));
  EXPECT_EQ(sim.choice("mode", {"fast", "slow"}), "fast");
  EXPECT_EQ(sim.number("absent", 2.5), 2.5);
  EXPECT_EQ(sim.integer("absent_int", 7), 7);
  EXPECT_EQ(sim.string("absent_str", "x"), "x");

  const TomlTable none = root.sub("nothing");
  EXPECT_FALSE(none.present());
  EXPECT_EQ(none.number("x", 1.0), 1.0);
  EXPECT_NO_THROW(none.finish());

  // sim.solver was never entered: unknown (with its position), then fine once read.
  try {
    root.finish();
    FAIL() << "finish() accepted an unread table";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("study.toml:7:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown key 'sim.solver'"), std::string::npos);
  }
  const TomlTable solver = sim.sub("solver");
  EXPECT_THROW(root.finish(), ConfigError);  // rtol unread
  EXPECT_EQ(solver.number_in("rtol", 0.0, 1.0), 1e-8);
  EXPECT_NO_THROW(root.finish());
}

TEST(TomlTable, ErrorsOfTheGetters) {
  const TomlTable t = TomlTable::parse("n = 2.5\nk = 3\nbig = 500\ns = \"x\"\n", "t.toml");
  try {
    t.number("missing");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "t.toml: missing required field 'missing'");
    EXPECT_EQ(e.field(), "missing");
  }
  EXPECT_EQ(t.number("k"), 3.0);
  EXPECT_THROW(t.integer("n"), ConfigError);  // a float is not an integer
  EXPECT_THROW(t.integer_in("big", 0, 100), ConfigError);
  EXPECT_THROW(t.number_in("n", 0.0, 1.0), ConfigError);
  EXPECT_THROW(t.boolean("s"), ConfigError);
  EXPECT_THROW(t.positive("missing"), ConfigError);
  try {
    t.number_in("n", 0.0, 1.0);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "t.toml:1:5: field 'n' = 2.5: must lie in [0, 1]");
    EXPECT_EQ(e.reason(), "must lie in [0, 1]");
    EXPECT_EQ(e.line(), 1u);
    EXPECT_EQ(e.column(), 5u);
  }
}

}  // namespace
}  // namespace pkmlab
