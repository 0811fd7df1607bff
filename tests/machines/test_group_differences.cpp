// The finite differences on the task space's group that the generic machine tests take
// (tests/support/numdiff.hpp, tests/support/machines.hpp), checked against closed forms on
// R^3 x SO(3) before any machine with orientation exists, and on R^3 against the vector-space
// helpers they replaced (the same floating-point operations, so equal to the bit):
//   - the group Jacobian of a body point f(x) = p + R b is [I, -[R b]x] (3 x 6);
//   - along x(t) = x (+) t xi = (p + t v, exp(t omega) R) the world-frame twist is xi throughout
//     (pose_velocity of the curve), so x_ddot = 0 and the second difference of f is
//     q_ddot = J_dot xi = omega x (omega x R b);
//   - pose_velocity of a closed-form motion R(t) = Rz(a t) Rx(b t) R0 is its world-frame angular
//     velocity a e_z + b Rz(a t) e_x;
//   - Lagrange's equations on the group with the Boltzmann-Hamel term (hamel_term) give the h of
//     a rigid body with its centre of mass off the pose's point, in gravity, from its T and V, and
//     the gradient of V its static load; without the term they do not.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "core/task_space.hpp"
#include "tests/support/machines.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::central_diff;
using testing::central_diff2;
using testing::group_gradient;
using testing::group_jacobian;
using testing::hamel_term;
using testing::pose_velocity;
using testing::rel_err;

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

TaskPose pose_of(const Vec3& p, const Eigen::Quaterniond& q) {
  TaskPose x(7);
  x.head<3>() = p;
  x(3) = q.w(), x(4) = q.x(), x(5) = q.y(), x(6) = q.z();
  return x;
}
Vec3 position_of(const TaskPose& x) { return x.head<3>(); }
Mat3 rotation_of(const TaskPose& x) {
  return Eigen::Quaterniond(x(3), x(4), x(5), x(6)).normalized().toRotationMatrix();
}

class Random {
 public:
  explicit Random(unsigned seed) : rng_(seed) {}
  Vec3 vec(double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    const double a = u(rng_), b = u(rng_), c = u(rng_);
    return Vec3(a, b, c);
  }
  TaskPose pose() {
    std::normal_distribution<double> n(0.0, 1.0);
    const double w = n(rng_), x = n(rng_), y = n(rng_), z = n(rng_);
    return pose_of(vec(0.5), Eigen::Quaterniond(w, x, y, z).normalized());
  }
  TaskVector twist(double scale) {
    TaskVector xi(6);
    xi << vec(scale), vec(scale);
    return xi;
  }

 private:
  std::mt19937_64 rng_;
};

// A rigid body: mass m, its centre of mass at R b from the pose's point p, its inertia I_b about
// the centre in its own frame, in gravity g (the world's).
struct Body {
  double m = 2.5;
  Vec3 b = Vec3(0.12, -0.05, 0.08);
  Mat3 I_b = (Mat3() << 0.031, 0.002, -0.001, 0.002, 0.024, 0.003, -0.001, 0.003, 0.042).finished();
  Vec3 g = Vec3(0.0, 0.0, -9.81);

  Vec3 r(const TaskPose& x) const { return rotation_of(x) * b; }
  Mat3 I_w(const TaskPose& x) const {
    const Mat3 R = rotation_of(x);
    return R * I_b * R.transpose();
  }
  // T = m |p_dot + omega x r|^2 / 2 + omega^T I_w omega / 2, body by body.
  double kinetic(const TaskPose& x, const TaskVector& xi) const {
    const Vec3 v = xi.head<3>(), w = xi.tail<3>();
    const Vec3 c_dot = v + w.cross(r(x));
    return 0.5 * m * c_dot.squaredNorm() + 0.5 * w.dot(I_w(x) * w);
  }
  double potential(const TaskPose& x) const { return -m * g.dot(position_of(x) + r(x)); }
  // M = [m I, -m [r]x; m [r]x, I_w - m [r]x^2].
  TaskMatrix mass(const TaskPose& x) const {
    const Mat3 S = skew(r(x));
    TaskMatrix M(6, 6);
    M << m * Mat3::Identity(), -m * S, m * S, I_w(x) - m * S * S;
    return M;
  }
  // Newton-Euler at the pose's point: f = m c_ddot - m g, n = N_c + r x f with
  // c_ddot = p_ddot + omega_dot x r + omega x (omega x r) and N_c = I_w omega_dot + omega x I_w
  // omega: h is what remains at x_ddot = 0.
  TaskVector h(const TaskPose& x, const TaskVector& xi) const {
    const Vec3 w = xi.tail<3>(), rr = r(x);
    const Vec3 f = m * w.cross(w.cross(rr)) - m * g;
    TaskVector out(6);
    out << f, rr.cross(f) + w.cross(I_w(x) * w);
    return out;
  }
};

// f(x) = p + R b: the group Jacobian [I, -[R b]x] (h = 1e-6, as the machines' J).
TEST(GroupDifferences, JacobianOfABodyPointIsIdentityAndMinusSkewOfRb) {
  const TaskSpace space = TaskSpace::r3_so3();
  Random rnd(1);
  const Vec3 b(0.3, -0.2, 0.15);
  for (int k = 0; k < 50; ++k) {
    const TaskPose x = rnd.pose();
    const auto point = [&](const TaskPose& y) -> Vec3 {
      return position_of(y) + rotation_of(y) * b;
    };
    const Eigen::MatrixXd fd = group_jacobian<Eigen::MatrixXd>(space, point, x, 1e-6);
    Eigen::MatrixXd exact(3, 6);
    exact << Mat3::Identity(), -skew(rotation_of(x) * b);
    EXPECT_LT(rel_err(fd, exact), 1e-8);
  }
}

// The curve x (+) t xi has the constant world-frame twist xi (x_ddot = 0), and the second
// difference of the body point along it is J_dot xi = omega x (omega x R b) (h = 1e-3 s, as the
// machines' J_dot x_dot; the first difference of J xi along it, h = 1e-6, the same).
TEST(GroupDifferences, AlongAConstantTwistTheSecondDifferenceIsJdotXdot) {
  const TaskSpace space = TaskSpace::r3_so3();
  Random rnd(2);
  const Vec3 b(0.3, -0.2, 0.15);
  for (int k = 0; k < 50; ++k) {
    const TaskPose x = rnd.pose();
    const TaskVector xi = rnd.twist(1.0);
    const Vec3 w = xi.tail<3>();
    const auto at = [&](double t) { return space.step(x, t * xi); };
    for (const double t : {0.0, 0.3, -0.7}) {
      const TaskVector twist = pose_velocity(
          space, [&](double h) { return at(t + h); }, 1e-5);
      EXPECT_LT(rel_err(twist, xi), 1e-9) << "t = " << t;
    }
    const auto point = [&](double t) -> Vec3 {
      const TaskPose y = at(t);
      return position_of(y) + rotation_of(y) * b;
    };
    const Vec3 rb = rotation_of(x) * b;
    const Vec3 exact = w.cross(w.cross(rb));
    EXPECT_LT(rel_err(central_diff2<Vec3>(point, 1e-3), exact), 1e-6);
    // J(x(t)) xi = v - [R(t) b]x omega, differentiated once.
    const Vec3 jdot_xi = central_diff<Vec3>(
        [&](double t) -> Vec3 {
          const Vec3 rt = rotation_of(at(t)) * b;
          return xi.head<3>() - skew(rt) * w;
        },
        1e-6);
    EXPECT_LT(rel_err(jdot_xi, exact), 1e-8);
  }
}

// The velocity of a pose path from the difference of its poses: for p(t) = (sin t, t^2, cos 2t)
// and R(t) = Rz(a t) Rx(b t) R0, (p_dot, a e_z + b Rz(a t) e_x) to O(h^2) (h = 1e-5 s, to 1e-8
// of the speed, as the default trajectories' check).
TEST(GroupDifferences, PoseVelocityIsTheWorldFrameTwist) {
  const TaskSpace space = TaskSpace::r3_so3();
  const double a = 1.3, b = -0.8;
  const Eigen::Quaterniond R0(Eigen::AngleAxisd(0.4, Vec3(1, 2, -1).normalized()));
  const auto rz = [&](double t) { return Eigen::AngleAxisd(a * t, Vec3::UnitZ()); };
  const auto x_of = [&](double t) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(rz(t)) *
                                 Eigen::Quaterniond(Eigen::AngleAxisd(b * t, Vec3::UnitX())) * R0;
    return pose_of(Vec3(std::sin(t), t * t, std::cos(2 * t)), q);
  };
  for (const double t : {0.0, 0.4, 1.1, 2.5, -1.7}) {
    TaskVector exact(6);
    exact << Vec3(std::cos(t), 2 * t, -2 * std::sin(2 * t)),
        a * Vec3::UnitZ() + b * (rz(t) * Vec3::UnitX());
    const TaskVector fd = pose_velocity(
        space, [&](double h) { return x_of(t + h); }, 1e-5);
    EXPECT_LT(rel_err(fd, exact), 1e-8) << "t = " << t;
  }
}

// Lagrange's equations in the twist's coordinates: h = M_dot xi - dT/dx + grad V +
// hamel_term(M xi, xi), the derivatives on the group (M_dot along x (+) t xi, h = 1e-6, as the
// machines' test), against the body's Newton-Euler h; without the Hamel term they miss it by
// |pi x omega|, far above the tolerance. At rest, grad V is the static load (-m g, -m R b x g).
TEST(GroupDifferences, LagrangeWithTheHamelTermIsTheRigidBodysH) {
  const TaskSpace space = TaskSpace::r3_so3();
  const Body body;
  Random rnd(3);
  double worst = 0, worst_without = 0;
  for (int k = 0; k < 50; ++k) {
    const TaskPose x = rnd.pose();
    const TaskVector xi = rnd.twist(2.0);
    const TaskMatrix M = body.mass(x);
    EXPECT_NEAR(body.kinetic(x, xi), 0.5 * xi.dot(M * xi), 1e-13 * body.kinetic(x, xi));
    const TaskMatrix Mdot =
        central_diff<TaskMatrix>([&](double t) { return body.mass(space.step(x, t * xi)); }, 1e-6);
    const TaskVector dTdx = group_gradient(
        space, [&](const TaskPose& y) { return body.kinetic(y, xi); }, x, 1e-6);
    const TaskVector gradV = group_gradient(
        space, [&](const TaskPose& y) { return body.potential(y); }, x, 1e-6);
    const TaskVector without = Mdot * xi - dTdx + gradV;
    const TaskVector with = without + hamel_term(space, M * xi, xi);
    const TaskVector exact = body.h(x, xi);
    worst = std::max(worst, rel_err(with, exact));
    worst_without = std::max(worst_without, rel_err(without, exact));
    TaskVector load(6);
    load << -body.m * body.g, -body.m * body.r(x).cross(body.g);
    EXPECT_LT(rel_err(gradV, load), 1e-9);
    EXPECT_LT(rel_err(gradV, body.h(x, TaskVector::Zero(6))), 1e-9);
  }
  EXPECT_LT(worst, 1e-7) << "h against Lagrange on the group with the Hamel term";
  EXPECT_GT(worst_without, 1e-3) << "without the Hamel term Lagrange should miss h";
}

// On R^3 the group helpers are the vector-space ones, operation for operation: equal to the bit
// (the generic tests keep the 3-DOF machines' numbers), and the Hamel term is zero.
TEST(GroupDifferences, OnR3TheHelpersAreTheVectorSpaceDifferences) {
  const TaskSpace& space = TaskSpace::translation();
  Random rnd(4);
  const auto f = [](const Vec3& x) -> Vec3 {
    return Vec3(std::sin(x.x()) * x.y(), std::exp(0.3 * x.z()) + x.x() * x.x(),
                std::cos(x.y() - x.z()));
  };
  const auto V = [](const Vec3& x) { return std::sin(x.x()) * std::cosh(x.y()) + x.z() * x.x(); };
  for (int k = 0; k < 20; ++k) {
    const Vec3 x = rnd.vec(1.0);
    const TaskPose xp = x;
    const Jacobian J = group_jacobian(
        space, [&](const TaskPose& y) { return JointVector(f(Vec3(y))); }, xp, 1e-6);
    EXPECT_EQ(Mat3(J), testing::jacobian(f, x, 1e-6));
    const TaskVector g = group_gradient(
        space, [&](const TaskPose& y) { return V(Vec3(y)); }, xp, 1e-6);
    EXPECT_EQ(Vec3(g), testing::gradient(V, x, 1e-6));
    const Vec3 v = rnd.vec(0.3);
    const TaskVector vp = v;
    const auto path = [&](double t) -> Vec3 { return f(x + t * v); };
    const TaskVector pv = pose_velocity(
        space, [&](double t) -> TaskPose { return path(t); }, 1e-5);
    EXPECT_EQ(Vec3(pv), central_diff<Vec3>(path, 1e-5));
    EXPECT_EQ(space.step(xp, 1e-3 * vp), TaskPose(x + 1e-3 * v));
    EXPECT_EQ(hamel_term(space, vp, vp), TaskVector::Zero(3));
  }
}

}  // namespace
}  // namespace pkmlab
