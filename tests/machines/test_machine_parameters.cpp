// The parameters of every registered machine: the registry's factory and defaults, the specs'
// consistency (what the configuration reader and the Monte-Carlo draws rely on), and the
// derived machines: with_parameters, with_parameter, with_masses_scaled and with_payload change
// exactly the parameters they should, and the dynamics follow (every model is linear in the
// masses, the payload sits on the platform).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/machine.hpp"
#include "core/machines/registry.hpp"
#include "core/random_streams.hpp"
#include "tests/support/machines.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::MachineStates;
using testing::rel_err;

class MachineParameters : public ::testing::TestWithParam<std::string> {
 protected:
  MachinePtr machine() const { return default_machine(GetParam()); }
};

bool is_mass_like(ParameterKind k) {
  return k == ParameterKind::Mass || k == ParameterKind::Inertia;
}

TEST_P(MachineParameters, RegistryBuildsTheTypeWithResolvedDefaults) {
  const MachineType& t = machine_type(GetParam());
  EXPECT_EQ(t.name, GetParam());
  EXPECT_FALSE(t.description.empty());
  const MachinePtr m = machine();
  EXPECT_EQ(m->type(), GetParam());
  const ParameterSet& p = m->parameters();
  const auto specs = t.parameters();
  ASSERT_EQ(p.size(), specs->size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.specs()[i].name, (*specs)[i].name);
    EXPECT_FALSE(is_derived(p.at(i))) << p.specs()[i].name << " left unresolved";
    if (!is_derived((*specs)[i].default_value)) {
      EXPECT_EQ(p.at(i), (*specs)[i].default_value);
    }
  }
  // The factory from the set itself gives the same machine.
  const MachinePtr again = t.make(p);
  EXPECT_EQ(again->parameters().values(), p.values());
  EXPECT_NO_THROW(require_same_type(*m, *again, "test"));
  // An unknown type is refused, naming the known ones.
  try {
    (void)machine_type("no_such_machine");
    ADD_FAILURE() << "an unknown machine type was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_machine"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("\"" + GetParam() + "\""), std::string::npos) << e.what();
  }
}

// What the configuration reader, the reports and the Monte-Carlo draws rely on.
TEST_P(MachineParameters, SpecsAreConsistent) {
  const MachinePtr m = machine();
  const ParameterSpecs& specs = m->parameters().specs();
  std::set<std::string> names, vary_keys, columns;
  std::set<std::uint64_t> streams;
  for (const ParameterSpec& s : specs) {
    EXPECT_TRUE(names.insert(s.name).second) << "duplicate parameter " << s.name;
    EXPECT_NE(s.name.find('.'), std::string::npos) << s.name << " is not section.key";
    EXPECT_FALSE(s.description.empty()) << s.name;
    if (s.kind == ParameterKind::Choice) {
      EXPECT_GE(s.choices.size(), 2u) << s.name;
      EXPECT_NO_THROW((void)m->parameters().choice(s.name)) << s.name;
    }
    if (is_derived(s.default_value)) {
      EXPECT_FALSE(s.derived_keyword.empty()) << s.name;
    }
    if (s.draw != DrawMode::None) {
      EXPECT_TRUE(vary_keys.insert(s.vary_key).second) << s.name;
      EXPECT_TRUE(columns.insert(s.column).second) << s.name;
      EXPECT_TRUE(streams.insert(s.stream).second) << s.name << ": stream reused";
      // Its number is its entry of the one registry (core/random_streams.hpp), so that no two
      // machines or studies share one.
      const RandomStream* entry = find_random_stream(m->type() + "." + s.name);
      ASSERT_NE(entry, nullptr) << m->type() << "." << s.name << " is not in random_streams.hpp";
      EXPECT_EQ(entry->id, s.stream) << s.name;
      EXPECT_FALSE(s.label.empty()) << s.name;
    }
    if (!s.scales_with.empty()) {
      EXPECT_TRUE(m->parameters().contains(s.scales_with)) << s.name;
    }
  }
  EXPECT_TRUE(m->parameters().contains(m->platform_mass_parameter()));
  EXPECT_EQ(specs[m->parameters().index(m->platform_mass_parameter())].kind, ParameterKind::Mass);
  const MassDistributionInfo md = m->mass_distribution();
  EXPECT_TRUE(m->parameters().contains(md.parameter)) << md.parameter;
  EXPECT_FALSE(md.key.empty());
  EXPECT_FALSE(md.method.empty());
}

// with_parameters of its own parameters is the same machine; with_parameter changes one value.
TEST_P(MachineParameters, WithParametersAndWithParameterChangeExactlyWhatTheySay) {
  const MachinePtr m = machine();
  const MachinePtr same = m->with_parameters(m->parameters());
  EXPECT_EQ(same->type(), m->type());
  EXPECT_EQ(same->parameters().values(), m->parameters().values());
  MachineStates rs(*m, 20);
  for (int k = 0; k < 20; ++k) {
    const testing::MachineState st = rs.next();
    TaskSpaceDynamics a, b;
    m->task_space_dynamics(*st.s, st.xdot, a);
    same->task_space_dynamics(*st.s, st.xdot, b);
    EXPECT_EQ(a.M, b.M);
    EXPECT_EQ(a.C, b.C);
    EXPECT_EQ(a.G, b.G);
    RigidBodyDynamics r, q;
    m->prototype_dynamics(*st.s, st.xdot, r);
    same->prototype_dynamics(*st.s, st.xdot, q);
    EXPECT_EQ(r.M, q.M);
    EXPECT_EQ(r.h, q.h);
  }
  const ParameterSet& p = m->parameters();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!is_mass_like(p.specs()[i].kind)) continue;
    const std::string& name = p.specs()[i].name;
    const MachinePtr changed = m->with_parameter(name, 1.1 * p.at(i));
    const ParameterSet& c = changed->parameters();
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (j == i) {
        EXPECT_EQ(c.at(j), 1.1 * p.at(i)) << name;
      } else {
        EXPECT_EQ(c.at(j), p.at(j)) << "setting " << name << " changed " << c.specs()[j].name;
      }
    }
  }
  try {
    (void)m->with_parameter("no_such.parameter", 1.0);
    ADD_FAILURE() << "an unknown parameter was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such.parameter"), std::string::npos) << e.what();
  }
}

// Values that describe no machine are refused by a ParameterError naming the parameter.
TEST_P(MachineParameters, NonPhysicalValuesAreRefusedNamingTheParameter) {
  const MachinePtr m = machine();
  const ParameterSet& p = m->parameters();
  auto field_of = [&](const std::string& name, double v) -> std::string {
    try {
      (void)m->with_parameter(name, v);
    } catch (const ParameterError& e) {
      return e.field();
    }
    return "accepted";
  };
  int checked = 0;
  for (const ParameterSpec& s : p.specs()) {
    switch (s.kind) {
      case ParameterKind::Mass:
        EXPECT_EQ(field_of(s.name, -1.0), s.name);
        EXPECT_EQ(field_of(s.name, 0.0), s.name);
        EXPECT_EQ(field_of(s.name, NAN), s.name);
        ++checked;
        break;
      case ParameterKind::Inertia:
        EXPECT_EQ(field_of(s.name, -1e-3), s.name);
        ++checked;
        break;
      case ParameterKind::Fraction:
        EXPECT_EQ(field_of(s.name, 1.5), s.name);
        EXPECT_EQ(field_of(s.name, -0.1), s.name);
        ++checked;
        break;
      case ParameterKind::Gravity:
        EXPECT_EQ(field_of(s.name, -1.0), s.name);
        ++checked;
        break;
      default:
        break;
    }
  }
  EXPECT_GT(checked, 0);
}

// Every Mass and Inertia parameter times the factor, nothing else; every model is linear in the
// masses, so M_x, C_x, G_x, M, h, T and V scale by the factor.
TEST_P(MachineParameters, WithMassesScaledScalesTheMassesAndTheDynamics) {
  const MachinePtr m = machine();
  const double f = 0.8;
  const MachinePtr scaled = m->with_masses_scaled(f);
  const ParameterSet &p = m->parameters(), &q = scaled->parameters();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (is_mass_like(p.specs()[i].kind)) {
      EXPECT_EQ(q.at(i), p.at(i) * f) << p.specs()[i].name;
    } else {
      EXPECT_EQ(q.at(i), p.at(i)) << p.specs()[i].name;
    }
  }
  MachineStates rs(*m, 21);
  Regressor Y, Ys;
  for (int k = 0; k < 50; ++k) {
    const testing::MachineState st = rs.next();
    TaskSpaceDynamics a, b;
    m->task_space_dynamics(*st.s, st.xdot, a);
    scaled->task_space_dynamics(*st.s, st.xdot, b);
    EXPECT_LT(rel_err(b.M, TaskMatrix(f * a.M)), 1e-14);
    EXPECT_LT(rel_err(b.C, TaskMatrix(f * a.C)), 1e-14);
    EXPECT_LT(rel_err(b.G, TaskVector(f * a.G)), 1e-14);
    RigidBodyDynamics r, rs2;
    m->prototype_dynamics(*st.s, st.xdot, r);
    scaled->prototype_dynamics(*st.s, st.xdot, rs2);
    EXPECT_LT(rel_err(rs2.M, TaskMatrix(f * r.M)), 1e-14);
    EXPECT_LT(rel_err(rs2.h, TaskVector(f * r.h)), 1e-14);
    const double T = m->kinetic_energy(*st.s, st.xdot);
    EXPECT_NEAR(scaled->kinetic_energy(*st.s, st.xdot), f * T, 1e-14 * T);
    const double V = m->potential_energy(*st.s);
    EXPECT_NEAR(scaled->potential_energy(*st.s), f * V, 1e-14 * std::abs(V));
    const TaskVector acc = rs.task_vector(3.0), v = rs.velocity();
    m->regressor(*st.s, st.xdot, acc, v, Y);
    scaled->regressor(*st.s, st.xdot, acc, v, Ys);
    EXPECT_LT(rel_err(TaskVector(Ys * scaled->theta()), TaskVector(f * (Y * m->theta()))), 1e-13);
  }
}

// The payload goes to the platform's mass alone, and the moving mass grows by it.
TEST_P(MachineParameters, WithPayloadAddsToThePlatformMassAlone) {
  const MachinePtr m = machine();
  const double kg = 0.75;
  const MachinePtr loaded = m->with_payload(kg);
  const ParameterSet &p = m->parameters(), &q = loaded->parameters();
  const std::size_t ip = p.index(m->platform_mass_parameter());
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i == ip) {
      EXPECT_EQ(q.at(i), p.at(i) + kg);
    } else {
      EXPECT_EQ(q.at(i), p.at(i)) << p.specs()[i].name;
    }
  }
  const double M0 = m->moving_mass(p, 0.0);
  EXPECT_GT(M0, p.at(ip));  // the platform and every other moving body
  EXPECT_NEAR(m->moving_mass(q, 0.0), M0 + kg, 1e-14 * M0);
  EXPECT_NEAR(m->moving_mass(p, kg), M0 + kg, 1e-14 * M0);
  EXPECT_NEAR(loaded->moving_mass(q, 0.0), M0 + kg, 1e-14 * M0);
  // A sum of masses: linear in them.
  EXPECT_NEAR(m->moving_mass(m->with_masses_scaled(2.0)->parameters(), 0.0), 2 * M0, 1e-14 * M0);
  // Its inertia goes to the platform's moments alone, where the platform turns; elsewhere it is
  // refused (nothing would hold it).
  const std::vector<std::string> moments = m->platform_inertia_parameters();
  if (moments.empty()) {
    EXPECT_THROW((void)m->with_payload(kg, 0.05), ParameterError);
  } else {
    const ParameterSet r = m->with_payload(kg, 0.05)->parameters();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const bool moment =
          std::find(moments.begin(), moments.end(), p.specs()[i].name) != moments.end();
      EXPECT_EQ(r.at(i), moment ? p.at(i) + kg * 0.05 * 0.05 : q.at(i)) << p.specs()[i].name;
    }
  }
}

// Machines of different types never mix: a kinematic state or a model of one is refused by the
// other's consumers (require_same_type, naming both types), for every pair of registered types.
TEST(MachineRegistry, MachinesOfDifferentTypesAreRefusedTogether) {
  const std::vector<std::string> names = testing::machine_names();
  std::set<std::string> unique(names.begin(), names.end());
  EXPECT_EQ(unique.size(), names.size()) << "a machine type is registered twice";
  for (const std::string& a : names)
    for (const std::string& b : names) {
      const MachinePtr ma = default_machine(a), mb = default_machine(b);
      if (a == b) {
        EXPECT_NO_THROW(require_same_type(*ma, *mb->with_masses_scaled(2.0), "test"));
        continue;
      }
      try {
        require_same_type(*ma, *mb, "test");
        ADD_FAILURE() << a << " and " << b << " accepted as one type";
      } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("'" + a + "'"), std::string::npos) << what;
        EXPECT_NE(what.find("'" + b + "'"), std::string::npos) << what;
      }
    }
}

INSTANTIATE_TEST_SUITE_P(Registered, MachineParameters,
                         ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
