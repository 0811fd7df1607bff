// pkmlab table2: the rows of the paper's Table 2 (plus the PD baseline) for every uncertainty
// factor (experiments/studies/table2.hpp).
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/table2.hpp"

namespace pkmlab {

int run_table2(const Table2Options& opt, const std::string& command_line) {
  const TomlTable root = TomlTable::load(opt.config);
  SimulationConfig cfg = read_simulation_config(root);
  if (opt.plant) set_plant(cfg, *opt.plant, "--plant");
  const Table2Study study(root, cfg);
  root.finish();
  const RunInfo info = run_info(command_line, opt.config, root, std::nullopt);
  const std::string out =
      default_output(opt.out_dir, machine_type_of(root), Table2Options::kDefaultLeaf);
  OutputSession session(out, "table2", command_line);
  const ConvergenceLimits limits;
  const int failures = study.run(out, info, nullptr, opt.convergence ? &limits : nullptr);
  session.commit();
  fmt::print("wrote {}/table2.csv, table2.md, table2.json, timeseries/, metrics/{}\n", out,
             opt.convergence ? ", convergence.md, convergence.json" : "");
  if (failures > 0) {
    fmt::print(stderr, "pkmlab: {} of {} closed loops failed (marked failed in the outputs)\n",
               failures, study.jobs().size());
    return kExitClosedLoopFailed;
  }
  return 0;
}

}  // namespace pkmlab
