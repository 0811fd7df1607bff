#include "core/machines/prc3/geometry.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace pkmlab::prc3 {

namespace {
void require_positive(const std::string& field, double v) {
  if (!std::isfinite(v)) throw ParameterError(field, v, "must be a finite number");
  if (!(v > 0.0)) throw ParameterError(field, v, "must be positive");
}
}  // namespace

void Masses::validate(const char* prefix) const {
  const std::string p = std::string(prefix) + ".";
  require_positive(p + "m_p", m_p);
  require_positive(p + "m_s", m_s);
  require_positive(p + "m_l", m_l);
}

void MachineParams::validate() const {
  require_positive("machine.a", a);
  require_positive("machine.b", b);
  require_positive("machine.l", l);
  require_positive("machine.d_max", d_max);
  require_positive("machine.s_max", s_max);
  if (!std::isfinite(g) || g < 0.0)
    throw ParameterError("machine.g", g, "must be finite and non-negative");
  if (!std::isfinite(alpha) || !(alpha > 0.0) || !(alpha < kPi / 2))
    throw ParameterError("machine.alpha_deg", alpha * 180 / kPi,
                         "layout angle must lie strictly between 0 and 90 degrees");
  if (!(l > std::abs(a - b)))
    throw ParameterError("machine.l", l,
                         "leg too short to reach the platform: home needs l > |a - b| = " +
                             ParameterError::format_value(std::abs(a - b)) + " m");
  masses.validate("masses");
}

Geometry Geometry::make(const MachineParams& params) {
  params.validate();
  Geometry g;
  g.params_ = params;
  g.h0_ = std::sqrt(params.l * params.l - (params.a - params.b) * (params.a - params.b));
  g.sin_alpha_ = std::sin(params.alpha);
  const Vec3 y_hat(0, 1, 0);
  for (int i = 0; i < 3; ++i) {
    const double phi = 2.0 * kPi * i / 3.0;
    g.r_[i] = Vec3(std::sin(phi), 0.0, std::cos(phi));
    g.A_[i] = params.a * g.r_[i];
    g.d0_[i] = std::cos(params.alpha) * g.r_[i] - std::sin(params.alpha) * y_hat;
    g.s0_[i] = y_hat.cross(g.r_[i]);
    g.P_[i] = Mat3::Identity() - g.s0_[i] * g.s0_[i].transpose();
    g.s0m_.row(i) = g.s0_[i].transpose();
  }
  return g;
}

}  // namespace pkmlab::prc3
