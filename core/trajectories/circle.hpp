// A circle or a circular helix at a given centre, radius and speed (docs/MODEL.md section 8.3),
// with analytic velocity and acceleration, defined for every t:
//   p(t) = c + R (cos phi u1 + sin phi u2) + h(t) n,   phi = phi0 + (speed / R) t,
//   h(t) = (travel / 2) (1 - cos(pi t / T))       (0 for a circle)
// n the unit axis, (u1, u2, n) right-handed; u1 is the world axis least aligned with n, made
// normal to it. `speed` is the speed along the circle (the tangential part); the axial motion
// h(t) reaches `travel` at t = T (the duration) and, like Eq. 21's descent, stays bounded for
// every t (it returns for t > T and t < 0, where the forced response runs).
#pragma once

#include <string>

#include "core/trajectory.hpp"

namespace pkmlab {

class CircleTrajectory final : public Trajectory {
 public:
  // Throws Error for a non-positive radius, speed or duration, or a zero axis.
  CircleTrajectory(const Vec3& centre, double radius, double speed, const Vec3& axis,
                   double duration, double travel = 0.0, double phase0_rad = 0.0);
  TrajectoryPoint sample(double t) const override;
  double duration() const override { return duration_; }
  std::string name() const override { return travel_ == 0.0 ? "circle" : "helix"; }
  std::string label() const override;
  const Vec3& centre() const { return c_; }
  double radius() const { return R_; }
  double speed() const { return speed_; }
  double travel() const { return travel_; }

 private:
  Vec3 c_, n_, u1_, u2_;
  double R_, speed_, duration_, travel_, phi0_, omega_;
};

}  // namespace pkmlab
