// pkmlab identify (experiments/studies/identify.hpp).
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/identify.hpp"

namespace pkmlab {

int run_identify(const IdentifyOptions& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  OutputSession session(opt.results, "identify", command_line);
  const std::string summary = run_identify_study(root, opt.config, opt.results, command_line);
  session.commit();
  fmt::print("{}", summary);
  return 0;
}

}  // namespace pkmlab
