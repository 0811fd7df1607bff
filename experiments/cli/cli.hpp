// The pkmlab command line as a function: `pkmlab`'s main() calls it, and so may a user's program
// that registers its own machines and controllers first (register_machine, register_controller)
// and then offers every pkmlab command on them.
#pragma once

namespace pkmlab {

// Parses argv as the pkmlab command does and runs the command; returns the exit code.
int cli_main(int argc, char** argv);

}  // namespace pkmlab
