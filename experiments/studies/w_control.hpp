// w for control (the paper's Fig. 15): PBRC's e_max and e_tol against its model's w, and the w
// minimising a Table-2 metric by NLopt, each evaluation a closed-loop run with its forced
// response. Reads [controller], [uncertainty], [fig15] and [optimise] of the configuration;
// writes optimisation/w_control.json, optimisation/w_control/ and figures fig15,
// convergence_w_control under `results`.
#pragma once

#include <string>

#include "experiments/config/toml.hpp"

namespace pkmlab {

// Finishes `root` before anything runs. Returns the summary for the terminal.
std::string run_w_control_study(const TomlTable& root, const std::string& config_file,
                                const std::string& results, const std::string& command_line);

}  // namespace pkmlab
