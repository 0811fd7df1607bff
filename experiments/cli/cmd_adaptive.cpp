// pkmlab adaptive (experiments/studies/adaptive.hpp).
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/adaptive.hpp"

namespace pkmlab {

int run_adaptive(const AdaptiveOptions& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  OutputSession session(opt.results, "adaptive", command_line);
  const std::string summary = run_adaptive_study(root, opt.config, opt.results, command_line);
  session.commit();
  fmt::print("{}", summary);
  return 0;
}

}  // namespace pkmlab
