// The trajectory library (core/trajectories/): analytic velocity and acceleration against
// central differences of position and velocity (at times inside, before and after the motion);
// the S-curve within its jerk, acceleration and speed limits, rest to rest; the quintic's peaks
// in closed form; and the workspace check naming the time and the point where a trajectory
// leaves (checked against the machine's own inverse kinematics and joint ranges).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/errors.hpp"
#include "core/machines/registry.hpp"
#include "core/trajectories/circle.hpp"
#include "core/trajectories/fourier.hpp"
#include "core/trajectories/point_to_point.hpp"
#include "core/trajectories/workspace_check.hpp"

namespace pkmlab {
namespace {

// max over random t in [t0, t1] of the differences between analytic and central-difference
// derivatives, relative to the largest analytic value seen.
void expect_derivatives(const Trajectory& tr, double t0, double t1, double tol, const char* what) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(t0, t1);
  const double h = 1e-6;
  double vmax = 1e-12, amax = 1e-12, ev = 0, ea = 0;
  for (int k = 0; k < 400; ++k) {
    const double t = u(rng);
    const TrajectoryPoint p = tr.sample(t), pp = tr.sample(t + h), pm = tr.sample(t - h);
    vmax = std::max(vmax, p.v.norm());
    amax = std::max(amax, p.a.norm());
    ev = std::max(ev, (p.v - (pp.p - pm.p) / (2 * h)).norm());
    ea = std::max(ea, (p.a - (pp.v - pm.v) / (2 * h)).norm());
  }
  EXPECT_LE(ev, tol * vmax) << what;
  EXPECT_LE(ea, tol * amax) << what;
}

TEST(TrajectoryLibrary, AnalyticDerivativesMatchFiniteDifferences) {
  const Vec3 A(0.01, 0.35, -0.02), B(-0.03, 0.32, 0.04);
  const double L = (B - A).norm();
  const PointToPointTrajectory q(A, B, MotionProfile::quintic(L, 0.8), 0.3, 2.0);
  expect_derivatives(q, -1.0, 2.0, 1e-6, "quintic");
  const PointToPointTrajectory s(A, B, MotionProfile::s_curve(L, 0.1, 1.0, 20.0), 0.2, 2.0);
  // The S-curve's acceleration has kinks (jerk steps): the difference there is j h.
  expect_derivatives(s, -1.0, 2.0, 1e-4, "s_curve");
  const CircleTrajectory c(A, 0.04, 0.3, Vec3(0.1, 1, 0.2), 2.0);
  expect_derivatives(c, -10.0, 3.0, 1e-6, "circle");
  const CircleTrajectory hx(A, 0.03, 0.2, Vec3(0, 1, 0), 2.0, -0.05, 0.7);
  expect_derivatives(hx, -10.0, 3.0, 1e-6, "helix");
  FourierTrajectory::Coefficients a(3, 2), b(3, 2);
  a << 0.01, 0.002, -0.005, 0.003, 0.004, -0.001;
  b << 0.0, 0.004, 0.006, -0.002, 0.001, 0.002;
  const FourierTrajectory f(A, 0.7, a, b, 3.0);
  expect_derivatives(f, -10.0, 3.0, 1e-6, "fourier");
}

TEST(TrajectoryLibrary, CircleHasItsRadiusSpeedAndTravel) {
  const Vec3 c(0.0, 0.33, 0.01), n = Vec3(0.2, 1.0, -0.1).normalized();
  const CircleTrajectory hx(c, 0.025, 0.15, n, 2.0, -0.04);
  for (double t : {-3.1, 0.0, 0.37, 1.2, 2.0}) {
    const TrajectoryPoint p = hx.sample(t);
    const Vec3 d = p.p - c;
    const double axial = d.dot(n);
    EXPECT_NEAR((d - axial * n).norm(), 0.025, 1e-15);                 // radius
    EXPECT_NEAR((p.v - p.v.dot(n) * n).norm(), 0.15, 1e-14);           // speed
    EXPECT_NEAR(axial, -0.02 * (1 - std::cos(kPi * t / 2.0)), 1e-15);  // travel
  }
  EXPECT_NEAR((hx.sample(2.0).p - c).dot(n), -0.04, 1e-15);
}

struct SCase {
  double L, v, a, j;
};

class SCurve : public ::testing::TestWithParam<SCase> {};

TEST_P(SCurve, RespectsItsLimitsRestToRest) {
  const SCase k = GetParam();
  const MotionProfile p = MotionProfile::s_curve(k.L, k.v, k.a, k.j);
  const double T = p.move_time(), dt = T / 20000;
  double s0 = 0, v0 = 0, a0 = 0, smax_jerk = 0, vmax = 0, amax = 0;
  p.sample(0, s0, v0, a0);
  double prev_s = s0;
  bool monotone = true;
  for (int i = 1; i <= 20000; ++i) {
    double s, v, a, j;
    p.sample(i * dt, s, v, a, &j);
    smax_jerk = std::max(smax_jerk, std::abs(a - a0) / dt);  // jerk from the accelerations
    EXPECT_LE(std::abs(j), k.j * (1 + 1e-12));
    vmax = std::max(vmax, std::abs(v));
    amax = std::max(amax, std::abs(a));
    monotone = monotone && s >= prev_s - 1e-15;
    prev_s = s;
    a0 = a;
  }
  EXPECT_LE(smax_jerk, k.j * (1 + 1e-9));
  EXPECT_LE(vmax, k.v * (1 + 1e-12));
  EXPECT_LE(amax, k.a * (1 + 1e-12));
  EXPECT_TRUE(monotone);
  double s, v, a;
  p.sample(T * (1 - 1e-12), s, v, a);
  EXPECT_NEAR(s, k.L, 1e-12 * std::max(1.0, k.L));
  EXPECT_NEAR(v, 0.0, 1e-9 * k.v);
  EXPECT_NEAR(a, 0.0, 1e-6 * k.a);
  // The profile reaches the limit that binds: speed when it cruises, else the acceleration when
  // it has a constant-acceleration phase, else the jerk alone.
  if (p.t_cruise() > 0) {
    EXPECT_NEAR(vmax, k.v, 1e-9 * k.v);
  } else if (p.t_accel() > 2 * p.t_jerk() * (1 + 1e-12)) {
    EXPECT_NEAR(amax, k.a, 1e-9 * k.a);
  }
  // Its duration against the closed form of the cruising case: T = L / v + Ta (Ta = Tj + v / a
  // when the acceleration limit is reached, Tj = a / j).
  if (p.t_cruise() > 0 && k.v * k.j >= k.a * k.a) {
    EXPECT_NEAR(T, k.L / k.v + k.a / k.j + k.v / k.a, 1e-12 * T);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, SCurve,
                         ::testing::Values(SCase{0.1, 0.1, 1.0, 20.0},     // cruises
                                           SCase{0.02, 0.5, 1.0, 20.0},    // a_max, no cruise
                                           SCase{0.001, 0.5, 2.0, 10.0},   // jerk only
                                           SCase{0.1, 0.05, 1.0, 10.0}));  // v reached early

TEST(TrajectoryLibrary, QuinticPeaksInClosedForm) {
  const double L = 0.05, T = 0.6;
  const MotionProfile p = MotionProfile::quintic(L, T);
  double vmax = 0, amax = 0, jmax = 0;
  for (int i = 0; i <= 60000; ++i) {
    double s, v, a, j;
    p.sample(T * i / 60000.0, s, v, a, &j);
    vmax = std::max(vmax, v);
    amax = std::max(amax, std::abs(a));
    jmax = std::max(jmax, std::abs(j));
  }
  EXPECT_NEAR(vmax, 15 * L / (8 * T), 1e-12);
  EXPECT_NEAR(amax, 10 * L / (std::sqrt(3.0) * T * T), 1e-7);
  // The jerk peaks at the ends, where it jumps from rest; the grid's first interior point is
  // 1/60000 of T in, where the closed form 60 - 360 tau + 360 tau^2 (times L / T^3) is lower by
  // about 360 / 60000 of L / T^3.
  EXPECT_NEAR(jmax, 60 * L / (T * T * T), 360.0 / 60000.0 * L / (T * T * T));
}

class WorkspaceCheck : public ::testing::TestWithParam<std::string> {};

TEST_P(WorkspaceCheck, NamesTheTimeAndPointWhereTheTrajectoryLeaves) {
  const MachinePtr m = default_machine(GetParam());
  const Vec3 up = -m->gravity().normalized();
  // Along a straight line from home, further and further: it must leave somewhere.
  const Vec3 dir = (Vec3(1.0, 0.3, 0.2) - Vec3(1.0, 0.3, 0.2).dot(up) * up).normalized();
  const PointToPointTrajectory far(m->home(), m->home() + 3.0 * dir,
                                   MotionProfile::quintic(3.0, 2.0), 0.0, 2.0);
  const double dt = 1e-3;
  const auto exit = first_exit(*m, far, -1.0, 2.0, dt);
  ASSERT_TRUE(exit.has_value());
  EXPECT_GT(exit->t, 0.0);
  EXPECT_EQ(exit->p, far.sample(exit->t).p);
  // Independently: the point is outside (IK or a joint range refuses it), the previous sample
  // inside.
  const auto s = m->create_state();
  bool outside = false;
  try {
    m->kinematics(exit->p, *s);
    m->check_joint_limits(*s);
  } catch (const KinematicsError&) {
    outside = true;
  }
  EXPECT_TRUE(outside);
  EXPECT_NO_THROW({
    m->kinematics(far.sample(exit->t - dt).p, *s);
    m->check_joint_limits(*s);
  });
  EXPECT_NE(exit->text().find("t = "), std::string::npos);
  EXPECT_NE(exit->text().find("p = ["), std::string::npos);
  // A small circle about home stays inside for every t of a forced response and the run.
  const CircleTrajectory small(m->home(), 0.01, 0.05, up, 2.0);
  EXPECT_FALSE(first_exit(*m, small, -10.0, 2.0, dt).has_value());
}

INSTANTIATE_TEST_SUITE_P(Machines, WorkspaceCheck, ::testing::Values("prc3", "delta"));

}  // namespace
}  // namespace pkmlab
