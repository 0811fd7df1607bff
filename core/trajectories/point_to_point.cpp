#include "core/trajectories/point_to_point.hpp"

#include <algorithm>
#include <cmath>

#include "core/errors.hpp"

namespace pkmlab {

MotionProfile MotionProfile::quintic(double length, double move_time) {
  if (!(length >= 0.0) || !std::isfinite(length))
    throw Error("point-to-point: the length must be finite and >= 0");
  if (!(move_time > 0.0) || !std::isfinite(move_time))
    throw Error("point-to-point: the quintic's move time must be positive");
  MotionProfile p;
  p.length_ = length;
  p.move_time_ = move_time;
  return p;
}

MotionProfile MotionProfile::s_curve(double length, double v_max, double a_max, double j_max) {
  if (!(length > 0.0) || !std::isfinite(length))
    throw Error("point-to-point: the s-curve needs a positive length");
  for (double x : {v_max, a_max, j_max})
    if (!(x > 0.0) || !std::isfinite(x))
      throw Error("point-to-point: v_max, a_max and j_max must be positive");
  MotionProfile p;
  p.s_curve_ = true;
  p.length_ = length;
  p.jmax_ = j_max;
  // Biagiotti-Melchiorri (3.30)-(3.33) with v0 = v1 = 0.
  double tj = 0, ta = 0, tv = 0;
  if (v_max * j_max >= a_max * a_max) {
    tj = a_max / j_max;
    ta = tj + v_max / a_max;
  } else {
    tj = std::sqrt(v_max / j_max);
    ta = 2 * tj;
  }
  tv = length / v_max - ta;
  if (tv < 0) {  // v_max is not reached
    tv = 0;
    tj = a_max / j_max;
    ta = (a_max * a_max / j_max +
          std::sqrt(std::pow(a_max, 4) / (j_max * j_max) + 4 * a_max * length)) /
         (2 * a_max);
    if (ta < 2 * tj) {  // nor a_max
      tj = std::cbrt(length / (2 * j_max));
      ta = 2 * tj;
    }
  }
  p.tj_ = tj;
  p.ta_ = ta;
  p.tv_ = tv;
  const double tc = ta - 2 * tj;
  const std::array<double, 7> dur = {tj, tc, tj, tv, tj, tc, tj};
  const std::array<double, 7> jerk = {j_max, 0, -j_max, 0, -j_max, 0, j_max};
  double s = 0, v = 0, a = 0, t = 0;
  for (int k = 0; k < 7; ++k) {
    p.t0_[k] = t;
    p.jerk_[k] = jerk[k];
    p.s0_[k] = s;
    p.v0_[k] = v;
    p.a0_[k] = a;
    const double h = dur[k], j = jerk[k];
    s += v * h + a * h * h / 2 + j * h * h * h / 6;
    v += a * h + j * h * h / 2;
    a += j * h;
    t += h;
  }
  p.t0_[7] = t;
  p.move_time_ = t;
  return p;
}

void MotionProfile::sample(double t, double& s, double& v, double& a, double* jerk) const {
  if (jerk) *jerk = 0;
  if (t <= 0) {
    s = v = a = 0;
    return;
  }
  if (t >= move_time_) {
    s = length_;
    v = a = 0;
    return;
  }
  if (!s_curve_) {
    const double T = move_time_, u = t / T, u2 = u * u, u3 = u2 * u;
    s = length_ * u3 * (10 - 15 * u + 6 * u2);
    v = length_ / T * 30 * u2 * (1 - 2 * u + u2);
    a = length_ / (T * T) * 60 * u * (1 - 3 * u + 2 * u2);
    if (jerk) *jerk = length_ / (T * T * T) * 60 * (1 - 6 * u + 6 * u2);
    return;
  }
  int k = 6;
  while (k > 0 && t < t0_[k]) --k;
  const double h = t - t0_[k], j = jerk_[k];
  s = s0_[k] + v0_[k] * h + a0_[k] * h * h / 2 + j * h * h * h / 6;
  v = v0_[k] + a0_[k] * h + j * h * h / 2;
  a = a0_[k] + j * h;
  if (jerk) *jerk = j;
}

PointToPointTrajectory::PointToPointTrajectory(const Vec3& from, const Vec3& to,
                                               MotionProfile profile, double t_start,
                                               double duration)
    : from_(from), to_(to), profile_(profile), t_start_(t_start), duration_(duration) {
  const double L = (to - from).norm();
  if (!(std::abs(L - profile.length()) <= 1e-12 * std::max(1.0, L)))
    throw Error("point-to-point: the profile's length differs from |B - A|");
  u_ = L > 0 ? Vec3((to - from) / L) : Vec3::Zero();
  if (!(t_start >= 0.0) || !std::isfinite(t_start))
    throw Error("point-to-point: the start time must be finite and >= 0");
}

TrajectoryPoint PointToPointTrajectory::sample(double t) const {
  double s = 0, v = 0, a = 0;
  profile_.sample(t - t_start_, s, v, a);
  TrajectoryPoint out;
  out.p = t - t_start_ >= profile_.move_time() ? to_ : Vec3(from_ + s * u_);
  out.v = v * u_;
  out.a = a * u_;
  return out;
}

std::string PointToPointTrajectory::label() const {
  return profile_.is_s_curve() ? "P2P (S-curve)" : "P2P (quintic)";
}

}  // namespace pkmlab
