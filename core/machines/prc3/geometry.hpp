// The 3-PRC machine: Table 1 parameters and the geometry (docs/MODEL.md section 1).
#pragma once

#include <array>

#include "core/types.hpp"

namespace pkmlab::prc3 {

// Masses of the bodies (kg): platform, one slider, one leg.
struct Masses {
  double m_p = 3.982;
  double m_s = 1.297;
  double m_l = 0.906;

  Masses scaled(double factor) const { return {m_p * factor, m_s * factor, m_l * factor}; }
  // Throws ParameterError unless every mass is positive and finite. `prefix` names the section.
  void validate(const char* prefix = "masses") const;
};

// Table 1 of the paper (SI units; alpha in radians).
struct MachineParams {
  double a = 0.336;                 // base circle radius (m)
  double b = 0.152;                 // platform circle radius (m)
  double l = 0.400;                 // leg length (m)
  double alpha = 30.0 * kPi / 180;  // rail layout angle (rad)
  double d_max = 0.310;             // actuator stroke (m)
  double s_max = 0.250;             // C-joint stroke (m)
  double g = 9.807;                 // gravity (m/s^2)
  Masses masses;

  // Throws ParameterError naming the field, the value and the reason.
  void validate() const;
};

// Constant geometric data derived from MachineParams, for limb i = 0, 1, 2.
// Built only through make(), which validates: a Geometry always describes a machine.
class Geometry {
 public:
  static Geometry make(const MachineParams& params);

  const MachineParams& params() const { return params_; }
  double l() const { return params_.l; }
  double b() const { return params_.b; }
  double h0() const { return h0_; }  // home height sqrt(l^2 - (a-b)^2)
  Vec3 home() const { return Vec3(0.0, h0_, 0.0); }

  const Vec3& r(int i) const { return r_[i]; }     // radial unit vector
  const Vec3& A(int i) const { return A_[i]; }     // base point a r_i
  const Vec3& d0(int i) const { return d0_[i]; }   // rail direction
  const Vec3& s0(int i) const { return s0_[i]; }   // R and C joint axis
  const Mat3& P(int i) const { return P_[i]; }     // I - s0 s0^T
  const Mat3& s0_matrix() const { return s0m_; }   // rows s_i0^T (paper's s_0)
  double sin_alpha() const { return sin_alpha_; }  // std::sin(params().alpha)

 private:
  Geometry() = default;
  MachineParams params_;
  double h0_ = 0;
  double sin_alpha_ = 0;
  std::array<Vec3, 3> r_, A_, d0_, s0_;
  std::array<Mat3, 3> P_;
  Mat3 s0m_;
};

}  // namespace pkmlab::prc3
