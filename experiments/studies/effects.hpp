// What each effect of the realistic machine does (pkmlab effects; docs/MODEL.md section 7.6):
// the Table-2 rows of a configuration run on
//   ideal      the paper's loop (continuous control, no effect),
//   sampled    sampled-data control alone (zero-order hold at simulation.control_rate_hz), when
//              the configuration samples,
//   <effect>   each [effects.*] effect alone (config/effects.hpp, in its order), on the ideal
//              loop; sampled sensing, which needs it, on the sampled loop,
//   realistic  everything the configuration has on (what pkmlab table2 runs on it),
// each case's Table 2 under <out>/<case>/ (as pkmlab table2 writes it), effects.csv and .json
// (every case and row side by side) and one figure per case but the ideal,
// <out>/figures/effect_<case>.png/.pdf: each controller's |e| with that case beside the ideal,
// on the same axes.
//
// [effects_study] (optional): rows (default: table2.rows), uncertainty_factors (default [0.8]);
// the figures show the first factor.
#pragma once

#include <memory>
#include <string>

#include "experiments/config/toml.hpp"

namespace pkmlab {

struct EffectsStudyResult {
  int runs = 0, failures = 0;
};

class Table2Study;

class EffectsStudy {
 public:
  // Reads the configuration and builds every case's study (refusing a configuration with no
  // effect on, or a bad key, before anything runs or is written); finishes the document.
  EffectsStudy(const TomlTable& root, std::string config_file);
  ~EffectsStudy();
  // Runs every case and writes the files under out_dir (run.json last).
  EffectsStudyResult run(const std::string& out_dir, const std::string& command_line) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pkmlab
