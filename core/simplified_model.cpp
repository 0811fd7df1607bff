#include "core/simplified_model.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace pkmlab {

void SimplifiedModel::validate() const {
  masses.validate("model.masses");
  if (!std::isfinite(mass_factor_w) || mass_factor_w < 0.0 || mass_factor_w > 1.0)
    throw ParameterError("model.mass_factor_w", mass_factor_w, "must lie in [0, 1]");
  if (!std::isfinite(g) || g < 0.0)
    throw ParameterError("model.g", g, "must be finite and non-negative");
}

void task_space_dynamics(const Geometry& geom, const SimplifiedModel& model,
                         const KinematicState& s, const Vec3& xdot, TaskSpaceDynamics& out) {
  const double ms = model.m_bar_s(), mp = model.m_bar_p();
  const Mat3& s0 = geom.s0_matrix();
  const double kappa_ml = model.ml_coefficient() * model.masses.m_l;
  // Eq. 20a: M_x = m_s J^T J + m_p I - s_0^T M_l s_0
  out.M.noalias() = ms * s.J.transpose() * s.J;
  out.M.diagonal().array() += mp;
  out.M.noalias() -= kappa_ml * s0.transpose() * s0;
  // Eq. 20b: C_x = m_s J^T J_dot
  out.C.noalias() = ms * s.J.transpose() * jdot(geom, s, xdot);
  // Eq. 20c: G_x = -m_s g sin(alpha) J^T 1 + m_p g y_hat
  const double sa = std::sin(geom.params().alpha);
  out.G.noalias() = (-ms * model.g * sa) * s.J.transpose() * Vec3::Ones();
  out.G.y() += mp * model.g;
}

Mat3 regressor(const Geometry& geom, const SimplifiedModel& model, const KinematicState& s,
               const Vec3& xdot, const Vec3& a, const Vec3& v) {  // Eq. 46
  const double sa = std::sin(geom.params().alpha);
  const Mat3& s0 = geom.s0_matrix();
  Mat3 Y;
  Y.col(0) = s.J.transpose() * (s.J * a + jdot(geom, s, xdot) * v) -
             model.g * sa * (s.J.transpose() * Vec3::Ones());
  Y.col(1) = a + Vec3(0.0, model.g, 0.0);
  Y.col(2) = -model.ml_coefficient() * (s0.transpose() * (s0 * a));
  return Y;
}

Vec3 simplified_inverse_dynamics(const Geometry& geom, const SimplifiedModel& model,
                                 const KinematicState& s, const Vec3& xdot, const Vec3& xddot) {
  TaskSpaceDynamics d;
  task_space_dynamics(geom, model, s, xdot, d);
  return joint_forces(s, d.M * xddot + d.C * xdot + d.G);
}

Vec3 simplified_forward_dynamics(const Geometry& geom, const SimplifiedModel& model,
                                 const KinematicState& s, const Vec3& xdot, const Vec3& f) {
  TaskSpaceDynamics d;
  task_space_dynamics(geom, model, s, xdot, d);
  return d.M.llt().solve(s.J.transpose() * f - d.C * xdot - d.G);
}

}  // namespace pkmlab
