// The machine of a configuration file: its [machine] type and that machine's parameters.
#pragma once

#include <string>
#include <string_view>

#include "core/machine.hpp"
#include "experiments/config/toml.hpp"

namespace pkmlab {

// The machine as a configuration file describes it: [machine] type (default "prc3", the paper's
// 3-PRC) and that machine's parameters (core/machines/<type>/: for the 3-PRC [machine],
// [masses], [prototype] and [model], Table 1 by default).
struct MachineConfig {
  std::string type = "prc3";
  MachinePtr machine;  // validated
  std::string source_file;
};

// Reads the machine's type and parameters from `root` (every key optional, defaults from the
// machine's specs), then builds the machine (physical validation), reporting a ParameterError as
// a ConfigError at the offending field. Does not call root.finish(): a larger configuration reads
// its own sections, then finishes.
MachineConfig read_machine_config(const TomlTable& root);

// A whole file that holds only these sections (anything else is an unknown key).
MachineConfig load_machine_config(const std::string& path);
MachineConfig parse_machine_config(std::string_view toml_text, const std::string& name);

}  // namespace pkmlab
