// Speed of the two virtual prototypes (issue 6): one Table-2 IDC run (the run from the desired
// state plus the forced response started 10 s earlier, as `pkmlab table2` does; masses x 0.8,
// joint sensing with FK, CVODE Adams at rtol 1e-8) on our rigid-body plant and on the Simbody
// plant. The benchmarks register themselves; bench_plants_main.cpp prints their ratio.
#include <benchmark/benchmark.h>

#include "core/controllers/idc.hpp"
#include "core/machines/registry.hpp"
#include "core/plant.hpp"
#include "core/trajectory.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/simbody/simbody_plant.hpp"
#include "solvers/tracking.hpp"

namespace pkmlab {
namespace {

// range(0): 0 = rigid (ours), 1 = simbody.
void BM_Table2IdcRun(benchmark::State& state) {
  const MachinePtr truth = default_machine("prc3");  // Table 1
  const RigidBodyPlant rigid(truth);
  const SimbodyPlant simbody(truth);
  const Plant& plant =
      state.range(0) == 0 ? static_cast<const Plant&>(rigid) : static_cast<const Plant&>(simbody);
  const auto traj = truth->default_trajectory();
  const InverseDynamicsController idc(truth->with_masses_scaled(0.8));
  ClosedLoopSimulator sim;
  const SimulationOptions opt;  // the Table-2 defaults (experiments/configs/table2.toml)
  long rhs = 0;
  for (auto _ : state) {
    const TrackingOutcome o = run_tracking(sim, plant, idc, *traj, opt, 10.0);
    if (!o.ok()) {
      state.SkipWithError(o.failure_message().c_str());
      break;
    }
    rhs = o.run.stats.rhs_evals + o.forced->stats.rhs_evals;
    benchmark::DoNotOptimize(o.metrics->e_max);
  }
  state.SetLabel(plant.name());
  state.counters["rhs_evals"] = static_cast<double>(rhs);
}
BENCHMARK(BM_Table2IdcRun)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pkmlab
