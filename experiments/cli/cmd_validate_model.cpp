// pkmlab validate-model: the paper's model validation (Section 3.3, Figs. 4-6) and the mass
// distribution factor w by NLopt (experiments/studies/validation_study.hpp).
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/validation_study.hpp"

namespace pkmlab {

int run_validate_model(const ValidateModelOptions& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  const MachineConfig cfg = read_machine_config(root);
  const ValidationSettings set = read_validation_settings(root);
  root.finish();
  const RunInfo info{command_line, opt.config, std::string(root.source_text()), set.seed};
  OutputSession session(opt.results, "validate-model", command_line);
  const std::string summary = run_validation_study(cfg.machine, set, opt.results, info);
  session.commit();
  fmt::print("{}", summary);
  return 0;
}

}  // namespace pkmlab
