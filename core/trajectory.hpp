// Desired platform trajectories. A new trajectory is one class implementing Trajectory.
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
  virtual std::string name() const = 0;
};

// The paper's helix along y (Eq. 21), with analytic velocity and acceleration:
//   px = A (sin 2 pi t - sin pi t),  py = h0 - D (1 - cos(pi t / 2)),  pz = A (sin 2 pi t + sin pi
//   t)
// A = D = 0.025 m, i.e. px = 0.05 sin(pi t/2) cos(3 pi t/2), pz = 0.05 cos(pi t/2) sin(3 pi t/2).
class HelixTrajectory final : public Trajectory {
 public:
  explicit HelixTrajectory(double h0, double amplitude = 0.025, double descent = 0.025,
                           double duration = 2.0);
  TrajectoryPoint sample(double t) const override;
  double duration() const override { return duration_; }
  std::string name() const override { return "helix_eq21"; }

 private:
  double h0_, amp_, descent_, duration_;
};

// Holds a fixed point (a regulation task).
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
