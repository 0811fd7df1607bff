// Benchmarks of the sampled-data loops (Google Benchmark, run by `pkmlab bench`): one realistic
// row as the studies run it (the IDC x0.8 row of realistic.toml and of delta_realistic.toml: the
// 2 s run, its forced response and the margin before them, run_tracking), held (the actuator
// chain in closed form, the default) and restarted (every state integrated, CVODE restarted at
// every control instant: the path before issue 22), side by side in one run (the realistic Monte
// Carlo's trials are in bench_montecarlo.cpp). Counters: right-hand sides per control period
// (every call, those of the difference-quotient Jacobians included), steps and failed error
// tests of the run and the forced response together.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "experiments/config/simulation.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/scenario.hpp"

namespace pkmlab {
namespace {

const char* const kRealistic[] = {"experiments/configs/realistic.toml",
                                  "experiments/configs/delta_realistic.toml"};

// range(0): 0 = the 3-PRC, 1 = the Delta; range(1): 0 = held, 1 = restarted.
void BM_RealisticLoop(benchmark::State& state) {
  const char* file = kRealistic[state.range(0)];
  if (!std::filesystem::exists(file)) {
    state.SkipWithError("run from the repository's top folder (needs the realistic files)");
    return;
  }
  const TomlTable root = TomlTable::load(file);
  SimulationConfig cfg = read_simulation_config(root);
  cfg.sim.sampled_integration =
      state.range(1) == 0 ? SampledIntegration::Hold : SampledIntegration::Restart;
  const Scenario scenario(cfg);
  const auto controller = scenario.controller(root.sub("controllers").sub("idc"), 0.8);
  ClosedLoopSimulator sim;
  TrackingOutcome o;
  for (auto _ : state) {
    o = scenario.track(sim, *controller);
    if (!o.ok()) state.SkipWithError(o.failure_message().c_str());
  }
  SimulationStats s = o.run.stats;
  if (o.forced) {
    s.rhs_evals += o.forced->stats.rhs_evals;
    s.steps += o.forced->stats.steps;
    s.error_test_fails += o.forced->stats.error_test_fails;
    s.control_updates += o.forced->stats.control_updates;
  }
  state.counters["rhs_evals"] = static_cast<double>(s.rhs_evals);
  state.counters["steps"] = static_cast<double>(s.steps);
  state.counters["error_test_fails"] = static_cast<double>(s.error_test_fails);
  state.counters["rhs_per_period"] =
      static_cast<double>(s.rhs_evals) / static_cast<double>(std::max(1L, s.control_updates));
  state.SetLabel(std::string(state.range(0) == 0 ? "3-PRC" : "Delta") +
                 " realistic IDC x0.8, run + forced response + margin, " +
                 (state.range(1) == 0 ? "held" : "restarted"));
}
BENCHMARK(BM_RealisticLoop)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace pkmlab
