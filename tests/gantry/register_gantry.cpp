// Compiled into a test binary: registers the test-only gantry before the binary's test lists
// are built (gtest evaluates ValuesIn(machine_names()) at InitGoogleTest), so that the generic
// tests run on it through the public registration call alone.
#include "tests/gantry/gantry.hpp"

namespace {
const bool kGantryRegistered = [] {
  pkmlab::testing::gantry::register_gantry();
  return true;
}();
}  // namespace
