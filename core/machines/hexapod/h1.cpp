#include "core/machines/hexapod/h1.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace pkmlab {

namespace {

// a sin(k 2 pi t) + offset and its two derivatives.
struct Harmonic {
  double value, rate, accel;
};
Harmonic sine(double amplitude, double k, double t, double offset = 0.0) {
  const double w = 2.0 * kPi * k;
  return {offset + amplitude * std::sin(w * t), amplitude * w * std::cos(w * t),
          -amplitude * w * w * std::sin(w * t)};
}

}  // namespace

TrajectoryPoint HexapodH1Trajectory::sample(double t) const {
  constexpr double kDeg = kPi / 180.0;
  const double w = 2.0 * kPi;
  const Harmonic x = sine(0.02, 1.0, t);
  const Harmonic y{0.02 * (1.0 - std::cos(w * t)), 0.02 * w * std::sin(w * t),
                   0.02 * w * w * std::cos(w * t)};
  const Harmonic z = sine(0.01, 2.0, t, 0.39);
  const Harmonic roll = sine(5.0 * kDeg, 1.0, t), pitch = sine(4.0 * kDeg, 2.0, t),
                 yaw = sine(8.0 * kDeg, 1.0, t);

  const Eigen::AngleAxisd Rz(yaw.value, Vec3::UnitZ()), Ry(pitch.value, Vec3::UnitY()),
      Rx(roll.value, Vec3::UnitX());
  const Eigen::Quaterniond q = (Rz * Ry * Rx).normalized();
  const Vec3 ez = Vec3::UnitZ();
  const Vec3 ay = Rz * Vec3::UnitY(), ax = Rz * (Ry * Vec3::UnitX());
  const Vec3 omega = yaw.rate * ez + pitch.rate * ay + roll.rate * ax;
  const Vec3 alpha = yaw.accel * ez + pitch.accel * ay + roll.accel * ax +
                     pitch.rate * yaw.rate * ez.cross(ay) +
                     roll.rate * (yaw.rate * ez + pitch.rate * ay).cross(ax);

  TrajectoryPoint out;
  out.p.resize(7);
  out.p << x.value, y.value, z.value, q.w(), q.x(), q.y(), q.z();
  out.v.resize(6);
  out.v << x.rate, y.rate, z.rate, omega;
  out.a.resize(6);
  out.a << x.accel, y.accel, z.accel, alpha;
  return out;
}

}  // namespace pkmlab
