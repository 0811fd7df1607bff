// pkmlab workspace-w (experiments/studies/workspace_w.hpp).
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/workspace_w.hpp"

namespace pkmlab {

int run_workspace_w(const WorkspaceWOptions& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  OutputSession session(opt.results, "workspace-w", command_line);
  const std::string summary = run_workspace_w_study(root, opt.config, opt.results, command_line);
  session.commit();
  fmt::print("{}", summary);
  return 0;
}

}  // namespace pkmlab
