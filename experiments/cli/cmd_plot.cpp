// pkmlab plot: the paper's figures from the result files.
#include <fmt/core.h>

#include <filesystem>

#include "core/errors.hpp"
#include "experiments/cli/commands.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/plots/plot.hpp"

namespace pkmlab {

namespace {
struct FigureSpec {
  const char* name;
  const char* series;  // table2/timeseries/<series>.csv
  const char* title;
  bool torques;  // revolute joints: torques in N m
};
constexpr FigureSpec kFigures[] = {
    {"fig9", "idc_0.8", "Fig. 9: IDC, model masses x 0.8", false},
    {"fig11", "ridc1_0.8", "Fig. 11: RIDC(1), model masses x 0.8", false},
    {"fig12", "ridc2_0.8", "Fig. 12: RIDC(2), model masses x 0.8", false},
    {"fig14", "pbrc_0.8", "Fig. 14: PBRC, model masses x 0.8", false},
    // The Delta's (docs/MODEL.md section 6), from its results folder (results/delta).
    {"delta_idc", "idc_0.8", "Delta, D1: IDC, model masses x 0.8", true},
    {"delta_ridc", "ridc_bounds_0.8", "Delta, D1: RIDC(bounds), model masses x 0.8", true},
    {"delta_pbrc", "pbrc_0.8", "Delta, D1: PBRC, model masses x 0.8", true},
    {"delta_pd", "pd_0.8", "Delta, D1: PD+G, model masses x 0.8", true},
};
}  // namespace

int run_plot(const PlotOptions& opt, const std::string& command_line) {
  namespace fs = std::filesystem;
  for (const auto& f : kFigures) {
    if (opt.figure != f.name) continue;
    const fs::path csv =
        fs::path(opt.results) / "table2" / "timeseries" / (std::string(f.series) + ".csv");
    const fs::path out = fs::path(opt.results) / "figures" / f.name;
    OutputSession session(opt.results, std::string("plot-") + f.name, command_line);
    plot_tracking_figure(csv.string(), out.string(), f.title, {}, f.torques);
    session.commit();
    fmt::print("wrote {}.png and {}.pdf\n", out.string(), out.string());
    return 0;
  }
  std::string names;
  for (const auto& f : kFigures) names += std::string(names.empty() ? "" : ", ") + f.name;
  throw Error(fmt::format("--figure {}: unknown figure; known: {}", opt.figure, names));
}

}  // namespace pkmlab
