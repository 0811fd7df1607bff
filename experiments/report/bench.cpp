// REPORT.md: the benchmarks of `pkmlab bench --out results/bench` (bench.json: Google
// Benchmark's JSON). Wall-clock figures of a shared machine: reported, never reproducible.
#include <fmt/core.h>

#include <filesystem>
#include <string>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

void bench(std::ostream& md, const fs::path& results) {
  const auto b = read_json(results / "bench" / "bench.json");
  if (!b || !b->contains("benchmarks")) return;
  const auto& ctx = b->value("context", nlohmann::json::object());
  md << "## Benchmarks (wall clock: not reproducible)\n\n";
  md << fmt::format(
      "`pkmlab bench --out results/bench` on {} ({} CPU(s) at {} MHz, load average {}), {}. "
      "Medians over repetitions where there are some; the machine may be shared, so compare "
      "ratios within one run. Targets: an IDC Table-2 run in 0.3 ms, PBRC 0.8 ms, RIDC(1) 0.5 "
      "ms; 1,000 Monte-Carlo closed loops per second per core.\n\n",
      ctx.value("host_name", std::string("?")), ctx.value("num_cpus", 0),
      ctx.value("mhz_per_cpu", 0), ctx.contains("load_avg") ? ctx.at("load_avg").dump() : "?",
      ctx.value("date", std::string("?")));
  md << "| benchmark | what | time | RHS evaluations | CVODE steps | closed loops/s per core |\n"
        "|---|---|---|---|---|---|\n";
  for (const auto& e : b->at("benchmarks")) {
    const std::string type = e.value("run_type", std::string("iteration"));
    if (type == "aggregate" && e.value("aggregate_name", std::string()) != "median") continue;
    if (type == "iteration" && e.contains("repetitions") && e.value("repetitions", 0) > 1)
      continue;  // the repetitions themselves: their median is listed
    auto counter = [&](const char* k, const char* f) {
      return e.contains(k) ? fmt::format(fmt::runtime(f), e.at(k).get<double>()) : std::string();
    };
    md << fmt::format("| `{}` | {} | {:.4g} {} | {} | {} | {} |\n",
                      e.value("run_name", e.value("name", std::string())),
                      e.value("label", std::string()), e.value("real_time", 0.0),
                      e.value("time_unit", std::string()), counter("rhs_evals", "{:.0f}"),
                      counter("steps", "{:.0f}"), counter("closed_loops_per_s_per_core", "{:.0f}"));
  }
  md << "\n";
}

}  // namespace pkmlab::report
