// The Delta's test path D1 (docs/MODEL.md section 6.5), its default trajectory, t in [0, 2] s,
// with analytic velocity and acceleration, defined for every t:
//   p_x = 0.20 sin(2 pi t),  p_y = 0.10 sin(4 pi t),  p_z = -1.00 + 0.05 (1 - cos(2 pi t))   (m)
// p(0) = (0, 0, -1) m, the Delta's home.
#pragma once

#include "core/trajectory.hpp"

namespace pkmlab {

class DeltaD1Trajectory final : public Trajectory {
 public:
  DeltaD1Trajectory() = default;
  TrajectoryPoint sample(double t) const override;
  double duration() const override { return 2.0; }
  std::string name() const override { return "delta_d1"; }
  std::string label() const override { return "D1"; }
  std::string description() const override {
    return "D1, p(t) = [0.20 sin(2 pi t), 0.10 sin(4 pi t), -1.00 + 0.05 (1 - cos(2 pi t))] m";
  }
};

}  // namespace pkmlab
