#include "core/machines/delta/geometry.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/machines/delta/kinematics.hpp"

namespace pkmlab::delta {

namespace {

void require_positive(const std::string& field, double v) {
  if (!std::isfinite(v)) throw ParameterError(field, v, "must be a finite number");
  if (!(v > 0.0)) throw ParameterError(field, v, "must be positive");
}

void require_non_negative(const std::string& field, double v) {
  if (!std::isfinite(v) || v < 0.0)
    throw ParameterError(field, v, "must be finite and non-negative");
}

double deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace

void Masses::validate() const {
  require_positive("masses.m_platform", m_platform);
  require_positive("masses.m_arm", m_arm);
  require_positive("masses.m_elbow", m_elbow);
  require_positive("masses.m_bar", m_bar);
}

void MachineParams::validate() const {
  require_positive("machine.r0", r0);
  require_positive("machine.r3", r3);
  require_positive("machine.l1", l1);
  require_positive("machine.l2", l2);
  if (!std::isfinite(g) || g < 0.0)
    throw ParameterError("machine.g", g, "must be finite and non-negative");
  if (!std::isfinite(q_min) || !(q_min > -kPi) || !(q_min < kPi))
    throw ParameterError("machine.q_min_deg", deg(q_min), "must lie strictly within +-180 deg");
  if (!std::isfinite(q_max) || !(q_max > q_min) || !(q_max <= kPi))
    throw ParameterError("machine.q_max_deg", deg(q_max),
                         "must lie above machine.q_min_deg and at most at 180 deg");
  masses.validate();
  require_positive("arm.com_distance", arm.com_distance);
  if (!(arm.com_distance <= l1))
    throw ParameterError("arm.com_distance", arm.com_distance,
                         "the upper arm's centre of mass must lie between the motor axis and the "
                         "elbow (at most machine.l1 = " +
                             ParameterError::format_value(l1) + " m)");
  require_non_negative("arm.inertia", arm.inertia);
  require_positive("drive.gear_ratio", arm.gear_ratio);
  require_non_negative("drive.gearbox_inertia", arm.gearbox_inertia);
  require_non_negative("drive.motor_inertia", arm.motor_inertia);
}

Geometry Geometry::make(const MachineParams& params) {
  params.validate();
  Geometry g;
  g.params_ = params;
  const Vec3 ez(0, 0, 1);
  for (int i = 0; i < 3; ++i) {
    const double phi = 2.0 * kPi * i / 3.0;
    g.e_[i] = Vec3(std::cos(phi), std::sin(phi), 0.0);
    g.a_[i] = ez.cross(g.e_[i]);
    g.A_[i] = params.r0 * g.e_[i];
  }
  // Home must describe a working machine: reachable, regular, inside the joint range.
  State s;
  try {
    compute_kinematics(g, home(), s);
  } catch (const KinematicsError& e) {
    throw ParameterError("machine.l2", params.l2,
                         std::string("home p = (0, 0, -1) m is not a regular pose of these "
                                     "lengths (machine.r0, r3, l1, l2): ") +
                             e.what());
  }
  for (int i = 0; i < 3; ++i) {
    if (s.qf(i) < params.q_min)
      throw ParameterError("machine.q_min_deg", deg(params.q_min),
                           "home needs q = " + ParameterError::format_value(deg(s.qf(i))) +
                               " deg inside the joint range");
    if (s.qf(i) > params.q_max)
      throw ParameterError("machine.q_max_deg", deg(params.q_max),
                           "home needs q = " + ParameterError::format_value(deg(s.qf(i))) +
                               " deg inside the joint range");
  }
  return g;
}

}  // namespace pkmlab::delta
