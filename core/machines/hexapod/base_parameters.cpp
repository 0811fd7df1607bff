#include "core/machines/hexapod/base_parameters.hpp"

#include "core/machines/hexapod/simplified_model.hpp"

namespace pkmlab::hexapod {

BaseTheta base_parameters(const MachineParams& params, const LegBodies& legs) {
  const Masses& m = params.masses;
  const double r2 = params.r_p * params.r_p;
  const Vec3& I = params.platform_inertia;
  BaseTheta th;
  th << m.m_platform + 6.0 * m.m_rod, I.x() + 3.0 * m.m_rod * r2, I.y() + 3.0 * m.m_rod * r2,
      I.z() + 6.0 * m.m_rod * r2,
      legs.cylinder_inertia + m.m_cylinder * legs.cylinder_com * legs.cylinder_com +
          legs.rod_inertia + m.m_rod * legs.rod_com * legs.rod_com,
      m.m_rod * legs.rod_com, m.m_cylinder * legs.cylinder_com;
  return th;
}

BaseRegressor base_regressor(const Geometry& geom, const State& s, const Vec6& xdot,
                             const Vec6& xddot) {
  BaseRegressor Y;
  Y.leftCols<4>() = regressor(geom, s, xdot, xddot, xdot);
  Y.rightCols<3>().setZero();
  const double g = geom.params().g;
  const Vec3 ez = Vec3::UnitZ();
  const Vec3 v = xdot.head<3>(), w = xdot.tail<3>(), a = xddot.head<3>(), al = xddot.tail<3>();
  for (int i = 0; i < 6; ++i) {
    const Vec3& r = s.r[i];
    const Vec3& n = s.n[i];
    const double L = s.qf(i);
    Eigen::Matrix<double, 3, 6> Au;
    Au.leftCols<3>().setIdentity();
    Au.rightCols<3>() = -skew(r);
    const Eigen::Matrix<double, 3, 6> An = (Mat3::Identity() - n * n.transpose()) * Au / L;
    const Vec3 u = v + w.cross(r);
    const Vec3 udot = a + al.cross(r) + w.cross(w.cross(r));
    const double Ldot = n.dot(u);
    const Vec3 ndot = (u - n * Ldot) / L;
    const double Lddot = L * ndot.squaredNorm() + n.dot(udot);
    const Vec3 nddot = (udot - n * Lddot - 2.0 * ndot * Ldot) / L;
    const Vec6 Ang = g * An.transpose() * ez;
    Y.col(4) += An.transpose() * nddot;
    Y.col(5) -= Au.transpose() * nddot + An.transpose() * udot + Ang;
    Y.col(6) += Ang;
  }
  return Y;
}

}  // namespace pkmlab::hexapod
