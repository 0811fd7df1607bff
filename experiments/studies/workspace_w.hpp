// w for control across the workspace (the paper's future work; docs/MODEL.md section 8.4): PBRC's
// e_max against its model's w (Fig. 15) for a set of circles (or helices) spread over the
// workspace, a grid of centres times a list of speeds, for several controller models: every mass
// exact (the primary case), every mass x a factor, and per-mass factors drawn in both directions
// ([cases]). Per case and trajectory: e_max on a grid of w and w* by NLopt (a local refinement
// from the best grid point); the static part of e_max (the same loop on a hold at the circle's
// centre, whose error is affine in w: held at w = 0 and 1, checked at 1/2) and the dynamic part
// (the circle's error less that static error); whether w* is interior or on a bound, and why. One
// robust w over every case and trajectory; the identified w beside w* when `pkmlab identify`'s
// result is there. Writes <results>/<folder>/ (workspace_w.json, fig15_set.csv,
// trajectories.csv, run.json) and figures fig15_workspace, w_static_dynamic, w_star_map.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "experiments/config/controllers.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/toml.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

// One circle of the set: its centre (home + offset) and speed, checked against the workspace.
struct WorkspaceCircle {
  Vec3 offset = Vec3::Zero(), centre = Vec3::Zero();
  double speed = 0;  // m/s
};

struct WorkspaceWConfig {
  SimulationConfig cfg;
  std::optional<TomlTable> controller;  // [controller]
  std::optional<ControllerSpec> spec;
  std::string kind = "circle";  // or "helix"
  double radius = 0.02, travel = 0;
  std::vector<double> speeds;
  std::vector<WorkspaceCircle> circles;  // every centre at every speed
  std::string folder = "workspace_w";
  int points = 11;  // [fig15]
  std::uint64_t seed = 2009;
  std::vector<OptStage> per, worst;  // [optimise], [robust]
  double tolerance = 0.01;
  int mean_evaluations = 10;
  // [cases]
  std::vector<double> factors = {1.0, 0.8, 1.2};
  int draws = 0;
  double spread = 0.2;
  std::uint64_t case_seed = 2009;
};

// Reads [controller], [cases], [workspace], [fig15], [optimise], [robust] and the simulation
// sections, checks every circle and hold against the workspace and builds one controller (so a
// bad section is refused before anything runs), then root.finish(). ConfigError at the key.
WorkspaceWConfig read_workspace_w_config(const TomlTable& root);

std::string run_workspace_w_study(const TomlTable& root, const std::string& config_file,
                                  const std::string& results, const std::string& command_line);

}  // namespace pkmlab
