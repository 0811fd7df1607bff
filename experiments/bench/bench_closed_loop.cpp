// Benchmarks of one closed loop (Google Benchmark, run by `pkmlab bench`), the controllers built
// through the registry: one right-hand-side evaluation of each controller on the 3-PRC's rigid
// plant, and one whole Table-2 run (2 s, FK in the loop, rtol 1e-8) per controller, with and
// without recording the actuator forces at 1 kHz.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "core/machines/registry.hpp"
#include "core/plant.hpp"
#include "core/sensor.hpp"
#include "core/trajectory.hpp"
#include "experiments/config/controllers.hpp"
#include "solvers/closed_loop.hpp"

namespace pkmlab {
namespace {

struct Setup {
  MachinePtr truth = default_machine("prc3");  // Table 1, legs as uniform rods
  RigidBodyPlant plant{truth};
  std::unique_ptr<Trajectory> traj_ptr = truth->default_trajectory();
  const Trajectory& traj = *traj_ptr;
  MachinePtr cm = truth->with_masses_scaled(0.8);
  // Through the controller registry, each with its declared defaults (RIDC's bounds: paper1).
  std::unique_ptr<Controller> make(int which) const {
    const TomlTable sec =
        TomlTable::parse(std::string("type = \"") + kTypes[which] + "\"\n", "bench");
    return make_controller(sec, ControllerContext{cm, truth, &traj, traj.duration()});
  }
  static constexpr const char* kTypes[] = {"idc", "ridc", "pbrc", "pd_gravity"};
};

const char* kNames[] = {"IDC", "RIDC(1)", "PBRC", "PD+G"};

// One evaluation of the closed loop's right-hand side: plant kinematics, joint sensing with FK,
// the controller, the plant's forward dynamics; in the interface's own types (TaskPose,
// TaskVector, JointVector), as the simulator calls them, so that no conversion of the harness is
// timed with it.
void BM_RightHandSide(benchmark::State& state) {
  const Setup s;
  auto ctrl = s.make(static_cast<int>(state.range(0)));
  const JointSensor sensor(*s.truth, SensorOptions{});
  const auto sdata = sensor.create_data();
  const auto cdata = ctrl->create_data();
  const auto truth = s.truth->create_state();
  const TrajectoryPoint d = s.traj.sample(0.3);
  const TaskPose x = d.p + Vec3(1e-3, -2e-3, 5e-4);
  const TaskPose x_start = x + Vec3(1e-5, 1e-5, 1e-5);
  const TaskVector xdot = d.v;
  sensor.reset(*sdata, x_start);
  double t = 0.3;
  ControlInput in;
  for (auto _ : state) {
    s.plant.kinematics(x, *truth);
    in.t = t;
    in.kin = &sensor.measure(t, *truth, xdot, *sdata, in.x, in.xdot);
    assign(in.desired, s.traj.sample(t));
    const JointVector f = ctrl->joint_forces(in, *cdata);
    const TaskVector a = s.plant.acceleration(*truth, xdot, f);
    benchmark::DoNotOptimize(a.data());
    sensor.reset(*sdata, x_start);  // the same warm start every time
  }
  state.SetLabel(kNames[state.range(0)]);
}
BENCHMARK(BM_RightHandSide)->DenseRange(0, 3);

// One whole Table-2 run: 2 s of Eq. 21 at rtol 1e-8, output at 1 kHz, FK in the loop, with the
// defaults (the integrator chosen from the loop's fastest pole, quintic Hermite outputs,
// small-vector operations, FK started at the true position).
// range(1): 0 = errors only; 1 = errors only, FK warm-started from the last estimate (what an
// on-line controller does; its jitter of up to FK's tolerance costs Adams steps); 2 = errors and
// actuator forces at 1 kHz (as `pkmlab table2` writes them).
void BM_Table2Run(benchmark::State& state) {
  static const char* kModes[] = {" (errors)", " (errors, FK from the last estimate)",
                                 " (errors and forces)"};
  const Setup s;
  auto ctrl = s.make(static_cast<int>(state.range(0)));
  ClosedLoopSimulator sim;
  SimulationOptions opt;
  opt.record_forces = state.range(1) == 2;
  if (state.range(1) == 1) opt.sensor.fk_start = FkStart::LastEstimate;
  SimulationResult r;
  for (auto _ : state) {
    sim.run(s.plant, *ctrl, s.traj, opt, r);
    if (!r.ok) state.SkipWithError(r.failure_message.c_str());
    benchmark::DoNotOptimize(r.samples.data());
  }
  state.counters["rhs_evals"] = static_cast<double>(r.stats.rhs_evals);
  state.counters["steps"] = static_cast<double>(r.stats.steps);
  state.SetLabel(std::string(kNames[state.range(0)]) + kModes[state.range(1)]);
}
BENCHMARK(BM_Table2Run)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace pkmlab
