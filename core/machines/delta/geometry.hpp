// The Delta robot: its parameters and geometry (docs/MODEL.md section 6.1). Frame: z up, gravity
// -z; the motor axes lie in the plane z = 0. Arm i (i = 0, 1, 2 here, 1, 2, 3 in the docs) at
// azimuth phi_i = 120 deg i: e_i = [cos phi_i, sin phi_i, 0], motor axis through A_i = r0 e_i
// along a_i = e_z x e_i; q_i is the upper arm's angle below the horizontal, the elbow
// B_i = A_i + l1 (cos q_i e_i - sin q_i e_z); the platform (centre p) translates, its joint points
// are C_i = p + r3 e_i and |C_i - B_i| = l2. Defaults: the 3-DOF Autonox RL5-1450 of CIIRC
// (Alikoc et al.; testbedCIIRC/delta-robot-public).
#pragma once

#include <array>

#include "core/types.hpp"

namespace pkmlab::delta {

// Masses of the bodies (kg), the same in the prototype and the simplified model.
struct Masses {
  double m_platform = 2.916;  // the moving platform
  double m_arm = 3.696;       // one upper arm
  double m_elbow = 0.226;     // the elbow pins of one arm, a point mass at B_i
  double m_bar = 0.525;       // one bar of a forearm pair (a parallelogram of two bars)

  double m_pair() const { return 2.0 * m_bar; }
  // Throws ParameterError unless every mass is positive and finite ("masses.<key>").
  void validate() const;
};

// The upper arm and its drive, exact in both models.
struct ArmParams {
  double com_distance = 0.2463;  // centre of mass from the motor axis, along the arm (m)
  double inertia = 0.0654;       // centroidal, about the axis parallel to the motor axis (kg m^2)
  double gear_ratio = 55.0;      // motor turns per arm turn
  double gearbox_inertia = 2.07e-4;  // on the motor side (kg m^2)
  double motor_inertia = 0.0;        // the motor's rotor (kg m^2)

  // The drive's inertia seen by the arm: ratio^2 (gearbox + motor).
  double reflected_inertia() const {
    return gear_ratio * gear_ratio * (gearbox_inertia + motor_inertia);
  }
  // The arm's own inertia about the motor axis (without the drive).
  double arm_inertia_about_axis(double m_arm) const {
    return inertia + m_arm * com_distance * com_distance;
  }
};

struct MachineParams {
  double r0 = 0.330;                   // motor axes' distance from the centre (m)
  double r3 = 0.125;                   // platform joints' distance from the platform centre (m)
  double l1 = 0.420;                   // upper arm, motor axis to elbow (m)
  double l2 = 1.055;                   // forearm, elbow to platform joint (m)
  double q_min = -40.0 * kPi / 180.0;  // joint range (rad)
  double q_max = 90.0 * kPi / 180.0;
  double g = 9.81;  // m/s^2
  Masses masses;
  ArmParams arm;

  // Throws ParameterError naming the parameter's configuration path, the value and the reason.
  void validate() const;
};

// Constant geometric data of arm i = 0, 1, 2. Built only through make(), which validates
// (including that home is reachable, regular and inside the joint range).
class Geometry {
 public:
  static Geometry make(const MachineParams& params);

  const MachineParams& params() const { return params_; }
  double l1() const { return params_.l1; }
  double l2() const { return params_.l2; }
  double r3() const { return params_.r3; }
  static Vec3 home() { return Vec3(0.0, 0.0, -1.0); }  // p(0) of the path D1

  const Vec3& e(int i) const { return e_[i]; }  // radial unit vector
  const Vec3& a(int i) const { return a_[i]; }  // motor axis e_z x e_i
  const Vec3& A(int i) const { return A_[i]; }  // r0 e_i

 private:
  Geometry() = default;
  MachineParams params_;
  std::array<Vec3, 3> e_, a_, A_;
};

}  // namespace pkmlab::delta
