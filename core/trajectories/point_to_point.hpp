// Point-to-point moves along the straight line from A to B (docs/MODEL.md section 8.3), rest to
// rest, with analytic velocity and acceleration, defined for every t (the move's start point
// before t_start, its end point after the move):
//   "quintic": s(tau) = L (10 tau^3 - 15 tau^4 + 6 tau^5), tau = (t - t_start) / T (the
//              minimum-jerk polynomial; peak speed 15 L / 8 T, acceleration 10 L / (sqrt 3 T^2),
//              jerk 60 L / T^3);
//   "s_curve": the jerk-limited double-S profile (L. Biagiotti, C. Melchiorri, "Trajectory
//              planning for automatic machines and robots", Springer 2008, section 3.4): seven
//              phases of constant jerk (+j, 0, -j, 0, -j, 0, +j) within v_max, a_max, j_max,
//              the shortest such move.
#pragma once

#include <array>
#include <string>

#include "core/trajectory.hpp"

namespace pkmlab {

// A rest-to-rest scalar profile s(t) on [0, move_time()] from 0 to `length`.
class MotionProfile {
 public:
  // Quintic over move_time T > 0. Throws Error for a negative length or T <= 0.
  static MotionProfile quintic(double length, double move_time);
  // Double-S within the limits (all > 0). Throws Error for bad limits.
  static MotionProfile s_curve(double length, double v_max, double a_max, double j_max);
  // s, s', s'' at t (clamped to the rest states outside [0, move_time]); s''' into *jerk.
  void sample(double t, double& s, double& v, double& a, double* jerk = nullptr) const;
  double move_time() const { return move_time_; }
  double length() const { return length_; }
  bool is_s_curve() const { return s_curve_; }
  // The s-curve's phase durations: Tj (jerk), Ta (acceleration), Tv (constant speed).
  double t_jerk() const { return tj_; }
  double t_accel() const { return ta_; }
  double t_cruise() const { return tv_; }

 private:
  MotionProfile() = default;
  bool s_curve_ = false;
  double length_ = 0, move_time_ = 0, tj_ = 0, ta_ = 0, tv_ = 0, jmax_ = 0;
  // s-curve: the seven phases' start times, jerks and start states (s, v, a).
  std::array<double, 8> t0_{};
  std::array<double, 7> jerk_{}, s0_{}, v0_{}, a0_{};
};

class PointToPointTrajectory final : public Trajectory {
 public:
  // Throws Error for A == B with an s-curve (no direction) or a bad profile.
  PointToPointTrajectory(const Vec3& from, const Vec3& to, MotionProfile profile, double t_start,
                         double duration);
  TrajectoryPoint sample(double t) const override;
  double duration() const override { return duration_; }
  std::string name() const override { return "point_to_point"; }
  std::string label() const override;
  const MotionProfile& profile() const { return profile_; }

 private:
  Vec3 from_, to_, u_;
  MotionProfile profile_;
  double t_start_, duration_;
};

}  // namespace pkmlab
