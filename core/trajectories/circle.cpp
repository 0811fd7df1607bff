#include "core/trajectories/circle.hpp"

#include <cmath>
#include <cstdio>

#include "core/errors.hpp"

namespace pkmlab {

CircleTrajectory::CircleTrajectory(const Vec3& centre, double radius, double speed,
                                   const Vec3& axis, double duration, double travel,
                                   double phase0_rad)
    : c_(centre),
      R_(radius),
      speed_(speed),
      duration_(duration),
      travel_(travel),
      phi0_(phase0_rad) {
  if (!(radius > 0.0) || !std::isfinite(radius)) throw Error("circle: the radius must be positive");
  if (!(speed > 0.0) || !std::isfinite(speed)) throw Error("circle: the speed must be positive");
  if (!(duration > 0.0) || !std::isfinite(duration))
    throw Error("circle: the duration must be positive");
  if (!std::isfinite(travel) || !std::isfinite(phase0_rad) || !centre.allFinite())
    throw Error("circle: the centre, travel and phase must be finite");
  const double an = axis.norm();
  if (!(an > 0.0) || !std::isfinite(an)) throw Error("circle: the axis must be a non-zero vector");
  n_ = axis / an;
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(n_(i)) < std::abs(n_(k))) k = i;
  const Vec3 e = Vec3::Unit(k);
  u1_ = (e - e.dot(n_) * n_).normalized();
  u2_ = n_.cross(u1_);
  omega_ = speed / radius;
}

TrajectoryPoint CircleTrajectory::sample(double t) const {
  const double phi = phi0_ + omega_ * t, c = std::cos(phi), s = std::sin(phi);
  const double w = kPi / duration_, ch = std::cos(w * t), sh = std::sin(w * t);
  TrajectoryPoint out;
  out.p = c_ + R_ * (c * u1_ + s * u2_) + 0.5 * travel_ * (1 - ch) * n_;
  out.v = R_ * omega_ * (-s * u1_ + c * u2_) + 0.5 * travel_ * w * sh * n_;
  out.a = -R_ * omega_ * omega_ * (c * u1_ + s * u2_) + 0.5 * travel_ * w * w * ch * n_;
  return out;
}

std::string CircleTrajectory::label() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s R %.3g m at %.3g m/s, centre (%.3g, %.3g, %.3g)",
                travel_ == 0.0 ? "circle" : "helix", R_, speed_, c_(0), c_(1), c_(2));
  return buf;
}

}  // namespace pkmlab
