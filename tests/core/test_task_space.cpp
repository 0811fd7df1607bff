// The task spaces (core/task_space.hpp) against what they must be independently of their code:
// R^n's operations are the vector ones; on R^3 x SO(3) the difference and the step are inverse
// to each other, the difference of two rotations is the rotation vector of R_to R_from^T (checked
// by Eigen's AngleAxis), the pose rate integrates to the pose (finite differences of a motion with
// a known angular velocity), and files' roll, pitch, yaw come back as they went.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/errors.hpp"
#include "core/task_space.hpp"

namespace pkmlab {
namespace {

TaskPose pose(const Vec3& p, const Eigen::Quaterniond& q) {
  TaskPose x(7);
  x.head<3>() = p;
  x(3) = q.w(), x(4) = q.x(), x(5) = q.y(), x(6) = q.z();
  return x;
}

Eigen::Quaterniond rotation_of(const TaskPose& x) {
  return Eigen::Quaterniond(x(3), x(4), x(5), x(6));
}

TEST(TaskSpace, TranslationIsTheVectorSpace) {
  const TaskSpace& s = TaskSpace::translation();
  EXPECT_EQ(s.nv(), 3);
  EXPECT_EQ(s.npose(), 3);
  EXPECT_FALSE(s.has_orientation());
  const TaskPose a = Vec3(0.1, -0.2, 0.3), b = Vec3(0.05, 0.4, -0.1);
  EXPECT_EQ(s.difference(a, b), TaskVector(Vec3(0.1 - 0.05, -0.2 - 0.4, 0.3 + 0.1)));
  EXPECT_EQ(s.step(b, Vec3(1, 2, 3)), TaskPose(Vec3(1.05, 2.4, 2.9)));
  double rate[3];
  const double y[3] = {9, 9, 9};
  s.pose_rate(y, Vec3(4, 5, 6), rate);
  EXPECT_EQ(rate[0], 4);
  EXPECT_EQ(rate[2], 6);
  EXPECT_EQ(s.coordinates()[1].name, "y");
  EXPECT_EQ(s.coordinates()[1].error_unit, "mm");
  EXPECT_THROW(TaskSpace::vector(7, {"a", "b", "c", "d", "e", "f", "g"}), Error);
}

TEST(TaskSpace, RotationDifferenceIsTheRotationVectorAndStepItsInverse) {
  const TaskSpace s = TaskSpace::r3_so3();
  EXPECT_EQ(s.nv(), 6);
  EXPECT_EQ(s.npose(), 7);
  const Eigen::Quaterniond qa(Eigen::AngleAxisd(0.7, Vec3(1, 2, -1).normalized()));
  const Eigen::Quaterniond qb(Eigen::AngleAxisd(-0.4, Vec3(0.3, -1, 2).normalized()));
  const TaskPose a = pose(Vec3(0.1, 0.2, 0.3), qa), b = pose(Vec3(-0.1, 0.0, 0.5), qb);
  const TaskVector e = s.difference(a, b);
  ASSERT_EQ(e.size(), 6);
  EXPECT_LT((e.head<3>() - Vec3(0.2, 0.2, -0.2)).norm(), 1e-15);
  const Eigen::AngleAxisd rel(qa * qb.conjugate());
  EXPECT_LT((Vec3(e.tail<3>()) - rel.angle() * rel.axis()).norm(), 1e-12);
  // b (+) (a (-) b) = a, as rotations (q and -q are one rotation).
  const TaskPose back = s.step(b, e);
  EXPECT_LT((back.head<3>() - a.head<3>()).norm(), 1e-15);
  EXPECT_NEAR(std::abs(rotation_of(back).dot(qa)), 1.0, 1e-12);
  // A small difference is the small rotation itself; no difference is zero.
  const Vec3 small(1e-9, -2e-9, 3e-9);
  const TaskPose c = pose(
      Vec3::Zero(), Eigen::Quaterniond(Eigen::AngleAxisd(small.norm(), small.normalized())) * qb);
  EXPECT_LT((Vec3(s.difference(c, pose(Vec3::Zero(), qb)).tail<3>()) - small).norm(),
            1e-15);  // no acos-style loss at small angles
  EXPECT_EQ(s.difference(b, b).norm(), 0.0);
}

TEST(TaskSpace, PoseRateIntegratesToTheRotation) {
  // R(t) = exp(t omega) R0 (world-frame omega, constant): the quaternion's rate at t = 0.5 by
  // central differences of that closed form against pose_rate.
  const TaskSpace s = TaskSpace::r3_so3();
  const Vec3 omega(0.3, -1.2, 0.8), v(0.1, 0.2, -0.3);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.5, Vec3(0, 1, 1).normalized()));
  const auto at = [&](double t) {
    return pose(t * v,
                Eigen::Quaterniond(Eigen::AngleAxisd(t * omega.norm(), omega.normalized())) * q0);
  };
  TaskVector twist(6);
  twist << v, omega;
  const TaskPose x = at(0.5);
  double rate[7];
  s.pose_rate(x.data(), twist, rate);
  const double h = 1e-6;
  const TaskPose fd = (at(0.5 + h) - at(0.5 - h)) / (2 * h);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(rate[i], fd(i), 1e-9) << i;
}

TEST(TaskSpace, FilesGiveRollPitchYawInDegrees) {
  const TaskSpace s = TaskSpace::r3_so3();
  TaskVector c(6);
  c << 0.02, -0.01, 0.39, 5.0, -4.0, 8.0;
  const TaskPose x = s.from_file(c);
  // R = Rz(yaw) Ry(pitch) Rx(roll), written out.
  const double d = kPi / 180.0;
  const Mat3 R =
      (Eigen::AngleAxisd(8.0 * d, Vec3::UnitZ()) * Eigen::AngleAxisd(-4.0 * d, Vec3::UnitY()) *
       Eigen::AngleAxisd(5.0 * d, Vec3::UnitX()))
          .toRotationMatrix();
  EXPECT_LT((rotation_of(x).toRotationMatrix() - R).norm(), 1e-15);
  EXPECT_LT((s.to_file(x) - c).norm(), 1e-12);
  EXPECT_EQ(s.coordinates()[3].name, "roll");
  EXPECT_EQ(s.coordinates()[3].rate_name, "rx");  // the error's: about the world's x axis
  EXPECT_EQ(s.coordinates()[2].rate_name, "z");
  EXPECT_EQ(s.coordinates()[5].error_unit, "mrad");
  EXPECT_THROW(s.from_file(TaskVector(Vec3(1, 2, 3))), Error);
}

}  // namespace
}  // namespace pkmlab
