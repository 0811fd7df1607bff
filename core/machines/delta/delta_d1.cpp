#include "core/machines/delta/delta_d1.hpp"

#include <cmath>

namespace pkmlab {

TrajectoryPoint DeltaD1Trajectory::sample(double t) const {
  const double w1 = 2.0 * kPi, w2 = 4.0 * kPi;
  const double s1 = std::sin(w1 * t), c1 = std::cos(w1 * t);
  const double s2 = std::sin(w2 * t), c2 = std::cos(w2 * t);
  TrajectoryPoint out;
  assign(out.p, Vec3(0.20 * s1, 0.10 * s2, -1.00 + 0.05 * (1.0 - c1)));
  assign(out.v, Vec3(0.20 * w1 * c1, 0.10 * w2 * c2, 0.05 * w1 * s1));
  assign(out.a, Vec3(-0.20 * w1 * w1 * s1, -0.10 * w2 * w2 * s2, 0.05 * w1 * w1 * c1));
  return out;
}

}  // namespace pkmlab
