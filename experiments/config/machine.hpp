// The machine of a configuration file: its [machine] type and that machine's parameters.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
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

// The machine type `root` names ([machine] type, "prc3" by default), unchecked.
std::string machine_type_of(const TomlTable& root);
// Where a command writes when its output is not given: results/<machine type>/<leaf>, the
// machine's own results folder (docs/ARCHITECTURE.md); `given` when it is not empty.
std::string default_output(const std::string& given, const std::string& machine_type,
                           std::string_view leaf);

// The machine type a configuration's text names ([machine] type, "prc3" by default): what a
// figure or a report section checks a run's data against (run.json's config.text). nullopt when
// the text does not parse.
std::optional<std::string> machine_type_of_config(std::string_view toml_text);
// The same from a run.json's record; nullopt when it has no configuration text.
std::optional<std::string> machine_type_of_run(const nlohmann::json& run);

}  // namespace pkmlab
