// pkmlab plot: the paper's figures from the result files.
#include <fmt/core.h>

#include <filesystem>

#include "core/errors.hpp"
#include "core/machines/registry.hpp"
#include "experiments/cli/commands.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/plots/plot.hpp"
#include "experiments/plots/tracking_figures.hpp"

namespace pkmlab {

namespace {

// The machine the Table 2 under `results` was run on, from its run.json's configuration.
std::string recorded_machine(const std::filesystem::path& table2_dir) {
  const std::string path = (table2_dir / "run.json").string();
  const std::optional<nlohmann::json> run = read_json_input_if_present(path);
  if (!run) throw Error("cannot open '" + path + "': " + os_reason(ENOENT));
  const std::optional<std::string> type = machine_type_of_run(*run);
  if (!type) throw Error(path + ": records no configuration, so no machine to check the figure by");
  return *type;
}

}  // namespace

int run_plot(const PlotOptions& opt, const std::string& command_line) {
  namespace fs = std::filesystem;
  for (const TrackingFigure& f : kTrackingFigures) {
    if (opt.figure != f.name) continue;
    const fs::path results = default_output(opt.results, f.machine, "");
    const fs::path table2 = results / "table2";
    const std::string machine = recorded_machine(table2);
    if (machine != f.machine)
      throw Error(
          fmt::format("--figure {} is of the {} machine, but '{}' holds a Table 2 of the {} "
                      "machine (its run.json); give the results folder of a {} run",
                      f.name, f.machine, table2.string(), machine, f.machine));
    // The panels from the machine's task space and joints (N on slides, N m on rotors).
    const MachinePtr m = default_machine(machine);
    const fs::path csv = table2 / "timeseries" / (std::string(f.series) + ".csv");
    const fs::path out = results / "figures" / f.name;
    OutputSession session(results.string(), std::string("plot-") + f.name, command_line);
    plot_tracking_figure(csv.string(), out.string(), f.title, m->task_space(), m->joints());
    session.commit();
    fmt::print("wrote {}.png and {}.pdf\n", out.string(), out.string());
    return 0;
  }
  std::string names;
  for (const TrackingFigure& f : kTrackingFigures)
    names += std::string(names.empty() ? "" : ", ") + f.name;
  throw Error(fmt::format("--figure {}: unknown figure; known: {}", opt.figure, names));
}

}  // namespace pkmlab
