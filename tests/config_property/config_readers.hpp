// The validate-only path of each command for the configuration property test: what the
// command reads and builds from a configuration before anything runs or is written.
#pragma once

#include <set>
#include <string>

namespace pkmlab::config_property {

// How a configuration file is read: by the command that uses it (experiments/cli/cmd_*.cpp,
// experiments/studies/*).
enum class Reader {
  Machine,     // kinematics, inverse-dynamics, crosscheck, draw: load_machine_config
  Simulate,    // simulate
  Table2,      // table2
  MonteCarlo,  // montecarlo
  Validation,  // validate-model
  Adaptive,    // adaptive (its reading phase, as studies/adaptive.cpp)
  WControl,    // optimise-w-control (its reading phase, as studies/w_control.cpp)
  WorkspaceW,  // workspace-w (its reading phase, read_workspace_w_config)
  Common,      // identify, optimise-gains: the shared sections only
};

// The sections the Common reader covers (the study-specific ones are read inside the studies'
// run functions, which also run the simulations).
extern const std::set<std::string> kCommonSections;

// The reader of a shipped configuration, by its file's stem ("table2", "delta_gains", ...).
Reader reader_of(const std::string& stem);

// Reads, validates and builds the run as the file's command does; throws as it would.
void validate(Reader reader, const std::string& text, const std::string& name);

}  // namespace pkmlab::config_property
