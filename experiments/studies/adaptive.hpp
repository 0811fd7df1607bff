// Slotine-Li adaptive control along the machine's trajectory (docs/MODEL.md section 8.1): for
// every uncertainty factor and plant of [adaptive], the run with its forced response (theta^
// held during the lead) and Table-2 metrics, theta^(t) against the true lumped theta (the true
// masses at the model's w), and the figures of the error and of theta^ against time with the
// true values marked. Reads [controllers.<adaptive.controller>], [adaptive] (factors, plants)
// and the simulation sections; writes <results>/adaptive/ (adaptive.json, timeseries/*.csv,
// run.json) and figures/adaptive_error_*, adaptive_theta_*.
#pragma once

#include <string>

#include "experiments/config/toml.hpp"

namespace pkmlab {

// Finishes `root` before anything runs. Returns the summary for the terminal; throws Error when
// a loop fails (nothing written).
std::string run_adaptive_study(const TomlTable& root, const std::string& config_file,
                               const std::string& results, const std::string& command_line);

}  // namespace pkmlab
