// The trajectories (core/trajectories/) against finite differences of their own positions and
// their closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "core/machines/prc3/helix.hpp"
#include "core/task_space.hpp"
#include "core/trajectories/hold.hpp"
#include "core/trajectory.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::central_diff;

TEST(Trajectory, Eq21DerivativesMatchFiniteDifferences) {
  const HelixTrajectory traj(0.355168);
  for (double t = -1.0; t <= 2.5; t += 0.05) {
    const TrajectoryPoint pt = traj.sample(t);
    const Vec3 v_fd = central_diff<Vec3>([&](double h) { return traj.sample(t + h).p; }, 1e-5);
    const Vec3 a_fd = central_diff<Vec3>([&](double h) { return traj.sample(t + h).v; }, 1e-5);
    EXPECT_LT((v_fd - pt.v).norm(), 1e-9);
    EXPECT_LT((a_fd - pt.a).norm(), 1e-8);
  }
  // The paper's product form: px = 0.05 sin(pi t / 2) cos(3 pi t / 2).
  const double t = 0.37;
  EXPECT_NEAR(traj.sample(t).p.x(), 0.05 * std::sin(kPi * t / 2) * std::cos(3 * kPi * t / 2),
              1e-16);
  EXPECT_NEAR(traj.sample(t).p.z(), 0.05 * std::cos(kPi * t / 2) * std::sin(3 * kPi * t / 2),
              1e-16);
  EXPECT_NEAR(traj.sample(0.0).p.y(), 0.355168, 1e-16);
  EXPECT_NEAR(traj.sample(2.0).p.y(), 0.355168 - 0.05, 1e-15);
}

TEST(Trajectory, HoldStaysAtItsPointAtRest) {
  const Vec3 p(0.01, 0.3, -0.02);
  const HoldTrajectory hold(p, 3.0);
  EXPECT_EQ(hold.duration(), 3.0);
  for (double t : {-1.0, 0.0, 1.5, 3.0, 10.0}) {
    const TrajectoryPoint pt = hold.sample(t);
    EXPECT_EQ(pt.p, p);
    EXPECT_EQ(pt.v, Vec3::Zero());
    EXPECT_EQ(pt.a, Vec3::Zero());
  }
}

// A pose with orientation: its 7 coordinates held, a twist of 6 zeros; a pose of the wrong size
// is refused.
TEST(Trajectory, HoldOfAPoseWithOrientation) {
  const TaskSpace space = TaskSpace::r3_so3();
  TaskVector c(6);
  c << 0.01, -0.02, 0.39, 5.0, -4.0, 8.0;  // m, deg
  const TaskPose x = space.from_file(c);
  const HoldTrajectory hold(x, space, 2.0);
  const TrajectoryPoint pt = hold.sample(0.7);
  EXPECT_EQ(pt.p, x);
  EXPECT_EQ(pt.v.size(), 6);
  EXPECT_EQ(pt.v, TaskVector::Zero(6));
  EXPECT_EQ(pt.a, TaskVector::Zero(6));
  EXPECT_THROW(HoldTrajectory(Vec3(0, 0, 0.39), space, 2.0), Error);
}

}  // namespace
}  // namespace pkmlab
