// REPORT.md: w for control across the workspace (docs/MODEL.md section 8.4), from
// workspace_w/ under the results folder and under results/delta/.
#include <fmt/core.h>

#include <filesystem>

#include "experiments/io/csv_read.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

void one_machine(std::ostream& md, const fs::path& root, const std::string& link,
                 const std::string& heading) {
  const auto w = read_json(root / "workspace_w" / "workspace_w.json");
  if (!w) return;
  const auto run = read_json(root / "workspace_w" / "run.json");
  const auto& j = *w;
  md << heading << "\n\n";
  if (run)
    md << fmt::format("`{}` (configuration `{}`).\n\n", run->at("command").get<std::string>(),
                      run->at("config").at("file").get<std::string>());
  const auto& r = j.at("robust");
  const auto& p = j.at("paper_w");
  md << fmt::format(
      "{} {}s of radius {} m (centres on a grid about home, speeds {} m/s), {} on the {} plant, "
      "masses x {}; e_max on {} values of w per trajectory, w* per trajectory by NLopt from its "
      "best grid point; {} closed-loop runs.\n\n",
      j.at("trajectories").get<int>(), j.at("trajectory").get<std::string>(),
      j.at("radius_m").get<double>(), j.at("speeds_m_s").dump(),
      j.at("controller").get<std::string>(), j.at("plant").get<std::string>(),
      j.at("uncertainty_factor").get<double>(), j.at("grid_points").get<int>(),
      j.at("closed_loop_runs").get<long>());
  md << "| quantity | w | worst e_max (mm) | mean e_max (mm) |\n|---|---|---|---|\n";
  md << fmt::format("| robust w (worst, then mean within {} %) | {:.4f} | {:.4f} | {:.4f} |\n",
                    100 * r.at("tolerance").get<double>(), r.at("w").get<double>(),
                    r.at("worst_e_max_mm").get<double>(), r.at("mean_e_max_mm").get<double>());
  md << fmt::format("| w minimising the worst e_max | {:.4f} | {:.4f} | |\n",
                    r.at("w_minimising_worst").get<double>(),
                    r.at("min_worst_e_max_mm").get<double>());
  md << fmt::format("| the model's configured w | {} | {:.4f} | {:.4f} |\n\n",
                    p.at("w").get<double>(), p.at("worst_e_max_mm").get<double>(),
                    p.at("mean_e_max_mm").get<double>());
  const fs::path tcsv = root / "workspace_w" / "trajectories.csv";
  if (fs::exists(tcsv)) {
    register_input(tcsv.string());
    const CsvTable t = read_csv(tcsv.string());
    const auto col = [&](const char* name) -> const std::vector<double>& { return t.column(name); };
    md << "| # | centre (mm) | speed (m/s) | w* | e_max at w* (mm) |\n|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < t.rows(); ++k)
      md << fmt::format("| {} | ({:.0f}, {:.0f}, {:.0f}) | {} | {:.4f} | {:.4f} |\n", k,
                        1e3 * col("centre_x")[k], 1e3 * col("centre_y")[k],
                        1e3 * col("centre_z")[k], col("speed_m_s")[k], col("w_star")[k],
                        col("e_max_mm_at_w_star")[k]);
    md << "\n";
  }
  for (const char* f : {"fig15_workspace", "w_star_map"})
    if (fs::exists(root / "figures" / (std::string(f) + ".png")))
      md << fmt::format("![{0}]({1}figures/{0}.png)\n", f, link);
  md << "\n";
}

}  // namespace

void workspace(std::ostream& md, const fs::path& results) {
  if (!fs::exists(results / "workspace_w" / "workspace_w.json") &&
      !fs::exists(results / "delta" / "workspace_w" / "workspace_w.json"))
    return;
  md << "## w for control across the workspace (Fig. 15 over a set of trajectories)\n\n";
  one_machine(md, results, "", "### 3-PRC");
  one_machine(md, results / "delta", "delta/", "### Delta");
}

}  // namespace pkmlab::report
