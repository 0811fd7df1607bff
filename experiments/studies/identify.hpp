// `pkmlab identify` (docs/MODEL.md section 8.2): the simplified model's theta from joint data of
// the prototype plant (positions sampled, optionally noisy and quantised; forces, optionally
// noisy) along the machine's trajectory (Eq. 21, D1) and along an optimised excitation
// ([excitation], studies/excitation.hpp): least squares and weighted least squares on the
// regressor, the condition numbers, standard deviations, base parameters, the estimate beside
// the true lumped values, the w each component implies given the true masses, and the best
// lumped w (the model validation's RMS criterion, in closed form) beside the validation's NLopt
// w* when results/optimisation/w.json exists. Writes <results>/identification/
// (identification.json, excitation.csv, run.json) and figures excitation_trajectory,
// convergence_excitation.
#pragma once

#include <string>

#include "experiments/config/toml.hpp"

namespace pkmlab {

std::string run_identify_study(const TomlTable& root, const std::string& config_file,
                               const std::string& results, const std::string& command_line);

}  // namespace pkmlab
