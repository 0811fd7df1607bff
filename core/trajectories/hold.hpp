// Holds a fixed pose (a regulation task), of any task space.
#pragma once

#include <string>

#include "core/errors.hpp"
#include "core/task_space.hpp"
#include "core/trajectory.hpp"

namespace pkmlab {

class HoldTrajectory final : public Trajectory {
 public:
  // A point of a vector space R^n (the pose's n coordinates; zero velocity of size n).
  HoldTrajectory(const TaskPose& p, double duration)
      : p_(p), zero_(TaskVector::Zero(p.size())), duration_(duration) {}
  // A pose of `space` (npose coordinates; zero velocity of its nv); throws Error for a pose of
  // another size.
  HoldTrajectory(const TaskPose& p, const TaskSpace& space, double duration)
      : p_(p), zero_(TaskVector::Zero(space.nv())), duration_(duration) {
    if (p.size() != space.npose())
      throw Error("hold: a pose of " + std::to_string(p.size()) +
                  " coordinates for a task space of " + std::to_string(space.npose()));
  }
  TrajectoryPoint sample(double) const override { return {p_, zero_, zero_}; }
  double duration() const override { return duration_; }
  std::string name() const override { return "hold"; }

 private:
  TaskPose p_;
  TaskVector zero_;
  double duration_;
};

}  // namespace pkmlab
