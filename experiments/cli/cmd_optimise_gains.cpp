// pkmlab optimise-gains --controller NAME (experiments/studies/gains_study.hpp).
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/gains_study.hpp"

namespace pkmlab {

int run_optimise_gains(const OptimiseGainsOptions& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  check_file_name("--controller", opt.controller);
  const std::string results = default_output(opt.results, machine_type_of(root), "");
  OutputSession session(results, "optimise-gains-" + opt.controller, command_line);
  const GainsStudyResult r =
      run_gains_study(root, opt.config, opt.controller, results, command_line);
  session.commit();
  fmt::print("{}", r.summary);
  if (!r.feasible) {
    fmt::print(stderr, "pkmlab: optimise-gains {}: no feasible point (exit {})\n", opt.controller,
               kExitNoFeasiblePoint);
    return kExitNoFeasiblePoint;
  }
  return 0;
}

}  // namespace pkmlab
