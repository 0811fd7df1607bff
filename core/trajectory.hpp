// Desired platform trajectories. A new trajectory is one class implementing Trajectory
// (core/trajectories/).
#pragma once

#include <string>

#include "core/types.hpp"

namespace pkmlab {

struct TrajectoryPoint {
  Vec3 p = Vec3::Zero();  // position (m)
  Vec3 v = Vec3::Zero();  // velocity (m/s)
  Vec3 a = Vec3::Zero();  // acceleration (m/s^2)
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  // Defined for every real t (drivers may start before 0 for the forced response).
  virtual TrajectoryPoint sample(double t) const = 0;
  virtual double duration() const = 0;
  virtual std::string name() const = 0;  // an identifier: "helix_eq21"
  // How reports and figures name it: "Eq. 21".
  virtual std::string label() const { return name(); }
};

}  // namespace pkmlab
