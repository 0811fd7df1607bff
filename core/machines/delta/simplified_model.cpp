#include "core/machines/delta/simplified_model.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace pkmlab::delta {

void SimplifiedModel::validate() const {
  if (!std::isfinite(mass_factor_w) || mass_factor_w < 0.0 || mass_factor_w > 1.0)
    throw ParameterError("model.mass_factor_w", mass_factor_w, "must lie in [0, 1]");
}

LumpedParameters lumped_parameters(const MachineParams& params, const Vec3& w) {
  const Masses& m = params.masses;
  const ArmParams& arm = params.arm;
  LumpedParameters out;
  out.m_bar_p = m.m_platform + m.m_pair() * w.sum();
  for (int i = 0; i < 3; ++i) {
    const double m_elbow_end = m.m_elbow + (1.0 - w(i)) * m.m_pair();
    out.I_bar_a(i) = arm.arm_inertia_about_axis(m.m_arm) + arm.reflected_inertia() +
                     m_elbow_end * params.l1 * params.l1;
    out.K_bar_a(i) = params.g * (m.m_arm * arm.com_distance + m_elbow_end * params.l1);
  }
  return out;
}

Vec3 theta(const MachineParams& params, const SimplifiedModel& model) {
  const LumpedParameters lp = lumped_parameters(params, Vec3::Constant(model.mass_factor_w));
  return Vec3(lp.m_bar_p, lp.I_bar_a(0), lp.K_bar_a(0));
}

void task_space_dynamics(const Geometry& geom, const SimplifiedModel& model, const State& s,
                         const Vec3& xdot, TaskSpaceDynamics& result) {
  FixedTaskSpaceDynamics<3> out(result);
  const Vec3 th = theta(geom.params(), model);
  out.M.noalias() = th(1) * s.Jf.transpose() * s.Jf;
  out.M.diagonal().array() += th(0);
  out.C.noalias() = th(1) * s.Jf.transpose() * jdot(geom, s, xdot);
  out.G.noalias() = -th(2) * (s.Jf.transpose() * s.cos_q);
  out.G.z() += th(0) * geom.params().g;
}

Mat3 regressor(const Geometry& geom, const State& s, const Vec3& xdot, const Vec3& a,
               const Vec3& v) {
  Mat3 Y;
  Y.col(0) = a + Vec3(0.0, 0.0, geom.params().g);
  Y.col(1) = s.Jf.transpose() * (s.Jf * a + jdot(geom, s, xdot) * v);
  Y.col(2) = -(s.Jf.transpose() * s.cos_q);
  return Y;
}

Vec3 per_leg_inverse_dynamics(const Geometry& geom, const Vec3& w, const State& s, const Vec3& xdot,
                              const Vec3& xddot) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(w(i)) || w(i) < 0.0 || w(i) > 1.0)
      throw ParameterError("model.mass_factor_w" + std::to_string(i + 1), w(i),
                           "must lie in [0, 1]");
  const LumpedParameters lp = lumped_parameters(geom.params(), w);
  const Vec3 qddot = s.Jf * xddot + jdot_times_xdot(geom, s, xdot);
  // Task-space force M x_ddot + C x_dot + G, arm by arm.
  Vec3 fx = lp.m_bar_p * (xddot + Vec3(0.0, 0.0, geom.params().g));
  for (int i = 0; i < 3; ++i)
    fx += (lp.I_bar_a(i) * qddot(i) - lp.K_bar_a(i) * s.cos_q(i)) * s.Jf.row(i).transpose();
  return joint_forces(s, fx);
}

}  // namespace pkmlab::delta
