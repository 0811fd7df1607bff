#include "core/trajectories/workspace_check.hpp"

#include <cmath>
#include <cstdio>

#include "core/errors.hpp"

namespace pkmlab {

std::string TrajectoryExit::text() const {
  char buf[40];
  std::snprintf(buf, sizeof buf, "at t = %.6g s, ", t);
  return std::string(buf) + pose + ": " + kind + ": " + reason;
}

std::optional<TrajectoryExit> first_exit(const Machine& machine, const Trajectory& trajectory,
                                         double t_from, double t_to, double dt,
                                         const SingularityLimits& limits) {
  if (!(dt > 0.0) || !(t_to >= t_from) || !std::isfinite(t_from) || !std::isfinite(t_to))
    throw Error("workspace check: need dt > 0 and t_from <= t_to");
  const auto s = machine.create_state();
  const long n = static_cast<long>(std::ceil((t_to - t_from) / dt - 1e-9));
  for (long k = 0; k <= n; ++k) {
    const double t = k == n ? t_to : t_from + static_cast<double>(k) * dt;
    const TaskPose p = trajectory.sample(t).p;
    try {
      if (!p.allFinite()) throw Error("the trajectory is not finite there");
      machine.kinematics(p, *s, limits);
      machine.check_joint_limits(*s);
    } catch (const KinematicsError& e) {
      return TrajectoryExit{t, p, machine.pose_text(p), KinematicsError::kind_name(e.kind()),
                            e.what()};
    } catch (const Error& e) {
      return TrajectoryExit{t, p, machine.pose_text(p), "error", e.what()};
    }
  }
  return std::nullopt;
}

}  // namespace pkmlab
