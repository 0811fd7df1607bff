// The Delta's kinematics (docs/MODEL.md section 6.2) against independent computations: the
// closed-form IK against the three-sphere FK and the Newton FK, its root against a scan of the
// closure equation, J, J_dot x_dot and J_dot against finite differences of IK, the passive-joint
// Jacobian against finite differences of the forearms' directions; the path D1; the parameters'
// validation.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "tests/delta/delta_support.hpp"

namespace pkmlab::delta {
namespace {

using testing::rel_err;

// The roots in (-pi, pi] of the closure of arm i, f(q) = |C_i - B_i(q)|^2 - l2^2, by a scan of
// 20000 steps and bisection: no formula shared with the IK.
std::vector<double> closure_roots(const Geometry& g, const Vec3& p, int i) {
  const Vec3 C = p + g.r3() * g.e(i);
  auto f = [&](double q) {
    const Vec3 B = g.A(i) + g.l1() * (std::cos(q) * g.e(i) - std::sin(q) * Vec3::UnitZ());
    return (C - B).squaredNorm() - g.l2() * g.l2();
  };
  std::vector<double> roots;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    double a = -kPi + 2 * kPi * k / n, b = -kPi + 2 * kPi * (k + 1) / n;
    if ((f(a) > 0) == (f(b) > 0)) continue;
    for (int it = 0; it < 200 && b - a > 1e-16; ++it) {
      const double m = 0.5 * (a + b);
      ((f(m) > 0) == (f(a) > 0) ? a : b) = m;
    }
    roots.push_back(0.5 * (a + b));
  }
  return roots;
}

TEST(DeltaKinematics, InverseKinematicsIsTheElbowsOutRootOfTheClosure) {
  const auto m = testing::default_delta();
  testing::RandomStates rs(1);
  for (int k = 0; k < 30; ++k) {
    const Vec3 p = k == 0 ? Vec3(m->home()) : rs.position();
    const Vec3 q = m->inverse_kinematics(p);
    for (int i = 0; i < 3; ++i) {
      const std::vector<double> roots = closure_roots(m->geometry(), p, i);
      ASSERT_EQ(roots.size(), 2u) << "p = " << p.transpose();
      const double out = std::cos(roots[0]) > std::cos(roots[1]) ? roots[0] : roots[1];
      EXPECT_NEAR(q(i), out, 1e-12) << "arm " << i + 1 << ", p = " << p.transpose();
    }
  }
}

// FK(IK(p)) = p by the classical closed form (three spheres) and by Newton from a guess 5 mm off.
TEST(DeltaKinematics, InverseKinematicsAgreesWithBothForwardKinematics) {
  const auto m = testing::default_delta();
  testing::RandomStates rs(2);
  double worst_spheres = 0, worst_newton = 0;
  for (int k = 0; k < 300; ++k) {
    const Vec3 p = rs.position();
    const Vec3 q = m->inverse_kinematics(p);
    worst_spheres =
        std::max(worst_spheres, (forward_kinematics_three_spheres(m->geometry(), q) - p).norm());
    const FkResult r = m->forward_kinematics(q, p + rs.vector(0.005), FkOptions{});
    worst_newton = std::max(worst_newton, (r.p - p).norm());
    EXPECT_LE(r.iterations, 10);
    // From home as well (the controllers' first estimate).
    EXPECT_LT((m->forward_kinematics(q, m->home(), FkOptions{}).p - p).norm(), 1e-12);
  }
  EXPECT_LT(worst_spheres, 1e-12);
  EXPECT_LT(worst_newton, 1e-12);
  RecordProperty("three_sphere_fk_max_error_m", testing::sci(worst_spheres));
}

// Started above the plane of the spheres' centres, Newton finds the upper assembly mode: refused.
TEST(DeltaKinematics, NewtonRefusesTheUpperAssemblyMode) {
  const auto m = testing::default_delta();
  const Vec3 q = m->inverse_kinematics(m->home());
  try {
    (void)m->forward_kinematics(q, Vec3(0.0, 0.0, 0.8), FkOptions{});
    ADD_FAILURE() << "the upper assembly mode was accepted";
  } catch (const KinematicsError& e) {
    EXPECT_EQ(e.kind(), KinematicsError::Kind::NotConverged) << e.what();
  }
}

TEST(DeltaKinematics, JacobianAndItsDerivativeMatchFiniteDifferences) {
  const auto m = testing::default_delta();
  testing::RandomStates rs(3);
  const auto s = m->create_state(), s2 = m->create_state();
  double worst_J = 0, worst_jdx = 0, worst_jdot = 0;
  for (int k = 0; k < 100; ++k) {
    const Vec3 p = rs.position(), xdot = rs.vector(1.5);
    m->kinematics(p, *s, SingularityLimits{});
    const Mat3 J_fd =
        testing::jacobian([&](const Vec3& x) { return m->inverse_kinematics(x); }, p, 1e-6);
    worst_J = std::max(worst_J, rel_err(J_fd, s->J));
    const Vec3 jdx_fd = testing::central_diff2<Vec3>(
        [&](double t) { return m->inverse_kinematics(p + t * xdot); }, 2e-4);
    worst_jdx = std::max(worst_jdx, rel_err(jdx_fd, m->jdot_times_xdot(*s, xdot)));
    const Mat3 jdot_fd = testing::central_diff<Mat3>(
        [&](double t) {
          m->kinematics(p + t * xdot, *s2, SingularityLimits{});
          return Mat3(s2->J);
        },
        1e-6);
    const Mat3 jdot = m->jdot(*s, xdot);
    worst_jdot = std::max(worst_jdot, rel_err(jdot_fd, jdot));
    EXPECT_LT(rel_err(Vec3(jdot * xdot), m->jdot_times_xdot(*s, xdot)), 1e-12);
  }
  EXPECT_LT(worst_J, 1e-8);
  EXPECT_LT(worst_jdx, 2e-6);  // truncation ~h^2 |q''''| / 12 at speeds up to 2.6 m/s
  EXPECT_LT(worst_jdot, 1e-7);
  RecordProperty("jdot_xdot_fd_rel_err", testing::sci(worst_jdx));
}

// Elbow rows: w_f - q_dot_i a_i; platform rows: w_f, with w_f = u x u_dot (zero spin); u_dot and
// q_dot by central differences of the forearm direction and of IK along x_dot.
TEST(DeltaKinematics, PassiveJacobianIsTheForearmsAngularVelocity) {
  const auto m = testing::default_delta();
  testing::RandomStates rs(4);
  const auto s = m->create_state(), s2 = m->create_state();
  PassiveJacobian Jp;
  ASSERT_EQ(m->passive_rates().size(), 18u);
  double worst = 0;
  for (int k = 0; k < 50; ++k) {
    const Vec3 p = rs.position(), xdot = rs.vector(1.5);
    m->kinematics(p, *s, SingularityLimits{});
    m->passive_jacobian(*s, Jp);
    ASSERT_EQ(Jp.rows(), 18);
    const Eigen::Matrix<double, 18, 1> rates = Jp * xdot;
    const Vec3 qdot = testing::central_diff<Vec3>(
        [&](double t) { return m->inverse_kinematics(p + t * xdot); }, 1e-6);
    for (int i = 0; i < 3; ++i) {
      const Vec3 u_dot = testing::central_diff<Vec3>(
          [&](double t) {
            m->kinematics(p + t * xdot, *s2, SingularityLimits{});
            return Vec3(DeltaMachine::state(*s2).u[i]);
          },
          1e-6);
      const Vec3 w_f = DeltaMachine::state(*s).u[i].cross(u_dot);
      const Vec3 elbow = w_f - qdot(i) * m->geometry().a(i);
      worst = std::max(worst, rel_err(Vec3(rates.segment<3>(3 * i)), elbow));
      worst = std::max(worst, rel_err(Vec3(rates.segment<3>(9 + 3 * i)), w_f));
    }
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(DeltaKinematics, PathD1StartsAtHomeAndStaysInsideTheJointRange) {
  const auto m = testing::default_delta();
  const auto traj = m->default_trajectory();
  EXPECT_EQ(traj->name(), "delta_d1");
  EXPECT_EQ(traj->label(), "D1");
  EXPECT_EQ(traj->duration(), 2.0);
  EXPECT_EQ(traj->sample(0.0).p, m->home());
  EXPECT_EQ(m->home(), Vec3(0.0, 0.0, -1.0));
  const auto s = m->create_state();
  double q_lo = 10, q_hi = -10, lam = 10;
  for (int k = 0; k <= 2000; ++k) {
    const double t = 2.0 * k / 2000;
    const TrajectoryPoint pt = traj->sample(t);
    // The analytic derivatives against central differences (h = 1e-6 s: the truncation
    // h^2 |p'''| / 6 of the 2 Hz component is ~3e-11 m/s, the round-off ~1e-10 m/s).
    const Vec3 v_fd =
        testing::central_diff<Vec3>([&](double h) { return traj->sample(t + h).p; }, 1e-6);
    const Vec3 a_fd =
        testing::central_diff<Vec3>([&](double h) { return traj->sample(t + h).v; }, 1e-6);
    EXPECT_LT((v_fd - pt.v).norm(), 1e-9);
    EXPECT_LT((a_fd - pt.a).norm(), 1e-8);
    ASSERT_NO_THROW(m->kinematics(pt.p, *s, SingularityLimits{})) << "t = " << t;
    q_lo = std::min(q_lo, s->q.minCoeff());
    q_hi = std::max(q_hi, s->q.maxCoeff());
    lam = std::min(lam, m->singularity_measures(*s).min_abs_lambda);
  }
  EXPECT_GE(q_lo, m->joints()[0].lower);
  EXPECT_LE(q_hi, m->joints()[0].upper);
  EXPECT_GT(lam, 0.5);  // far from an actuator singularity
  RecordProperty("q_range_deg",
                 std::to_string(q_lo * 180 / kPi) + " to " + std::to_string(q_hi * 180 / kPi));
  RecordProperty("min_abs_lambda", testing::sci(lam));
}

TEST(DeltaKinematics, JointRangeIsMinus40To90Degrees) {
  const auto m = testing::default_delta();
  for (const JointInfo& j : m->joints()) {
    EXPECT_DOUBLE_EQ(j.lower, -40.0 * kPi / 180.0);
    EXPECT_DOUBLE_EQ(j.upper, 90.0 * kPi / 180.0);
    EXPECT_EQ(j.unit, "rad");
    EXPECT_EQ(j.force_unit, "N m");
  }
}

TEST(DeltaKinematics, UnreachablePointIsAnError) {
  const auto m = testing::default_delta();
  try {
    (void)m->inverse_kinematics(Vec3(0.0, 0.0, -2.0));
    ADD_FAILURE() << "an unreachable point returned";
  } catch (const KinematicsError& e) {
    EXPECT_EQ(e.kind(), KinematicsError::Kind::Unreachable) << e.what();
  }
}

// Values that describe no machine: a ParameterError whose field is the configuration path.
TEST(DeltaParameters, InvalidValuesAreRefusedNamingTheirConfigurationPath) {
  auto field_of = [](const std::string& name, double v) -> std::string {
    try {
      (void)testing::delta_with(name, v);
    } catch (const ParameterError& e) {
      return e.field();
    }
    return "accepted";
  };
  EXPECT_EQ(field_of("masses.m_platform", -1.0), "masses.m_platform");
  EXPECT_EQ(field_of("masses.m_elbow", 0.0), "masses.m_elbow");
  EXPECT_EQ(field_of("masses.m_bar", NAN), "masses.m_bar");
  EXPECT_EQ(field_of("machine.r0", 0.0), "machine.r0");
  EXPECT_EQ(field_of("machine.l2", 0.5), "machine.l2");                 // home out of reach
  EXPECT_EQ(field_of("machine.q_max_deg", 10.0), "machine.q_max_deg");  // home outside the range
  EXPECT_EQ(field_of("machine.q_min_deg", 30.0), "machine.q_min_deg");
  EXPECT_EQ(field_of("machine.q_min_deg", -200.0), "machine.q_min_deg");
  EXPECT_EQ(field_of("machine.g", -9.81), "machine.g");
  EXPECT_EQ(field_of("arm.com_distance", 0.5), "arm.com_distance");  // beyond the elbow
  EXPECT_EQ(field_of("arm.inertia", -1e-3), "arm.inertia");
  EXPECT_EQ(field_of("drive.gear_ratio", 0.0), "drive.gear_ratio");
  EXPECT_EQ(field_of("drive.motor_inertia", -1e-6), "drive.motor_inertia");
  EXPECT_EQ(field_of("prototype.forearm_com_fraction", 1.5), "prototype.forearm_com_fraction");
  EXPECT_EQ(field_of("prototype.bar_inertia", -0.01), "prototype.bar_inertia");
  EXPECT_EQ(field_of("prototype.bar_axial_inertia", 0.1), "prototype.bar_axial_inertia");
  EXPECT_EQ(field_of("model.mass_factor_w", -0.1), "model.mass_factor_w");
  // A mass ratio above 1e4: the lightest body is named, the heaviest (m_arm) is its related field.
  EXPECT_EQ(field_of("masses.m_platform", 1e-4), "masses.m_platform");
  EXPECT_EQ(field_of("machine.q_min_deg", -180.0), "machine.q_min_deg");
  EXPECT_EQ(field_of("drive.gear_ratio", 2000.0), "drive.gear_ratio");
  EXPECT_EQ(field_of("drive.motor_inertia", 0.0), "accepted");
}

}  // namespace
}  // namespace pkmlab::delta
