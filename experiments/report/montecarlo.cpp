// REPORT.md: the Monte-Carlo studies under <machine>/montecarlo/ (pkmlab montecarlo).
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

void montecarlo_study(std::ostream& md, const fs::path& dir, const std::string& link) {
  const auto text = read_text(dir / "summary.md");
  const auto run = read_json(dir / "run.json");
  if (!text) return;
  if (run)
    md << fmt::format(
        "Produced by `{}` (configuration `{}`, seed {}; per-trial rows in "
        "`{}trials.csv`).\n\n",
        run->at("command").get<std::string>(), run->at("config").at("file").get<std::string>(),
        run->contains("seed") ? run->at("seed").dump() : "?", link);
  // The summary's headings one level down: below the machine's subsection that shows it.
  std::istringstream lines(*text);
  for (std::string line; std::getline(lines, line);)
    md << (line.rfind('#', 0) == 0 ? "#" : "") << line << '\n';
  figure_links(md, dir, {"emax_distribution", "emax_vs_mass_error"}, link);
  md << "\n";
  const auto timing = read_json(dir / "timing.json");
  if (timing) {
    // The run's duration, as its configuration states it.
    const std::optional<double> t_end =
        run ? config_number(*run, "simulation.t_end") : std::optional<double>();
    md << fmt::format(
        "Throughput of this run (wall clock, not reproducible): {:.1f} trials/s on {} rank(s) "
        "x {} thread(s), {:.1f} closed loops/s per core (a closed loop = the {} run plus its "
        "forced response).\n\n",
        timing->at("trials_per_s").get<double>(), timing->at("ranks").get<int>(),
        timing->at("threads_per_rank").get<int>(),
        timing->at("closed_loops_per_s_per_core").get<double>(),
        t_end ? fmt::format("{} s", *t_end) : std::string("whole"));
  }
}

void montecarlo(std::ostream& md, const MachineResults& m) {
  const fs::path root = m.root / "montecarlo";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return;
  std::vector<fs::path> studies;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (e.is_directory() && fs::exists(e.path() / "summary.md")) studies.push_back(e.path());
  if (studies.empty()) return;
  std::sort(studies.begin(), studies.end());
  md << "### Monte-Carlo studies: the distribution behind Table 2\n\n";
  md << fmt::format(
      "{} tests one uncertainty case{}. `pkmlab montecarlo` draws the machine that was built "
      "instead: trial k's true masses, payload and the other quantities of the study file come "
      "from counter-based random streams keyed by (seed, k) alone, so the per-trial CSV is the "
      "same bytes for any number of threads or MPI ranks, and any trial can be replayed alone "
      "(`--replay K`).\n\n",
      paper_reference(m) ? "The paper" : "Table 2",
      paper_reference(m) ? " (every mass off by 20 %)" : " per factor (every mass scaled by it)");
  for (const fs::path& dir : studies)
    montecarlo_study(md, dir, m.link + "montecarlo/" + dir.filename().string() + "/");
}

}  // namespace pkmlab::report
