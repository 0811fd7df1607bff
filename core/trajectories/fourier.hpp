// A finite Fourier series per axis (docs/MODEL.md section 8.3; the excitation trajectories of
// J. Swevers, C. Ganseman, D. B. Tukel, J. De Schutter, H. Van Brussel, "Optimal robot
// excitation and identification", IEEE Trans. Robotics and Automation 13(5), 1997):
//   p_i(t) = c_i + sum_{l=1..L} [ a_il sin(l w t) + b_il cos(l w t) ],   w = 2 pi f
// periodic with period 1 / f, so defined (and bounded) for every t; analytic derivatives.
#pragma once

#include <string>

#include "core/trajectory.hpp"

namespace pkmlab {

class FourierTrajectory final : public Trajectory {
 public:
  using Coefficients = Eigen::Matrix<double, 3, Eigen::Dynamic>;  // row i = axis, column l-1
  // Throws Error for a bad frequency or duration, a and b of different shapes, or no harmonic.
  FourierTrajectory(const Vec3& centre, double base_frequency_hz, const Coefficients& a,
                    const Coefficients& b, double duration);
  TrajectoryPoint sample(double t) const override;
  double duration() const override { return duration_; }
  std::string name() const override { return "fourier"; }
  std::string label() const override { return "Fourier excitation"; }
  int harmonics() const { return static_cast<int>(a_.cols()); }
  const Vec3& centre() const { return c_; }
  double base_frequency_hz() const { return f_; }
  const Coefficients& a() const { return a_; }
  const Coefficients& b() const { return b_; }

 private:
  Vec3 c_;
  double f_, duration_;
  Coefficients a_, b_;
};

}  // namespace pkmlab
