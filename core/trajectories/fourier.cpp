#include "core/trajectories/fourier.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace pkmlab {

FourierTrajectory::FourierTrajectory(const Vec3& centre, double base_frequency_hz,
                                     const Coefficients& a, const Coefficients& b, double duration)
    : c_(centre), f_(base_frequency_hz), duration_(duration), a_(a), b_(b) {
  if (!(f_ > 0.0) || !std::isfinite(f_))
    throw Error("fourier: the base frequency must be positive");
  if (!(duration > 0.0) || !std::isfinite(duration))
    throw Error("fourier: the duration must be positive");
  if (a.cols() < 1 || a.cols() != b.cols())
    throw Error("fourier: a and b need the same number (>= 1) of harmonics");
  if (!a.allFinite() || !b.allFinite() || !centre.allFinite())
    throw Error("fourier: the centre and coefficients must be finite");
}

TrajectoryPoint FourierTrajectory::sample(double t) const {
  const double w = 2 * kPi * f_;
  TrajectoryPoint out;
  out.p = c_;
  out.v = Vec3::Zero();
  out.a = Vec3::Zero();
  for (Eigen::Index l = 0; l < a_.cols(); ++l) {
    const double wl = w * static_cast<double>(l + 1);
    const double s = std::sin(wl * t), c = std::cos(wl * t);
    const Vec3 pa = a_.col(l), pb = b_.col(l);
    out.p += s * pa + c * pb;
    out.v += wl * (c * pa - s * pb);
    out.a += -wl * wl * (s * pa + c * pb);
  }
  return out;
}

}  // namespace pkmlab
