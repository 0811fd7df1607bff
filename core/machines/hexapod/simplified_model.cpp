#include "core/machines/hexapod/simplified_model.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "core/machines/fixed_state.hpp"

namespace pkmlab::hexapod {

void SimplifiedModel::validate() const {
  if (!std::isfinite(mass_factor_w) || mass_factor_w < 0.0 || mass_factor_w > 1.0)
    throw ParameterError("model.mass_factor_w", mass_factor_w, "must lie in [0, 1]");
}

Theta theta(const MachineParams& params, const SimplifiedModel& model) {
  const double wm = model.mass_factor_w * params.masses.m_leg(), r2 = params.r_p * params.r_p;
  const Vec3& I = params.platform_inertia;
  return Theta(params.masses.m_platform + 6.0 * wm, I.x() + 3.0 * wm * r2, I.y() + 3.0 * wm * r2,
               I.z() + 6.0 * wm * r2);
}

void task_space_dynamics(const Geometry& geom, const SimplifiedModel& model, const State& s,
                         const Vec6& xdot, TaskSpaceDynamics& out) {
  const Theta th = theta(geom.params(), model);
  const Mat3 IO = s.R * th.tail<3>().asDiagonal() * s.R.transpose();
  const Vec3 w = xdot.tail<3>();
  FixedTaskSpaceDynamics<6> d(out);
  d.M.setZero();
  d.M.topLeftCorner<3, 3>() = th(0) * Mat3::Identity();
  d.M.bottomRightCorner<3, 3>() = IO;
  d.C.setZero();
  const Mat3 W = skew(w);
  d.C.bottomRightCorner<3, 3>() = 0.5 * (W * IO - IO * W - skew(IO * w));
  d.G.setZero();
  d.G(2) = th(0) * geom.params().g;
}

RegressorMatrix regressor(const Geometry& geom, const State& s, const Vec6& xdot, const Vec6& a,
                          const Vec6& v) {
  const Vec3 w = xdot.tail<3>(), aw = a.tail<3>(), vw = v.tail<3>();
  RegressorMatrix Y = RegressorMatrix::Zero();
  Y.block<3, 1>(0, 0) = a.head<3>() + Vec3(0.0, 0.0, geom.params().g);
  const Vec3 wxv = w.cross(vw);
  for (int k = 0; k < 3; ++k) {
    const Vec3 rk = s.R.col(k);
    Y.block<3, 1>(3, k + 1) = rk * rk.dot(aw) + 0.5 * (w.cross(rk) * rk.dot(vw) - rk * rk.dot(wxv) -
                                                       rk.dot(w) * rk.cross(vw));
  }
  return Y;
}

Vec6 per_leg_inverse_dynamics(const Geometry& geom, const Vec6& w, const State& s,
                              const Vec6& xdot, const Vec6& xddot) {
  const MachineParams& m = geom.params();
  const double ml = m.masses.m_leg();
  double mass = m.masses.m_platform;
  Vec3 mc = Vec3::Zero();
  Mat3 IO = s.R * m.platform_inertia.asDiagonal() * s.R.transpose();
  for (int i = 0; i < 6; ++i) {
    const double mi = w(i) * ml;
    const Vec3& r = s.r[i];
    mass += mi;
    mc += mi * r;
    IO += mi * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  }
  const Vec3 om = xdot.tail<3>(), alpha = xddot.tail<3>();
  const Vec3 ag = xddot.head<3>() + Vec3(0.0, 0.0, m.g);
  Vec6 fx;
  fx.head<3>() = mass * ag + alpha.cross(mc) + om.cross(om.cross(mc));
  fx.tail<3>() = IO * alpha + om.cross(IO * om) + mc.cross(ag);
  return s.Jf_inv.transpose() * fx;
}

}  // namespace pkmlab::hexapod
