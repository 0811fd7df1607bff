// The kinematics of every registered machine (core/machines/registry.hpp) against independent
// computations: forward kinematics against the closed-form inverse, J, J_dot x_dot and J_dot
// against finite differences of the inverse kinematics, the singularity measures against an SVD
// of J and the machine's own singularity checks, the passive-joint Jacobian's shape, and the
// default trajectory (its derivatives, the joint ranges and the singularity limits along it).
// A new machine runs these unchanged: its states come from its default trajectory
// (tests/support/machines.hpp), and every quantity is in the interface's types and the machine's
// dimensions (poses of npose coordinates, twists of nv, joints nq), the derivatives by the pose
// taken on the task space's group (x (+) dx = TaskSpace::step, tests/support/numdiff.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <type_traits>

#include "core/errors.hpp"
#include "core/machine.hpp"
#include "core/machines/registry.hpp"
#include "core/trajectory.hpp"
#include "tests/support/machines.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::along;
using testing::central_diff;
using testing::central_diff2;
using testing::MachineState;
using testing::MachineStates;
using testing::rel_err;
using testing::worst_over_states;

// The 2-norm condition number of J (nq x nv) from its SVD, sigma_max / sigma_min (J as a fixed
// 3 x 3 for three joints and coordinates: the 3-DOF machines' arithmetic).
double condition_number(const Jacobian& J) {
  return with_fixed_3x3(J, [](const auto& A) {
    using M = std::decay_t<decltype(A)>;
    const auto sv = Eigen::JacobiSVD<M>(A).singularValues();
    return sv(0) / sv(sv.size() - 1);
  });
}

class MachineKinematics : public ::testing::TestWithParam<std::string> {
 protected:
  MachinePtr machine() const { return default_machine(GetParam()); }
};

// FK (Newton from a guess 2 mm off, and 2 mrad for a rotation) returns the pose IK started from
// (the distance |FK(IK(p)) (-) p| in the twist's coordinates).
TEST_P(MachineKinematics, ForwardKinematicsFromAPerturbedGuessReturnsThePoint) {
  const MachinePtr m = machine();
  const TaskSpace& space = m->task_space();
  MachineStates rs(*m, 1);
  double worst = 0;
  int worst_iterations = 0;
  for (int k = 0; k < 200; ++k) {
    const TaskPose p = rs.position();
    const JointVector q = m->inverse_kinematics(p);
    const TaskPose guess = rs.near(p, 0.002);
    const FkResult r = m->forward_kinematics(q, guess);
    ASSERT_EQ(r.p.size(), m->npose());
    worst = std::max(worst, space.difference(r.p, p).norm());
    worst_iterations = std::max(worst_iterations, r.iterations);
    EXPECT_LE((m->inverse_kinematics(r.p) - q).norm(), 1e-12) << m->pose_text(p);
  }
  EXPECT_LE(worst, 1e-11) << "largest |FK(IK(p)) - p| (m)";
  EXPECT_LE(worst_iterations, 10);
  RecordProperty("fk_max_error_m", testing::sci(worst));
}

// kinematics() fills the generic part of the state: p, q = IK(p), J and its inverse.
TEST_P(MachineKinematics, KinematicsFillsTheGenericState) {
  const MachinePtr m = machine();
  MachineStates rs(*m, 2);
  const auto s = m->create_state();
  ASSERT_NE(s, nullptr);
  const int nq = m->nq(), nv = m->nv();
  ASSERT_EQ(m->home().size(), m->npose());
  for (int k = 0; k < 100; ++k) {
    const TaskPose p = rs.position();
    m->kinematics(p, *s);
    EXPECT_EQ(s->p, p);
    ASSERT_EQ(s->q.size(), nq);
    ASSERT_EQ(s->J.rows(), nq);
    ASSERT_EQ(s->J.cols(), nv);
    ASSERT_EQ(s->J_inv.rows(), nv);
    ASSERT_EQ(s->J_inv.cols(), nq);
    EXPECT_LE((s->q - m->inverse_kinematics(p)).norm(), 1e-15);
    EXPECT_LT(rel_err(mul(s->J, s->J_inv), Jacobian::Identity(nq, nq)), 1e-13);
    EXPECT_LT(rel_err(mul(s->J_inv, s->J), Jacobian::Identity(nv, nv)), 1e-13);
  }
  // The home pose is reachable and within the joints' ranges.
  m->kinematics(m->home(), *s);
  for (int i = 0; i < nq; ++i) {
    const JointInfo& j = m->joints()[i];
    EXPECT_LT(j.lower, j.upper) << j.name;
    EXPECT_GE(s->q(i), j.lower) << j.name;
    EXPECT_LE(s->q(i), j.upper) << j.name;
    EXPECT_FALSE(j.name.empty());
    EXPECT_TRUE(j.unit == "m" || j.unit == "rad") << j.unit;
    EXPECT_EQ(j.force_unit, j.unit == "m" ? "N" : "N m");
  }
}

// J = dq/dx against central differences of IK on the group, column k from IK(p (+) +-h e_k)
// (h = 1e-6 m or rad: truncation ~h^2 |q'''| ~ 1e-11, round-off ~eps |q| / h ~ 1e-10, both
// relative to |J| ~ 1).
TEST_P(MachineKinematics, JacobianMatchesCentralDifferencesOfInverseKinematics) {
  const MachinePtr m = machine();
  const double worst = worst_over_states(MachineStates(*m, 3), 100, [&](const MachineState& st) {
    return rel_err(testing::group_jacobian(
                       m->task_space(), [&](const TaskPose& x) { return m->inverse_kinematics(x); },
                       st.p, 1e-6),
                   st.s->J);
  });
  EXPECT_LT(worst, 1e-8) << "largest relative error of J";
  RecordProperty("jacobian_fd_rel_err", testing::sci(worst));
}

// Along p(t) = p (+) t x_dot (x_ddot = 0: for R^3 x SO(3) (p + t p_dot, exp(t omega) R), whose
// world-frame twist is x_dot throughout), q_ddot = J_dot x_dot: against the second central
// difference of IK (h = 1e-3 s: truncation ~h^2 |q''''| / 12, round-off ~eps |q| / h^2 ~ 1e-10).
TEST_P(MachineKinematics, JdotXdotMatchesTheSecondDifferenceOfInverseKinematics) {
  const MachinePtr m = machine();
  const double worst = worst_over_states(MachineStates(*m, 4), 100, [&](const MachineState& st) {
    const JointVector fd = central_diff2<JointVector>(
        [&](double t) { return m->inverse_kinematics(along(*m, st.p, st.xdot, t)); }, 1e-3);
    // Relative to the exact value, or to 1e-3 where that vanishes (a linear machine's J_dot x_dot
    // is zero and the second difference only its round-off, about 1e-10 at h = 1e-3).
    const JointVector exact = m->jdot_times_xdot(*st.s, st.xdot);
    return (fd - exact).norm() / std::max(exact.norm(), 1e-3);
  });
  EXPECT_LT(worst, 1e-5) << "largest relative error of J_dot x_dot";
}

// The full J_dot against the central difference of J along x_dot (at p (+) t x_dot), and
// J_dot x_dot against it.
TEST_P(MachineKinematics, FullJdotMatchesTheDifferenceOfJAlongXdot) {
  const MachinePtr m = machine();
  const double worst = worst_over_states(MachineStates(*m, 5), 100, [&](const MachineState& st) {
    const Jacobian fd = testing::rate_along<Jacobian>(
        *m, st, [](const KinematicState& at) { return at.J; }, 1e-6);
    const Jacobian exact = m->jdot(*st.s, st.xdot);
    EXPECT_EQ(exact.rows(), m->nq());
    EXPECT_EQ(exact.cols(), m->nv());
    EXPECT_LT(rel_err(mul(exact, st.xdot), m->jdot_times_xdot(*st.s, st.xdot)), 1e-12);
    return rel_err(fd, exact);
  });
  EXPECT_LT(worst, 1e-7) << "largest relative error of J_dot";
}

// cond_j is the 2-norm condition number of J (an SVD here); the measures pass the default
// limits wherever kinematics() accepted the pose; and the limits act exactly at the measures:
// kinematics() refuses the pose as singular just above them and accepts it just below.
TEST_P(MachineKinematics, SingularityMeasuresAreConsistentWithJAndTheLimits) {
  const MachinePtr m = machine();
  const auto s2 = m->create_state();
  const SingularityLimits defaults;
  testing::for_states(MachineStates(*m, 6), 50, [&](const MachineState& st) {
    const SingularityMeasures sm = m->singularity_measures(*st.s);
    EXPECT_NEAR(sm.cond_j, condition_number(st.s->J), 1e-12 * sm.cond_j);
    EXPECT_GE(sm.cond_j, 1.0);
    EXPECT_GE(sm.min_abs_lambda, defaults.min_abs_lambda);
    EXPECT_GE(std::abs(sm.det_jx), defaults.min_abs_det_jx);
    auto kind_at = [&](const SingularityLimits& lim) -> std::string {
      try {
        m->kinematics(st.p, *s2, lim);
      } catch (const KinematicsError& e) {
        return KinematicsError::kind_name(e.kind());
      }
      return "ok";
    };
    const double up = 1 + 1e-9, down = 1 - 1e-9;
    EXPECT_EQ(kind_at({sm.min_abs_lambda * down, 0.0}), "ok");
    EXPECT_EQ(kind_at({sm.min_abs_lambda * up, 0.0}), "singular");
    EXPECT_EQ(kind_at({0.0, std::abs(sm.det_jx) * down}), "ok");
    EXPECT_EQ(kind_at({0.0, std::abs(sm.det_jx) * up}), "singular");
  });
}

// The passive-joint Jacobian has one row per passive_rates() entry, within the fixed capacity,
// finite, and every rate is named with its unit and joint.
TEST_P(MachineKinematics, PassiveJacobianMatchesThePassiveRates) {
  const MachinePtr m = machine();
  const std::vector<PassiveRateInfo>& rates = m->passive_rates();  // none for a gantry
  ASSERT_LE(static_cast<int>(rates.size()), kMaxPassiveRates);
  std::set<std::string> names;
  for (const PassiveRateInfo& r : rates) {
    EXPECT_FALSE(r.name.empty());
    EXPECT_FALSE(r.joint.empty()) << r.name;
    EXPECT_TRUE(r.unit == "rad/s" || r.unit == "m/s") << r.name << ": " << r.unit;
    names.insert(r.name);
  }
  EXPECT_EQ(names.size(), rates.size()) << "passive rate names must be unique";
  PassiveJacobian Jp;
  testing::for_states(MachineStates(*m, 7), 20, [&](const MachineState& st) {
    m->passive_jacobian(*st.s, Jp);
    ASSERT_EQ(Jp.rows(), static_cast<Eigen::Index>(rates.size()));  // (a failure here fails
    ASSERT_EQ(Jp.cols(), m->nv());                                  // every state)
    EXPECT_TRUE(Jp.allFinite());
  });
}

// The default trajectory: its velocity and acceleration are the derivatives of its position
// (central differences, h = 1e-5 s: of the pose on the task space's group, difference(p(t + h),
// p(t - h)) / 2h, for a rotation the world-frame angular velocity to O(h^2), and of the velocity
// as a vector; to 1e-6 of the trajectory's largest speed and acceleration,
// far above the differences' truncation, h^2 / 6 times the next derivative, and their round-off,
// far below any error in a formula), and along it every pose is reachable, away from the default
// singularity limits, with the joints within their ranges.
TEST_P(MachineKinematics, DefaultTrajectoryIsSmoothReachableAndWithinTheJointRanges) {
  const MachinePtr m = machine();
  const auto traj = m->default_trajectory();
  ASSERT_NE(traj, nullptr);
  ASSERT_GT(traj->duration(), 0.0);
  EXPECT_FALSE(traj->name().empty());
  EXPECT_FALSE(traj->label().empty());
  const int n = 400;
  double v_scale = 0, a_scale = 0;
  for (int k = 0; k <= n; ++k) {
    const TrajectoryPoint pt = traj->sample(traj->duration() * k / n);
    v_scale = std::max(v_scale, pt.v.norm());
    a_scale = std::max(a_scale, pt.a.norm());
  }
  ASSERT_GT(v_scale, 0.0) << "the default trajectory does not move";
  const auto s = m->create_state();
  const TaskSpace& space = m->task_space();
  double worst_v = 0, worst_a = 0;
  for (int k = 0; k <= n; ++k) {
    const double t = traj->duration() * k / n;
    const TrajectoryPoint pt = traj->sample(t);
    ASSERT_EQ(pt.p.size(), m->npose()) << "t = " << t;
    ASSERT_EQ(pt.v.size(), m->nv()) << "t = " << t;
    ASSERT_EQ(pt.a.size(), m->nv()) << "t = " << t;
    const TaskVector v_fd = testing::pose_velocity(
        space, [&](double h) { return traj->sample(t + h).p; }, 1e-5);
    const TaskVector a_fd =
        central_diff<TaskVector>([&](double h) { return traj->sample(t + h).v; }, 1e-5);
    worst_v = std::max(worst_v, (v_fd - pt.v).norm() / v_scale);
    worst_a = std::max(worst_a, (a_fd - pt.a).norm() / std::max(a_scale, 1e-12));
    ASSERT_NO_THROW(m->kinematics(pt.p, *s)) << "t = " << t;
    for (int i = 0; i < m->nq(); ++i) {
      EXPECT_GE(s->q(i), m->joints()[i].lower) << "t = " << t;
      EXPECT_LE(s->q(i), m->joints()[i].upper) << "t = " << t;
    }
  }
  EXPECT_LT(worst_v, 1e-6) << "velocity against the difference of the position";
  EXPECT_LT(worst_a, 1e-6) << "acceleration against the difference of the velocity";
  RecordProperty("velocity_fd_rel_err", testing::sci(worst_v));
  RecordProperty("acceleration_fd_rel_err", testing::sci(worst_a));
}

// A point 10 m away is no pose: an Unreachable KinematicsError, never NaN (home moved by 10 m
// along each translation, its orientation kept).
TEST_P(MachineKinematics, UnreachablePointIsAnError) {
  const MachinePtr m = machine();
  const TaskSpace& space = m->task_space();
  TaskVector dx = TaskVector::Zero(space.nv());
  for (int i = 0; i < space.nv(); ++i)
    if (!space.coordinates()[i].rotation) dx(i) = 10.0;
  const TaskPose far = space.step(m->home(), dx);
  try {
    (void)m->inverse_kinematics(far);
    ADD_FAILURE() << "an unreachable point returned";
  } catch (const KinematicsError& e) {
    EXPECT_EQ(e.kind(), KinematicsError::Kind::Unreachable) << e.what();
  }
  const auto s = m->create_state();
  try {
    m->kinematics(far, *s);
    ADD_FAILURE() << "an unreachable point returned";
  } catch (const KinematicsError& e) {
    EXPECT_EQ(e.kind(), KinematicsError::Kind::Unreachable) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Registered, MachineKinematics,
                         ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
