// Monte-Carlo throughput (Google Benchmark, run by `pkmlab bench`): the trials of the default
// study (experiments/configs/montecarlo_default.toml: every controller of it on each drawn
// machine, each closed loop the 2 s run and its forced response) on 1 and 2 worker threads, and
// those of the realistic study (montecarlo_realistic.toml) on one.
// Counter closed_loops_per_s: closed loops per second of wall clock; per core it is that over the
// threads.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "experiments/config/study.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/studies/montecarlo/study.hpp"
#include "solvers/montecarlo.hpp"
#include "solvers/process_group.hpp"

namespace pkmlab {
namespace {

// The trials of the study `file` on `jobs` worker threads, `per_iteration` new trials (new
// machines) each iteration. Counters: closed loops per second, and per core.
void study_trials(benchmark::State& state, const char* file, int jobs, std::int64_t per_iteration) {
  if (!std::filesystem::exists(file)) {
    state.SkipWithError("run from the repository's top folder (needs the study file)");
    return;
  }
  const TomlTable root = TomlTable::load(file);
  const StudyConfig cfg = read_study_config(root);
  Study study(root, cfg, jobs);
  static const ProcessGroup group;  // this process alone (no launcher)
  RunnerOptions ro;
  ro.jobs = jobs;
  std::int64_t first = 0, loops = 0;
  for (auto _ : state) {
    run_trials(
        group, first, first + per_iteration, ro,
        [&](int w, std::int64_t k) { return study.csv_rows(w, cfg.seed, k); },
        [](std::int64_t, std::string&&) {});
    first += per_iteration;
    loops += per_iteration * static_cast<std::int64_t>(cfg.controllers.size());
  }
  state.counters["closed_loops_per_s"] =
      benchmark::Counter(static_cast<double>(loops), benchmark::Counter::kIsRate);
  state.counters["closed_loops_per_s_per_core"] =
      benchmark::Counter(static_cast<double>(loops) / jobs, benchmark::Counter::kIsRate);
  state.SetLabel(cfg.name + ", " + std::to_string(cfg.controllers.size()) + " controllers, " +
                 std::to_string(jobs) + " thread(s)");
}

// The default study, 24 trials per iteration; range(0): worker threads.
void BM_MonteCarloTrials(benchmark::State& state) {
  study_trials(state, "experiments/configs/montecarlo_default.toml",
               static_cast<int>(state.range(0)), 24);
}
BENCHMARK(BM_MonteCarloTrials)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

// The realistic study (montecarlo_realistic.toml: IDC, RIDC(1) and PBRC on the realistic
// 3-PRC), 4 trials per iteration, one thread.
void BM_RealisticMonteCarlo(benchmark::State& state) {
  study_trials(state, "experiments/configs/montecarlo_realistic.toml", 1, 4);
}
BENCHMARK(BM_RealisticMonteCarlo)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(4.0);

}  // namespace
}  // namespace pkmlab
