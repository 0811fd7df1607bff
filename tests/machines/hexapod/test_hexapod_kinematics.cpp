// The hexapod's kinematics against independent computations: its joint centres and home against
// the listed angles, J, J_dot x_dot, J_dot and the passive rates against differences on
// the group, forward kinematics against the inverse, H1 against differences of its own poses, and
// the joint ranges (legs, spherical cones, clearance) along H1 and beyond.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "tests/machines/hexapod/hexapod_support.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::default_hexapod;
using testing::group_jacobian;
using testing::hexapod_points;
using testing::rel;
using testing::as_hexapod;

constexpr double kDeg = kPi / 180.0;

TEST(HexapodKinematics, JointCentresAndHomeAreTheListedOnes) {
  const auto m = default_hexapod();
  const double b[6] = {20, 100, 140, 220, 260, 340}, a[6] = {40, 80, 160, 200, 280, 320};
  for (int i = 0; i < 6; ++i) {
    const Vec3 B(0.120 * std::cos(b[i] * kDeg), 0.120 * std::sin(b[i] * kDeg), 0.0);
    const Vec3 P(0.095 * std::cos(a[i] * kDeg), 0.095 * std::sin(a[i] * kDeg), 0.0);
    EXPECT_LT((as_hexapod(m).geometry().B(i) - B).norm(), 1e-15) << i;
    EXPECT_LT((as_hexapod(m).geometry().P(i) - P).norm(), 1e-15) << i;
    const double L = std::sqrt(0.39 * 0.39 + (P - B).squaredNorm());
    EXPECT_NEAR(m->inverse_kinematics(m->home())(i), L, 1e-15) << i;
  }
  EXPECT_EQ(m->nq(), 6);
  EXPECT_EQ(m->nv(), 6);
  EXPECT_EQ(m->npose(), 7);
  EXPECT_EQ(m->joints()[3].name, "L4");
}

TEST(HexapodKinematics, JacobianIsTheGroupDerivativeOfInverseKinematics) {
  const auto m = default_hexapod();
  const auto s = m->create_state();
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    m->kinematics(d.p, *s);
    const Eigen::MatrixXd fd = group_jacobian<Eigen::MatrixXd>(
        m->task_space(), [&](const TaskPose& x) { return Eigen::VectorXd(m->inverse_kinematics(x)); },
        d.p, 1e-6);
    EXPECT_LT(rel(fd, s->J), 1e-8);
    EXPECT_LT(rel(Eigen::MatrixXd(s->J * s->J_inv), Eigen::MatrixXd::Identity(6, 6)), 1e-13);
  }
}

// Along x(t) = exp(t xi) x the world-frame twist is xi and x_ddot = 0, so q_ddot = J_dot xi.
TEST(HexapodKinematics, JdotXdotIsTheSecondDifferenceAlongAConstantTwist) {
  const auto m = default_hexapod();
  const auto s = m->create_state();
  const double h = 1e-4;
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    m->kinematics(d.p, *s);
    const auto L = [&](double t) {
      return Eigen::VectorXd(m->inverse_kinematics(m->task_space().step(d.p, TaskVector(t * d.v))));
    };
    const Eigen::VectorXd fd = (L(h) - 2.0 * L(0.0) + L(-h)) / (h * h);
    EXPECT_LT(rel(fd, m->jdot_times_xdot(*s, d.v)), 1e-6);
    EXPECT_LT(rel(Eigen::VectorXd(m->jdot(*s, d.v) * d.v), m->jdot_times_xdot(*s, d.v)), 1e-14);
  }
}

TEST(HexapodKinematics, JdotIsTheRateOfJAlongH1) {
  const auto m = default_hexapod();
  const auto traj = m->default_trajectory();
  const auto s = m->create_state(), a = m->create_state(), b = m->create_state();
  const double h = 1e-6;
  for (double t : {0.0, 0.3, 1.1, 1.7}) {
    m->kinematics(traj->sample(t).p, *s);
    m->kinematics(traj->sample(t - h).p, *a);
    m->kinematics(traj->sample(t + h).p, *b);
    const Eigen::MatrixXd fd = (b->J - a->J) / (2.0 * h);
    EXPECT_LT(rel(fd, m->jdot(*s, traj->sample(t).v)), 1e-8) << t;
  }
}

TEST(HexapodKinematics, ForwardKinematicsReturnsThePoseFromAGuessOff) {
  const auto m = default_hexapod();
  TaskVector off(6);
  off << 0.005, -0.004, 0.003, 0.03, -0.02, 0.04;  // m, rad
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    const JointVector q = m->inverse_kinematics(d.p);
    const FkResult r = m->forward_kinematics(q, m->task_space().step(d.p, off), FkOptions{});
    EXPECT_LT(m->task_space().difference(r.p, d.p).norm(), 1e-12);
    EXPECT_LE(r.iterations, 8);
  }
}

// The mirror image of a pose in the base plane has the same leg lengths: inverse kinematics
// refuses it as unreachable (the platform below the base), and so does forward kinematics
// started there; from a guess just above the base plane it converges to the working mode.
TEST(HexapodKinematics, ForwardKinematicsRefusesTheMirroredAssemblyMode) {
  const auto m = default_hexapod();
  const JointVector q = m->inverse_kinematics(m->home());
  const TaskPose mirrored = hexapod::pose_of(Vec3(0.0, 0.0, -0.39), Mat3::Identity());
  const Vec3 l = Vec3(0.0, 0.0, -0.39) + as_hexapod(m).geometry().P(0) - as_hexapod(m).geometry().B(0);
  EXPECT_NEAR(l.norm(), q(0), 1e-15);  // the same leg length
  try {
    (void)m->inverse_kinematics(mirrored);
    ADD_FAILURE() << "the mirrored pose returned";
  } catch (const KinematicsError& e) {
    EXPECT_EQ(e.kind(), KinematicsError::Kind::Unreachable) << e.what();
  }
  EXPECT_THROW(m->forward_kinematics(q, mirrored, FkOptions{}), KinematicsError);
  const FkResult r =
      m->forward_kinematics(q, hexapod::pose_of(Vec3(0, 0, 0.3), Mat3::Identity()), FkOptions{});
  EXPECT_LT(m->task_space().difference(r.p, m->home()).norm(), 1e-12);
}

TEST(HexapodKinematics, SingularityMeasuresAreTheScaledDeterminantAndJsCondition) {
  const auto m = default_hexapod();
  const auto s = m->create_state();
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    m->kinematics(d.p, *s);
    Eigen::MatrixXd Js = s->J;
    Js.rightCols(3) /= 0.095;
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(s->J)).singularValues();
    const SingularityMeasures sm = m->singularity_measures(*s);
    EXPECT_NEAR(sm.det_jx, Js.determinant(), 1e-12 * std::abs(Js.determinant()));
    EXPECT_NEAR(sm.cond_j, sv(0) / sv(5), 1e-10 * sm.cond_j);  // cond(J), the interface's
    EXPECT_GT(std::abs(sm.det_jx), 1e-2);  // far from singular along H1
  }
  SingularityLimits strict;
  strict.min_abs_det_jx = 1.0;
  EXPECT_THROW(m->kinematics(m->home(), *s, strict), KinematicsError);
}

// A leg turns at n x n_dot (n_dot by central differences along x(t) = exp(t xi) x); the
// platform joint's rate is that minus the platform's omega.
TEST(HexapodKinematics, PassiveRatesAreTheLegsAngularVelocities) {
  const auto m = default_hexapod();
  const auto s = m->create_state(), a = m->create_state(), b = m->create_state();
  const double h = 1e-6;
  ASSERT_EQ(m->passive_rates().size(), 36u);
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    m->kinematics(d.p, *s);
    m->kinematics(m->task_space().step(d.p, TaskVector(-h * d.v)), *a);
    m->kinematics(m->task_space().step(d.p, TaskVector(h * d.v)), *b);
    PassiveJacobian Jp;
    m->passive_jacobian(*s, Jp);
    const Eigen::VectorXd rates = Jp * d.v;
    const auto& sa = hexapod::HexapodMachine::state(*a);
    const auto& sb = hexapod::HexapodMachine::state(*b);
    const auto& ss = hexapod::HexapodMachine::state(*s);
    for (int i = 0; i < 6; ++i) {
      const Vec3 ndot = (sb.n[i] - sa.n[i]) / (2.0 * h);
      const Vec3 wl = ss.n[i].cross(ndot);
      EXPECT_LT((rates.segment<3>(3 * i) - wl).norm(), 1e-8 * std::max(wl.norm(), 1.0)) << i;
      EXPECT_LT((rates.segment<3>(18 + 3 * i) - (wl - d.v.tail<3>())).norm(), 1e-8) << i;
    }
  }
}

// H1's twist is the rate of its poses (difference() / 2h) and its acceleration the rate of the
// twist; at t = 0 the platform is at home, and at t = 1/4 s at roll 5, pitch 0, yaw 8 deg.
TEST(HexapodKinematics, H1IsSmoothAndItsAnglesAreTheStatedOnes) {
  const auto m = default_hexapod();
  const auto traj = m->default_trajectory();
  const double h = 1e-5;
  for (double t : {0.0, 0.25, 0.6, 1.4}) {
    const TrajectoryPoint d = traj->sample(t), a = traj->sample(t - h), b = traj->sample(t + h);
    const TaskVector v_fd = m->task_space().difference(b.p, a.p) / (2.0 * h);
    EXPECT_LT(rel(v_fd, d.v), 1e-8) << t;
    EXPECT_LT(rel(Eigen::VectorXd((b.v - a.v) / (2.0 * h)), d.a), 1e-8) << t;
  }
  EXPECT_LT(m->task_space().difference(traj->sample(0.0).p, m->home()).norm(), 1e-15);
  EXPECT_GT(traj->sample(0.0).v.norm(), 0.1);  // H1 starts in motion
  const TaskVector c = m->task_space().to_file(traj->sample(0.25).p);
  EXPECT_NEAR(c(0), 0.02, 1e-15);
  EXPECT_NEAR(c(1), 0.02, 1e-15);
  EXPECT_NEAR(c(3), 5.0, 1e-12);
  EXPECT_NEAR(c(4), 0.0, 1e-12);
  EXPECT_NEAR(c(5), 8.0, 1e-12);
}

// Along H1 every joint stays in range; beyond it each range refuses, naming its joint.
TEST(HexapodKinematics, JointRangesHoldAlongH1AndRefuseBeyond) {
  const auto m = default_hexapod();
  const auto traj = m->default_trajectory();
  const auto s = m->create_state();
  for (int k = 0; k <= 200; ++k) {
    m->kinematics(traj->sample(0.01 * k).p, *s);
    EXPECT_NO_THROW(m->check_joint_limits(*s)) << k;
  }
  const auto refusal = [&](const MachinePtr& mm, const TaskPose& x) {
    const auto st = mm->create_state();
    mm->kinematics(x, *st);
    try {
      mm->check_joint_limits(*st);
    } catch (const KinematicsError& e) {
      EXPECT_EQ(e.kind(), KinematicsError::Kind::JointLimit);
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refusal(m, hexapod::pose_of(Vec3(0, 0, 0.47), Mat3::Identity())).find("joint L1"),
            std::string::npos);
  // At home each base joint is atan(0.0447 / 0.39) = 6.5 deg off the vertical.
  EXPECT_NE(refusal(m->with_parameter("machine.cone_max_deg", 5.0), m->home())
                .find("spherical joint B1"),
            std::string::npos);
  EXPECT_EQ(refusal(m->with_parameter("machine.cone_max_deg", 7.0), m->home()), "");
  EXPECT_NE(refusal(m->with_parameter("machine.min_clearance", 0.2), m->home()).find("legs 1 and"),
            std::string::npos);
}

}  // namespace
}  // namespace pkmlab
