// The Gough-Stewart platform (hexapod): its parameters and geometry (docs/MODEL.md section 10.1).
// Geometry, masses and centres of mass from a public MATLAB implementation of Harib &
// Srinivasan, "Kinematic and dynamic analysis of Stewart platform-based machine tool
// structures", Robotica 21 (2003), read with g = 9.81 m/s^2, Z-Y-X angles, spherical joints at
// both ends, the platform's largest moment about its normal and each leg body's two transverse
// moments averaged.
//
// World frame z up, gravity -z. Legs i = 1..6 (0..5 in code). Base joint centres
// B_i = r_b (cos b_i, sin b_i, 0), b_i = 120 deg floor(i / 2) - (-1)^i beta_b (20, 100, 140,
// 220, 260, 340 deg for beta_b = 20 deg); platform joint centres P_i = r_p (cos a_i, sin a_i, 0)
// in the platform frame (origin O at their circle's centre), a_i = 60 deg + 120 deg
// floor((i - 1) / 2) + (-1)^i beta_p (40, 80, 160, 200, 280, 320 deg). The three pairs are 120 deg
// apart on both, so sum_i P_i = 0 and sum_i P_i P_i^T = 3 r_p^2 diag(1, 1, 0) for any beta_p.
// Leg i joins B_i to O + R P_i. The pose is the position p of O and R = Rz(yaw) Ry(pitch)
// Rx(roll).
#pragma once

#include <array>

#include "core/types.hpp"

namespace pkmlab::hexapod {

// [v]x: the matrix of v x (.).
inline Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// Masses of the bodies (kg), the same in the prototype and the simplified model.
struct Masses {
  double m_platform = 8.08;  // the moving platform, centre of mass at O
  double m_cylinder = 2.991;  // one leg's cylinder (hinged at B_i)
  double m_rod = 0.553;       // one leg's piston rod (hinged at P_i)

  double m_leg() const { return m_cylinder + m_rod; }
  // Throws ParameterError unless every mass is positive and finite ("masses.<key>").
  void validate() const;
};

struct MachineParams {
  double r_b = 0.120;                     // base joints' circle radius (m)
  double r_p = 0.095;                     // platform joints' circle radius (m)
  double beta_b = 20.0 * kPi / 180.0;     // half the angle between a pair of base joints (rad)
  double beta_p = 20.0 * kPi / 180.0;     // the same on the platform (rad)
  double home_z = 0.39;                   // home: O at (0, 0, home_z), R = I (m)
  double L_min = 0.34, L_max = 0.46;      // the legs' length range (m)
  double cone_max = 45.0 * kPi / 180.0;   // a spherical joint's largest angle off its axis (rad)
  double min_clearance = 0.03;            // the least distance between two legs' axes (m)
  double g = 9.81;                        // m/s^2
  Masses masses;
  // The platform's principal moments about O, in the platform frame (kg m^2).
  Vec3 platform_inertia = Vec3(0.0772, 0.0772, 0.1194);

  // Throws ParameterError naming the parameter's configuration path, the value and the reason.
  void validate() const;
};

// Constant geometric data of the legs i = 0..5. Built only through make(), which validates
// (including that home is reachable, regular and inside the joint ranges).
class Geometry {
 public:
  static Geometry make(const MachineParams& params);

  const MachineParams& params() const { return params_; }
  const Vec3& B(int i) const { return B_[i]; }  // base joint centre (world)
  const Vec3& P(int i) const { return P_[i]; }  // platform joint centre (platform frame)

 private:
  Geometry() = default;
  MachineParams params_;
  std::array<Vec3, 6> B_, P_;
};

}  // namespace pkmlab::hexapod
