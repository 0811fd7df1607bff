// The study commands (commands.hpp, StudyCommand): validate-model, optimise-w-control, adaptive,
// identify, workspace-w, each a study function run under one output session.
#include <fmt/core.h>

#include <algorithm>

#include "core/machines/registry.hpp"
#include "experiments/cli/commands.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/adaptive.hpp"
#include "experiments/studies/identify.hpp"
#include "experiments/studies/validation_study.hpp"
#include "experiments/studies/w_control.hpp"
#include "experiments/studies/workspace_w.hpp"

namespace pkmlab {

// The paper's model validation (Section 3.3, Figs. 4-6) and the mass distribution factor w by
// NLopt (experiments/studies/validation_study.hpp).
std::string run_validate_model_study(const TomlTable& root, const std::string& config_file,
                                     const std::string& results, const std::string& command_line) {
  const MachineConfig cfg = read_machine_config(root);
  const ValidationSettings set = read_validation_settings(root);
  root.finish();
  const RunInfo info = run_info(command_line, config_file, root, set.seed);
  return run_validation_study(cfg.machine, set, results, info);
}

const std::vector<StudyCommand>& study_commands() {
  static const std::vector<StudyCommand> c = {
      {"validate-model",
       "Model validation (Figs. 4-6): the simplified model's force deviation from the prototype "
       "along Eq. 21, and the mass factor w by NLopt (common and per leg)",
       "experiments/configs/model_validation.toml", "Validation file (TOML)",
       &run_validate_model_study},
      {"optimise-w-control",
       "Fig. 15 (PBRC's e_max and e_tol against its model's w) and the w minimising e_max "
       "(NLopt)",
       "experiments/configs/optimise_w_control.toml", "Experiment file (TOML)",
       &run_w_control_study},
      {"adaptive",
       "Slotine-Li adaptive control along the machine's trajectory: metrics, theta^(t) against "
       "the true lumped values, figures",
       "experiments/configs/adaptive.toml", "Experiment file (TOML)", &run_adaptive_study},
      {"identify",
       "Identify the model's parameters theta from joint data of the prototype (least squares "
       "on the regressor), on the machine's trajectory and on an optimised excitation",
       "experiments/configs/identify.toml", "Identification file (TOML)", &run_identify_study},
      {"workspace-w",
       "Fig. 15 over trajectories spread over the workspace: w* per trajectory and one robust w "
       "(NLopt), with a map of w*",
       "experiments/configs/workspace_w.toml", "Experiment file (TOML)", &run_workspace_w_study,
       false},
  };
  return c;
}

int run_study(const StudyCommand& command, const StudyOptions& opt,
              const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  const std::string type = machine_type_of(root);
  const auto& types = machine_types();
  const bool known =
      std::any_of(types.begin(), types.end(), [&](const MachineType& t) { return t.name == type; });
  // (An unknown type: the study's own reading of [machine] names it.)
  if (!command.orientation && known && default_machine(type)->task_space().has_orientation())
    throw root.error_at_path(
        "machine.type", type,
        fmt::format("{} handles machines whose task space is R^3 (translations) so far; this "
                    "machine has orientation in its task space",
                    command.name));
  const std::string results = default_output(opt.results, type, "");
  OutputSession session(results, command.name, command_line);
  const std::string summary = command.study(root, opt.config, results, command_line);
  session.commit();
  fmt::print("{}", summary);
  return 0;
}

}  // namespace pkmlab
