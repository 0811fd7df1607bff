// Holds a fixed point (a regulation task).
#pragma once

#include "core/trajectory.hpp"

namespace pkmlab {

class HoldTrajectory final : public Trajectory {
 public:
  HoldTrajectory(const Vec3& p, double duration) : p_(p), duration_(duration) {}
  TrajectoryPoint sample(double) const override { return {p_, Vec3::Zero(), Vec3::Zero()}; }
  double duration() const override { return duration_; }
  std::string name() const override { return "hold"; }

 private:
  Vec3 p_;
  double duration_;
};

}  // namespace pkmlab
