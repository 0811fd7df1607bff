// The pkmlab program with the test-only gantry and controller registered through the public
// calls alone (register_machine, register_controller), as a user's own program would: every
// command then runs on them (tests/gantry/CMakeLists.txt runs simulate and table2).
#include "experiments/cli/cli.hpp"
#include "experiments/config/controller_registry.hpp"
#include "tests/controllers/test_only_controller.hpp"
#include "tests/gantry/gantry.hpp"

int main(int argc, char** argv) {
  pkmlab::testing::gantry::register_gantry();
  pkmlab::register_controller(
      pkmlab::controller_type<pkmlab::testing::TestPdController>("test_pd"));
  return pkmlab::cli_main(argc, argv);
}
