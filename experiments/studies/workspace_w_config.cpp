// The reading phase of pkmlab workspace-w (workspace_w.hpp).
#include <fmt/core.h>

#include "core/trajectories/circle.hpp"
#include "core/trajectories/hold.hpp"
#include "experiments/config/optimisation.hpp"
#include "experiments/config/trajectories.hpp"
#include "experiments/scenario.hpp"
#include "experiments/studies/workspace_w.hpp"

namespace pkmlab {

namespace {

std::vector<double> list_or(const TomlTable& t, const char* key, std::vector<double> def) {
  return t.contains(key) ? t.number_set(key) : def;
}

}  // namespace

WorkspaceWConfig read_workspace_w_config(const TomlTable& root) {
  WorkspaceWConfig c;
  c.cfg = read_simulation_config(root);
  const MachinePtr machine = c.cfg.machine.machine;
  const TomlTable sec = root.sub("controller");
  if (!sec.present()) throw ConfigError::missing(root.file(), "controller");
  c.controller = sec;
  c.spec = read_controller(sec);

  const TomlTable cs = root.sub("cases");
  c.factors = read_uncertainty_factors(cs, "factors", std::vector<double>{1.0, 0.8, 1.2});
  c.draws = static_cast<int>(cs.integer_in("draws", 0, 100, 0));
  c.spread = cs.number_in("spread", 0.0, 0.9, 0.2);
  c.case_seed = read_seed(cs, 2009);
  if (c.factors.empty() && c.draws == 0)
    throw cs.error("factors", "no case: give a factor or draws > 0");

  const TomlTable ws = root.sub("workspace");
  c.kind = ws.choice("trajectory", {"circle", "helix"}, "circle");
  c.radius = ws.number_in("radius_m", 1e-4, 1.0, 0.02);
  c.travel = c.kind == "helix" ? ws.number_in("travel_m", -1.0, 1.0, -0.02) : 0.0;
  c.speeds = ws.number_set("speeds_m_s");
  const std::vector<double> ox = list_or(ws, "offsets_x", {0.0});
  const std::vector<double> oy = list_or(ws, "offsets_y", {0.0});
  const std::vector<double> oz = list_or(ws, "offsets_z", {0.0});
  c.folder = ws.string("folder", "workspace_w");
  if (!is_file_name(c.folder)) throw ws.error("folder", kFileNameRule);
  for (double v : c.speeds)
    if (!(v > 0.0) || v > 10.0) throw ws.error("speeds_m_s", "speeds must lie in (0, 10] m/s");
  if (c.speeds.empty()) throw ws.error("speeds_m_s", "give at least one speed");

  const TomlTable f15 = root.sub("fig15");
  c.points = static_cast<int>(f15.integer_in("points", 2, 1001, 11));
  const TomlTable os = root.sub("optimise");
  c.seed = read_seed(os, 2009);
  c.per =
      read_global_local(os, make_stage("none", 1), make_stage("LN_COBYLA", 12, 1e-4, 0.05), false);
  const TomlTable rs = root.sub("robust");
  c.worst =
      read_global_local(rs, make_stage("none", 1), make_stage("LN_COBYLA", 12, 1e-4, 0.05), false);
  c.tolerance = rs.number_in("robust_tolerance", 0.0, 1.0, 0.01);
  c.mean_evaluations = static_cast<int>(rs.integer_in("mean_max_evaluations", 0, 1000, 10));

  // The set: every centre of the grid (home + offsets) at every speed, each circle and its
  // centre's hold checked against the workspace over the runs' window (refused with the time
  // and the point).
  const Vec3 up = -machine->gravity().normalized();
  const TrajectoryWindow window = run_window(c.cfg);
  for (double x : ox)
    for (double y : oy)
      for (double z : oz)
        for (double v : c.speeds) {
          WorkspaceCircle m;
          m.offset = Vec3(x, y, z);
          m.centre = machine->home() + m.offset;
          m.speed = v;
          const std::string what = fmt::format("the {} at offset ({}, {}, {}) m", c.kind, x, y, z);
          // The keys that place the circle, in the message (the field: the centre's offsets when
          // the centre itself is outside, the radius otherwise).
          const std::string keys = c.kind == "helix"
                                       ? "radius_m, travel_m, offsets_x, offsets_y, offsets_z"
                                       : "radius_m, offsets_x, offsets_y, offsets_z";
          try {
            const HoldTrajectory hold(m.centre, c.cfg.sim.t_end);
            require_inside_workspace(hold, *machine, window, fmt::format("the centre of {}", what));
          } catch (const Error& e) {
            throw ws.error("offsets_x", fmt::format("{} (set by {})", e.what(), keys));
          }
          try {
            const CircleTrajectory circle(m.centre, c.radius, v, up, c.cfg.sim.t_end, c.travel);
            require_inside_workspace(circle, *machine, window, what);
          } catch (const Error& e) {
            throw ws.error("radius_m", fmt::format("{} (set by {})", e.what(), keys));
          }
          c.circles.push_back(m);
        }

  // One controller, so that a bad section is refused before anything runs.
  {
    const Scenario sc(c.cfg,
                      std::make_unique<HoldTrajectory>(c.circles.front().centre, c.cfg.sim.t_end));
    (void)build_controller(sec, *c.spec, sc.context(1.0));
  }
  root.finish();
  return c;
}

}  // namespace pkmlab
