// REPORT.md: the benchmarks of `pkmlab bench --out results/bench` (bench.json: Google
// Benchmark's JSON). Wall-clock figures of a shared machine: reported, never reproducible.
#include <fmt/core.h>

#include <filesystem>
#include <string>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {
// One IDC right-hand side on the machine the speed targets were set on (0.50 us).
constexpr double kTargetRhsNs = 500.0;
// The speed targets (wall clock on that machine): one Table-2 run of IDC, PBRC and RIDC(1), and
// Monte-Carlo closed loops per second per core.
constexpr double kTargetIdcMs = 0.3, kTargetPbrcMs = 0.8, kTargetRidcMs = 0.5;
constexpr double kTargetLoopsPerS = 1000.0;
}  // namespace

void bench(std::ostream& md, const fs::path& results) {
  const auto b = read_json(results / "bench" / "bench.json");
  if (!b || !b->contains("benchmarks")) return;
  const auto& ctx = b->value("context", nlohmann::json::object());
  md << "## Benchmarks (wall clock: not reproducible)\n\n";
  md << fmt::format(
      "`pkmlab bench --out results/bench` on {} ({} CPU(s) at {} MHz, load average {}), {}. "
      "Medians over repetitions where there are some; the machine may be shared, so compare "
      "ratios within one run. Targets: an IDC Table-2 run in {} ms, PBRC {} ms, RIDC(1) {} "
      "ms; {:.0f} Monte-Carlo closed loops per second per core.\n\n",
      ctx.value("host_name", std::string("?")), ctx.value("num_cpus", 0),
      ctx.value("mhz_per_cpu", 0), ctx.contains("load_avg") ? ctx.at("load_avg").dump() : "?",
      ctx.value("date", std::string("?")), kTargetIdcMs, kTargetPbrcMs, kTargetRidcMs,
      kTargetLoopsPerS);
  // The targets are wall-clock times of the machine they were set on, where one IDC right-hand
  // side took kTargetRhsNs: scaled by this machine's own, they can be read against its figures.
  double rhs_ns = 0.0;
  for (const auto& e : b->at("benchmarks"))
    if (e.value("run_name", e.value("name", std::string())) == "BM_RightHandSide/0" &&
        e.value("time_unit", std::string()) == "ns")
      rhs_ns = e.value("real_time", 0.0);
  if (rhs_ns > 0.0) {
    const double s = rhs_ns / kTargetRhsNs;
    md << fmt::format(
        "The targets were set on a machine where one IDC right-hand side (`BM_RightHandSide/0`) "
        "took {:.0f} ns; here it takes {:.0f} ns. Scaled by that ratio ({:.2f}) they are: IDC "
        "{:.2f} ms, PBRC {:.2f} ms, RIDC(1) {:.2f} ms, {:.0f} closed loops per second per "
        "core: {} than the originals on this machine.\n\n",
        kTargetRhsNs, rhs_ns, s, kTargetIdcMs * s, kTargetPbrcMs * s, kTargetRidcMs * s,
        kTargetLoopsPerS / s,
        s > 1.0   ? "looser"
        : s < 1.0 ? "stricter"
                  : "the same");
  }
  md << "| benchmark | what | time | RHS evaluations | CVODE steps | failed error tests | RHS per "
        "control period | closed loops/s per core |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : b->at("benchmarks")) {
    const std::string type = e.value("run_type", std::string("iteration"));
    if (type == "aggregate" && e.value("aggregate_name", std::string()) != "median") continue;
    if (type == "iteration" && e.contains("repetitions") && e.value("repetitions", 0) > 1)
      continue;  // the repetitions themselves: their median is listed
    auto counter = [&](const char* k, const char* f) {
      return e.contains(k) ? fmt::format(fmt::runtime(f), e.at(k).get<double>()) : std::string();
    };
    md << fmt::format("| `{}` | {} | {:.4g} {} | {} | {} | {} | {} | {} |\n",
                      e.value("run_name", e.value("name", std::string())),
                      e.value("label", std::string()), e.value("real_time", 0.0),
                      e.value("time_unit", std::string()), counter("rhs_evals", "{:.0f}"),
                      counter("steps", "{:.0f}"), counter("error_test_fails", "{:.0f}"),
                      counter("rhs_per_period", "{:.1f}"),
                      counter("closed_loops_per_s_per_core", "{:.1f}"));
  }
  md << "\n";
}

}  // namespace pkmlab::report
