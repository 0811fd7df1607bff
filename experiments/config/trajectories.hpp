// A trajectory from the configuration (docs/MODEL.md section 8.3): the [trajectory] section, or
// the machine's own (Eq. 21 for the 3-PRC, D1 for the Delta) when it is absent. Every
// trajectory is checked before anything runs, over the times the loops will ask for (from the
// forced response's start -T_pre to t_end, every check_ms), and refused with the time, the
// point and the reason where it leaves the workspace, meets a singularity or puts a joint
// outside its range.
//
//   [trajectory]
//   type = "default" | "<the machine's own, e.g. helix_eq21>" | "point_to_point" | "circle" |
//          "helix" | "fourier"
//   check_ms = 1.0                          the check's grid (ms)
//   point_to_point: from = [x, y, z] (m; default home), to = [x, y, z], start_s = 0,
//                   profile = "s_curve" (v_max, a_max, j_max) | "quintic" (move_time_s)
//   circle, helix:  centre = [x, y, z] (default home), radius_m, speed_m_s (along the circle),
//                   axis = [..] (default: up, against gravity), phase_deg = 0,
//                   travel_m (helix only: the axial travel reached at t_end; negative = down)
//   fourier:        centre = [x, y, z] (default home), base_frequency_hz, and per axis the
//                   harmonics' coefficients a_x, b_x, a_y, b_y, a_z, b_z (m, one list each, all
//                   of one length L)
#pragma once

#include <memory>
#include <string>

#include "core/machine.hpp"
#include "core/trajectory.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/toml.hpp"

namespace pkmlab {

// The window over which a trajectory must stay inside the workspace.
struct TrajectoryWindow {
  double t_from = -10.0, t_to = 2.0;  // s
  double dt = 1e-3;                   // s
};
// The window of a configuration's runs: [-forced_lead_s, t_end].
TrajectoryWindow run_window(const SimulationConfig& cfg);

// Reads `sec` (a [trajectory] table; absent: the machine's default) for `machine`, runs of
// duration t_end, checks it over `window` (check_ms of the section overrides window.dt) and
// returns it. Throws ConfigError naming the field, and for a trajectory that leaves the
// workspace the time, the point and the reason (at the section's `type`).
std::unique_ptr<Trajectory> read_trajectory(const TomlTable& sec, const Machine& machine,
                                            double t_end, TrajectoryWindow window);
// [trajectory] of `root` for the configuration's machine, over run_window(cfg).
std::unique_ptr<Trajectory> configured_trajectory(const TomlTable& root,
                                                  const SimulationConfig& cfg);

// Throws Error "<what> leaves the workspace at t = ... s, p = [...] m: <reason>" unless the
// trajectory stays inside over the window.
void require_inside_workspace(const Trajectory& trajectory, const Machine& machine,
                              const TrajectoryWindow& window, const std::string& what);

}  // namespace pkmlab
