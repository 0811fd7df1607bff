// Where a trajectory leaves a machine's workspace (docs/MODEL.md section 8.3): the first sample
// time in [t_from, t_to] (step dt, both ends) at which the desired point is unreachable, singular
// (SingularityLimits) or puts a joint outside its range (Machine::check_joint_limits).
#pragma once

#include <optional>
#include <string>

#include "core/machine.hpp"
#include "core/trajectory.hpp"

namespace pkmlab {

struct TrajectoryExit {
  double t = 0;              // s
  TaskPose p;                // the desired pose there (the machine's coordinates)
  std::string pose;          // Machine::pose_text(p): "p = [...] m" (and its angles)
  std::string kind;          // "unreachable", "singular", "joint_limit", ...
  std::string reason;        // the machine's message
  std::string text() const;  // "at t = ... s, p = [...] m: <kind>: <reason>"
};

// nullopt when every sample is inside. Throws Error for dt <= 0 or t_to < t_from.
std::optional<TrajectoryExit> first_exit(const Machine& machine, const Trajectory& trajectory,
                                         double t_from, double t_to, double dt,
                                         const SingularityLimits& limits = {});

}  // namespace pkmlab
