#include "core/machines/prc3/simplified_model.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace pkmlab::prc3 {

void SimplifiedModel::validate() const {
  masses.validate("masses");
  if (!std::isfinite(mass_factor_w) || mass_factor_w < 0.0 || mass_factor_w > 1.0)
    throw ParameterError("model.mass_factor_w", mass_factor_w, "must lie in [0, 1]");
  if (!std::isfinite(g) || g < 0.0)
    throw ParameterError("machine.g", g, "must be finite and non-negative");
}

void task_space_dynamics(const Geometry& geom, const SimplifiedModel& model, const State& s,
                         const Vec3& xdot, TaskSpaceDynamics& result) {
  FixedTaskSpaceDynamics<3> out(result);
  const double ms = model.m_bar_s(), mp = model.m_bar_p();
  const Mat3& s0 = geom.s0_matrix();
  const double kappa_ml = model.ml_coefficient() * model.masses.m_l;
  // Eq. 20a: M_x = m_s J^T J + m_p I - s_0^T M_l s_0
  out.M.noalias() = ms * s.Jf.transpose() * s.Jf;
  out.M.diagonal().array() += mp;
  out.M.noalias() -= kappa_ml * s0.transpose() * s0;
  // Eq. 20b: C_x = m_s J^T J_dot
  out.C.noalias() = ms * s.Jf.transpose() * jdot(geom, s, xdot);
  // Eq. 20c: G_x = -m_s g sin(alpha) J^T 1 + m_p g y_hat
  const double sa = geom.sin_alpha();
  out.G.noalias() = (-ms * model.g * sa) * s.Jf.transpose() * Vec3::Ones();
  out.G.y() += mp * model.g;
}

Mat3 regressor(const Geometry& geom, const SimplifiedModel& model, const State& s, const Vec3& xdot,
               const Vec3& a, const Vec3& v) {  // Eq. 46
  const double sa = geom.sin_alpha();
  const Mat3& s0 = geom.s0_matrix();
  Mat3 Y;
  Y.col(0) = s.Jf.transpose() * (s.Jf * a + jdot(geom, s, xdot) * v) -
             model.g * sa * (s.Jf.transpose() * Vec3::Ones());
  Y.col(1) = a + Vec3(0.0, model.g, 0.0);
  Y.col(2) = -model.ml_coefficient() * (s0.transpose() * (s0 * a));
  return Y;
}

Vec3 per_leg_inverse_dynamics(const Geometry& geom, const SimplifiedModel& model, const Vec3& w,
                              const State& s, const Vec3& xdot, const Vec3& xddot) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(w(i)) || w(i) < 0.0 || w(i) > 1.0)
      throw ParameterError("model.mass_factor_w" + std::to_string(i + 1), w(i),
                           "must lie in [0, 1]");
  const Masses& m = model.masses;
  const double mp = m.m_p + m.m_l * w.sum();
  const Vec3 ms = Vec3::Constant(m.m_s) + m.m_l * (Vec3::Ones() - w);
  const double sa = geom.sin_alpha();
  const Vec3 jdv = jdot_times_xdot(geom, s, xdot);
  const Vec3 jxdd = s.Jf * xddot;
  // Task-space force M x_ddot + C x_dot + G, leg by leg.
  Vec3 fx = mp * (xddot + Vec3(0.0, model.g, 0.0));
  for (int i = 0; i < 3; ++i) {
    const double kappa = model.ml_reading == MlReading::Consistent ? w(i) : 0.5;
    const Vec3& si = geom.s0(i);
    fx += ms(i) * (jxdd(i) + jdv(i) - model.g * sa) * s.Jf.row(i).transpose();
    fx -= kappa * m.m_l * si * si.dot(xddot);
  }
  return joint_forces(s, fx);
}

}  // namespace pkmlab::prc3
