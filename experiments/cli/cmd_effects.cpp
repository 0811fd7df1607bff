// pkmlab effects: the realistic machine one effect at a time (experiments/studies/effects.hpp).
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/effects.hpp"

namespace pkmlab {

int run_effects(const EffectsOptions& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  const EffectsStudy study(root, opt.config);  // everything checked before anything is written
  const std::string out =
      default_output(opt.out_dir, machine_type_of(root), EffectsOptions::kDefaultLeaf);
  OutputSession session(out, "effects", command_line);
  const EffectsStudyResult r = study.run(out, command_line);
  session.commit();
  fmt::print("wrote {}/effects.csv, effects.json, <case>/ and figures/effect_*: {} closed loops\n",
             out, r.runs);
  if (r.failures > 0) {
    fmt::print(stderr, "pkmlab: {} of {} closed loops failed (marked failed in the outputs)\n",
               r.failures, r.runs);
    return kExitClosedLoopFailed;
  }
  return 0;
}

}  // namespace pkmlab
