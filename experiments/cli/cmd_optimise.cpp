// pkmlab optimise-w-control (experiments/studies/w_control.hpp) and
// pkmlab optimise-gains --controller NAME (experiments/studies/gains_study.hpp).
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/studies/gains_study.hpp"
#include "experiments/studies/w_control.hpp"

namespace pkmlab {

int run_optimise_w_control(const OptimiseWControlOptions& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  fmt::print("{}", run_w_control_study(root, opt.config, opt.results, command_line));
  return 0;
}

int run_optimise_gains(const OptimiseGainsOptions& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  fmt::print("{}",
             run_gains_study(root, opt.config, opt.controller, opt.results, command_line));
  return 0;
}

}  // namespace pkmlab
