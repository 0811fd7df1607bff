// The hexapod's test trajectory H1 (docs/MODEL.md section 10.5), its default trajectory, t in
// [0, 2] s, with analytic twist and its rate, defined for every t:
//   x = 0.02 sin(2 pi t),  y = 0.02 (1 - cos(2 pi t)),  z = 0.39 + 0.01 sin(4 pi t)   (m)
//   roll = 5 deg sin(2 pi t),  pitch = 4 deg sin(4 pi t),  yaw = 8 deg sin(2 pi t),
// R = Rz(yaw) Ry(pitch) Rx(roll). The angular velocity in the world frame is
//   omega = yaw_dot e_z + pitch_dot a_y + roll_dot a_x,  a_y = Rz e_y,  a_x = Rz Ry e_x,
// and its rate alpha = yaw_ddot e_z + pitch_ddot a_y + roll_ddot a_x
//   + pitch_dot yaw_dot (e_z x a_y) + roll_dot (yaw_dot e_z + pitch_dot a_y) x a_x.
// H1 starts in motion: its twist at t = 0 is not zero.
#pragma once

#include "core/trajectory.hpp"

namespace pkmlab {

class HexapodH1Trajectory final : public Trajectory {
 public:
  HexapodH1Trajectory() = default;
  TrajectoryPoint sample(double t) const override;
  double duration() const override { return 2.0; }
  std::string name() const override { return "hexapod_h1"; }
  std::string label() const override { return "H1"; }
  std::string description() const override {
    return "H1, p(t) = [0.02 sin(2 pi t), 0.02 (1 - cos(2 pi t)), 0.39 + 0.01 sin(4 pi t)] m, "
           "(roll, pitch, yaw) = (5 sin(2 pi t), 4 sin(4 pi t), 8 sin(2 pi t)) deg";
  }
};

}  // namespace pkmlab
