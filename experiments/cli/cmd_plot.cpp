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

namespace pkmlab {

namespace {

struct FigureSpec {
  const char* name;
  const char* series;  // <the machine's results>/table2/timeseries/<series>.csv
  const char* title;
  const char* machine;  // the machine type the figure is of: its data must be that machine's
};
constexpr FigureSpec kFigures[] = {
    {"fig9", "idc_0.8", "Fig. 9: IDC, model masses x 0.8", "prc3"},
    {"fig11", "ridc1_0.8", "Fig. 11: RIDC(1), model masses x 0.8", "prc3"},
    {"fig12", "ridc2_0.8", "Fig. 12: RIDC(2), model masses x 0.8", "prc3"},
    {"fig14", "pbrc_0.8", "Fig. 14: PBRC, model masses x 0.8", "prc3"},
    // The Delta's (docs/MODEL.md section 6).
    {"delta_idc", "idc_0.8", "Delta, D1: IDC, model masses x 0.8", "delta"},
    {"delta_ridc", "ridc_bounds_0.8", "Delta, D1: RIDC(bounds), model masses x 0.8", "delta"},
    {"delta_pbrc", "pbrc_0.8", "Delta, D1: PBRC, model masses x 0.8", "delta"},
    {"delta_pd", "pd_0.8", "Delta, D1: PD+G, model masses x 0.8", "delta"},
};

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
  for (const auto& f : kFigures) {
    if (opt.figure != f.name) continue;
    const fs::path results = default_output(opt.results, f.machine, "");
    const fs::path table2 = results / "table2";
    const std::string machine = recorded_machine(table2);
    if (machine != f.machine)
      throw Error(
          fmt::format("--figure {} is of the {} machine, but '{}' holds a Table 2 of the {} "
                      "machine (its run.json); give the results folder of a {} run",
                      f.name, f.machine, table2.string(), machine, f.machine));
    // The effort's unit from the machine's joints (N on slides, N m on rotors).
    const bool torques = default_machine(machine)->joints().front().force_unit == "N m";
    const fs::path csv = table2 / "timeseries" / (std::string(f.series) + ".csv");
    const fs::path out = results / "figures" / f.name;
    OutputSession session(results.string(), std::string("plot-") + f.name, command_line);
    plot_tracking_figure(csv.string(), out.string(), f.title, {}, torques);
    session.commit();
    fmt::print("wrote {}.png and {}.pdf\n", out.string(), out.string());
    return 0;
  }
  std::string names;
  for (const auto& f : kFigures) names += std::string(names.empty() ? "" : ", ") + f.name;
  throw Error(fmt::format("--figure {}: unknown figure; known: {}", opt.figure, names));
}

}  // namespace pkmlab
