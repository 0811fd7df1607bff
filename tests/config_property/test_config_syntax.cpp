// The TOML reader's syntax errors name their field (issue 10; beside the property test).
#include <gtest/gtest.h>

#include <string>

#include "core/errors.hpp"
#include "experiments/config/toml.hpp"

namespace pkmlab {
namespace {

// A value the TOML parser itself refuses (an integer beyond 64 bits) names its field: the
// syntax error is reported at the key of its line, inside an inline table or an array too.
TEST(ConfigProperty, SyntaxErrorInAValueNamesItsField) {
  auto field_of = [](const std::string& text) {
    try {
      (void)TomlTable::parse(text, "t.toml");
    } catch (const ConfigError& e) {
      return e.field();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(field_of("[simulation]\nt_end = 99999999999999999999\n"), "simulation.t_end");
  EXPECT_EQ(field_of("seed = 99999999999999999999\n"), "seed");
  EXPECT_EQ(field_of("[o]\nlocal = { algorithm = \"a,b\", xtol_abs = 99999999999999999999 }\n"),
            "o.local.xtol_abs");
  EXPECT_EQ(field_of("[[rows]]\nf = [0.8, 99999999999999999999]\n"), "rows.f");
  EXPECT_EQ(field_of("[a]\nb = 1\n[c\n"), "");  // a broken header: no field
}

}  // namespace
}  // namespace pkmlab
