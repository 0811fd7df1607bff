#include "core/trajectories/helix.hpp"

#include <cmath>

namespace pkmlab {

HelixTrajectory::HelixTrajectory(double h0, double amplitude, double descent, double duration)
    : h0_(h0), amp_(amplitude), descent_(descent), duration_(duration) {}

TrajectoryPoint HelixTrajectory::sample(double t) const {  // Eq. 21
  const double pi = kPi;
  const double s1 = std::sin(pi * t), c1 = std::cos(pi * t);
  const double s2 = std::sin(2 * pi * t), c2 = std::cos(2 * pi * t);
  const double sh = std::sin(pi * t / 2), ch = std::cos(pi * t / 2);
  TrajectoryPoint out;
  out.p = Vec3(amp_ * (s2 - s1), h0_ - descent_ * (1 - ch), amp_ * (s2 + s1));
  out.v = Vec3(amp_ * (2 * pi * c2 - pi * c1), -descent_ * (pi / 2) * sh,
               amp_ * (2 * pi * c2 + pi * c1));
  out.a = Vec3(amp_ * (-4 * pi * pi * s2 + pi * pi * s1), -descent_ * (pi * pi / 4) * ch,
               amp_ * (-4 * pi * pi * s2 - pi * pi * s1));
  return out;
}

}  // namespace pkmlab
