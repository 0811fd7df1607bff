// REPORT.md: how long experiments/reproduce.sh took, from results/timings.json (written by
// experiments/setup/progress.sh after every step; the report, the last step, reads the steps
// before it). Wall clock of this machine: reported, never reproducible.
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

void timings(std::ostream& md, const fs::path& results) {
  const auto t = read_json(results / "timings.json");
  if (!t || !t->contains("steps")) return;
  std::vector<std::pair<long, std::string>> steps;
  long total = 0;
  int failed = 0;
  for (const auto& s : t->at("steps")) {
    const long sec = s.at("seconds").get<long>();
    steps.emplace_back(sec, s.at("key").get<std::string>());
    total += sec;
    if (s.at("status").get<std::string>() != "ok") ++failed;
  }
  if (steps.empty()) return;
  std::stable_sort(steps.begin(), steps.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::string slowest;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, steps.size()); ++i)
    slowest += fmt::format("{}{} ({} s)", i == 0 ? "" : ", ", steps[i].second, steps[i].first);
  md << "## Reproduction times (wall clock: not reproducible)\n\n";
  md << fmt::format(
      "`experiments/reproduce.sh` ran {} of its {} steps before this report in {} min {:02d} s "
      "on this machine{}; the slowest: {}. Each step's time is in `timings.json`, its output in "
      "`logs/`.\n",
      steps.size(), t->value("steps_total", 0), total / 60, total % 60,
      failed > 0 ? fmt::format(" ({} failed)", failed) : std::string(), slowest);
}

}  // namespace pkmlab::report
