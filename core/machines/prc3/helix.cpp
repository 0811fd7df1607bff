#include "core/machines/prc3/helix.hpp"

#include <cmath>

namespace pkmlab {

HelixTrajectory::HelixTrajectory(double h0, double amplitude, double descent, double duration)
    : h0_(h0), amp_(amplitude), descent_(descent), duration_(duration) {}

TrajectoryPoint HelixTrajectory::sample(double t) const {  // Eq. 21
  const double pi = kPi;
  // One sine and cosine (of pi t / 2), the others by the double-angle formulas (to a few ulp).
  const double sh = std::sin(pi * t / 2), ch = std::cos(pi * t / 2);
  const double s1 = 2 * sh * ch, c1 = (ch - sh) * (ch + sh);
  const double s2 = 2 * s1 * c1, c2 = (c1 - s1) * (c1 + s1);
  TrajectoryPoint out;
  assign(out.p, Vec3(amp_ * (s2 - s1), h0_ - descent_ * (1 - ch), amp_ * (s2 + s1)));
  assign(out.v, Vec3(amp_ * (2 * pi * c2 - pi * c1), -descent_ * (pi / 2) * sh,
                     amp_ * (2 * pi * c2 + pi * c1)));
  assign(out.a, Vec3(amp_ * (-4 * pi * pi * s2 + pi * pi * s1), -descent_ * (pi * pi / 4) * ch,
                     amp_ * (-4 * pi * pi * s2 - pi * pi * s1)));
  return out;
}

}  // namespace pkmlab
