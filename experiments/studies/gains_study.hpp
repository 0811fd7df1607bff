// A controller's gains by NLopt (studies/gains.hpp) as a configuration file describes the
// problem: [optimise_gains] (the machine's limits, the objective, the problems) and its
// [optimise_gains.<name>] problem; writes optimisation/gains_<name>.json, its history and the
// convergence figure under `results`.
#pragma once

#include <string>

#include "experiments/config/toml.hpp"

namespace pkmlab {

struct GainsStudyResult {
  std::string summary;    // for the terminal
  bool feasible = false;  // whether any evaluation met every constraint
};

// `controller` names a problem of optimise_gains.controllers. Finishes `root` before anything
// runs.
GainsStudyResult run_gains_study(const TomlTable& root, const std::string& config_file,
                                 const std::string& controller, const std::string& results,
                                 const std::string& command_line);

}  // namespace pkmlab
