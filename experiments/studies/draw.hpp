// `pkmlab draw`: pictures of a machine of the registry at one pose (home, or a point) as PNG and
// PDF, and as an animated GIF along its trajectory, with run.json (the machine's parameters, the
// pose, the files): what the report shows beside each machine's parameters.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/types.hpp"
#include "experiments/config/machine.hpp"

namespace pkmlab {

struct DrawRequest {
  MachineConfig machine;    // the machine to draw (validated)
  std::string config_file;  // for run.json: the file as given (empty for a Python dict)
  std::vector<std::pair<std::string, std::string>> config_files;  // a composed file's chain
  std::string config_text;                                        // the configuration as read
  std::optional<Vec3> point;  // the pose's platform centre (m), at home's orientation; default home
  bool trajectory = false;    // also <type>_trajectory.gif along the machine's trajectory
  std::string out_dir;        // the caller's (pkmlab draw: results/<machine>/draw)
  int frames = 40;            // of the animation, over the trajectory's duration
};

// The pictures' base names under out_dir: <type>_home (or <type>_pose with a point) and
// <type>_trajectory.
std::string pose_figure_name(const DrawRequest& r);
std::string trajectory_figure_name(const DrawRequest& r);

// Computes every pose first (a point that is unreachable, singular or outside a joint's range is
// refused with the kinematics' message, nothing written), then writes the pictures and run.json
// as one output set (OutputSession). Returns the files written.
std::vector<std::string> draw_machine(const DrawRequest& r, const std::string& command_line);

}  // namespace pkmlab
