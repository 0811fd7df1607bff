// `pkmlab identify` (docs/MODEL.md section 8.2): the rigid-body prototype's base parameters from
// its joint data (positions sampled, optionally noisy and quantised; forces, optionally noisy)
// along the machine's trajectory (Eq. 21, D1) and along an optimised excitation ([excitation],
// studies/excitation.hpp), against their true values (studies/identify_base.hpp: exact
// recovery, the filter's bias, the spread over noise seeds beside the predicted SDs, the
// physical-consistency checks); the lumped model's theta as a model reduction (its projection on
// noise-free exact data, the noisy estimates against it, its residual, its prediction error on
// the other motion); the best lumped w in closed form beside the validation's NLopt w* when
// <results>/optimisation/w.json exists. Writes <results>/identification/ (identification.json,
// excitation.csv, run.json) and figures excitation_trajectory, convergence_excitation.
#pragma once

#include <string>

#include "experiments/config/toml.hpp"

namespace pkmlab {

std::string run_identify_study(const TomlTable& root, const std::string& config_file,
                               const std::string& results, const std::string& command_line);

}  // namespace pkmlab
