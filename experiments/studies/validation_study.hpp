// The model validation study (the paper's Section 3.3, Figs. 4-6) and the mass distribution
// factor w by NLopt, for a common w and for one w per leg, and the prototype's centre-of-mass
// fraction that would give the paper's w*: settings from a configuration file, then every file
// (model_validation/deviation/, optimisation/w.json, w_per_leg.json, w/, figures).
#pragma once

#include <cstdint>
#include <string>

#include "core/machine.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/io/files.hpp"
#include "experiments/studies/validation.hpp"

namespace pkmlab {

struct ValidationSettings {
  double rate_hz = 1000.0;
  double fig4_w = 0.5;
  int fig5_points = 101;
  double target_w = 0.58;
  std::string target_label = "paper's w";  // how Fig. 5 marks target_w
  double com_tolerance = 1e-6;
  bool com_search = true;
  std::uint64_t seed = 2009;
  DeviationScale scale = DeviationScale::Instantaneous;  // [validation] deviation_scale
  WSearch common[2], per_leg[2];                         // indexed by WCriterion (MaxAbs, Rms)
};

// [validation], [optimise_w] and [optimise_w_per_leg] (every key optional).
ValidationSettings read_validation_settings(const TomlTable& root);

// Computes everything first (a failure writes nothing), then writes the files under `results`.
// Returns the summary for the terminal.
std::string run_validation_study(const MachinePtr& machine, const ValidationSettings& settings,
                                 const std::string& results, const RunInfo& info);

}  // namespace pkmlab
