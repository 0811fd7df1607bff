// w for control across the workspace (the paper's future work; docs/MODEL.md section 8.4):
// Fig. 15 (the controller's e_max against its model's w) for a set of circles (or helices)
// spread over the workspace, a grid of centres times a list of speeds; w* per trajectory by
// NLopt (a local refinement from the best grid point); one robust w minimising the worst e_max
// over the set, then the mean e_max with the worst held within robust_tolerance of its
// minimum; a map of w* over the workspace. Reads [controller], [uncertainty], [workspace],
// [fig15], [optimise], [robust] and the simulation sections; writes <results>/workspace_w/
// (workspace_w.json, fig15_set.csv, trajectories.csv, run.json) and figures fig15_workspace,
// w_star_map.
#pragma once

#include <string>

#include "experiments/config/toml.hpp"

namespace pkmlab {

std::string run_workspace_w_study(const TomlTable& root, const std::string& config_file,
                                  const std::string& results, const std::string& command_line);

}  // namespace pkmlab
