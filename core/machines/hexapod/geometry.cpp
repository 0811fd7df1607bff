#include "core/machines/hexapod/geometry.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/machines/hexapod/kinematics.hpp"

namespace pkmlab::hexapod {

namespace {

void require_positive(const std::string& field, double v) {
  if (!std::isfinite(v)) throw ParameterError(field, v, "must be a finite number");
  if (!(v > 0.0)) throw ParameterError(field, v, "must be positive");
}

double deg(double rad) { return rad * 180.0 / kPi; }

// An angle in degrees in the open interval (0, limit_deg).
void require_angle(const std::string& field, double rad, double limit_deg) {
  if (!std::isfinite(rad) || !(rad > 0.0) || !(deg(rad) < limit_deg))
    throw ParameterError(field, deg(rad),
                         "must lie strictly between 0 and " + std::to_string(int(limit_deg)) +
                             " deg");
}

}  // namespace

void Masses::validate() const {
  require_positive("masses.m_platform", m_platform);
  require_positive("masses.m_cylinder", m_cylinder);
  require_positive("masses.m_rod", m_rod);
}

void MachineParams::validate() const {
  require_positive("machine.r_b", r_b);
  require_positive("machine.r_p", r_p);
  // Below 60 deg the three pairs stay apart (each pair spans 2 beta about its direction).
  require_angle("machine.beta_b_deg", beta_b, 60.0);
  require_angle("machine.beta_p_deg", beta_p, 60.0);
  require_positive("machine.home_z", home_z);
  require_positive("machine.L_min", L_min);
  if (!std::isfinite(L_max) || !(L_max > L_min))
    throw ParameterError("machine.L_max", L_max, "must be finite and above machine.L_min");
  require_angle("machine.cone_max_deg", cone_max, 90.0);
  if (!std::isfinite(min_clearance) || min_clearance < 0.0)
    throw ParameterError("machine.min_clearance", min_clearance,
                         "must be finite and non-negative");
  if (!std::isfinite(g) || g < 0.0)
    throw ParameterError("machine.g", g, "must be finite and non-negative");
  masses.validate();
  const char* names[3] = {"inertia.platform_ixx", "inertia.platform_iyy", "inertia.platform_izz"};
  for (int k = 0; k < 3; ++k) require_positive(names[k], platform_inertia(k));
  // Principal moments of a rigid body obey the triangle inequality.
  for (int k = 0; k < 3; ++k) {
    const double others = platform_inertia((k + 1) % 3) + platform_inertia((k + 2) % 3);
    if (!(platform_inertia(k) <= others))
      throw ParameterError(names[k], platform_inertia(k),
                           "a body's principal moment cannot exceed the sum of the other two (" +
                               ParameterError::format_value(others) + " kg m^2)");
  }
}

Geometry Geometry::make(const MachineParams& params) {
  params.validate();
  Geometry g;
  g.params_ = params;
  for (int i = 1; i <= 6; ++i) {
    const double sign = (i % 2 == 0) ? 1.0 : -1.0;  // (-1)^i
    const double b = 2.0 * kPi / 3.0 * (i / 2) - sign * params.beta_b;
    const double a = kPi / 3.0 + 2.0 * kPi / 3.0 * ((i - 1) / 2) + sign * params.beta_p;
    g.B_[i - 1] = params.r_b * Vec3(std::cos(b), std::sin(b), 0.0);
    g.P_[i - 1] = params.r_p * Vec3(std::cos(a), std::sin(a), 0.0);
  }
  // Home must describe a working machine: regular and inside the legs' range.
  State s;
  try {
    compute_kinematics(g, pose_of(Vec3(0.0, 0.0, params.home_z), Mat3::Identity()), s);
  } catch (const KinematicsError& e) {
    throw ParameterError("machine.home_z", params.home_z,
                         std::string("home is not a regular pose of this geometry: ") + e.what());
  }
  for (int i = 0; i < 6; ++i) {
    if (s.qf(i) < params.L_min)
      throw ParameterError("machine.L_min", params.L_min,
                           "home needs L = " + ParameterError::format_value(s.qf(i)) +
                               " m inside the legs' range");
    if (s.qf(i) > params.L_max)
      throw ParameterError("machine.L_max", params.L_max,
                           "home needs L = " + ParameterError::format_value(s.qf(i)) +
                               " m inside the legs' range");
  }
  return g;
}

}  // namespace pkmlab::hexapod
