// The paper's helix along y (Eq. 21), the 3-PRC's default trajectory, with analytic velocity and
// acceleration:
//   px = A (sin 2 pi t - sin pi t),  py = h0 - D (1 - cos(pi t / 2)),  pz = A (sin 2 pi t + sin pi
//   t)
// A = D = 0.025 m, i.e. px = 0.05 sin(pi t/2) cos(3 pi t/2), pz = 0.05 cos(pi t/2) sin(3 pi t/2).
#pragma once

#include "core/trajectory.hpp"

namespace pkmlab {

class HelixTrajectory final : public Trajectory {
 public:
  explicit HelixTrajectory(double h0, double amplitude = 0.025, double descent = 0.025,
                           double duration = 2.0);
  TrajectoryPoint sample(double t) const override;
  double duration() const override { return duration_; }
  std::string name() const override { return "helix_eq21"; }
  std::string label() const override { return "Eq. 21"; }

 private:
  double h0_, amp_, descent_, duration_;
};

}  // namespace pkmlab
