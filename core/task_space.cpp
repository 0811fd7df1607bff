#include "core/task_space.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>

#include "core/errors.hpp"

namespace pkmlab {

namespace {

constexpr double kRadToDeg = 180.0 / kPi;

Eigen::Quaterniond quaternion_of(const TaskPose& x) {
  return Eigen::Quaterniond(x(3), x(4), x(5), x(6));
}

void set_quaternion(TaskPose& x, const Eigen::Quaterniond& q) {
  x(3) = q.w(), x(4) = q.x(), x(5) = q.y(), x(6) = q.z();
}

// log: SO(3) -> R^3, the rotation vector of q (|angle| <= pi).
Vec3 rotation_vector(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // the shorter way round
  const Vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;  // angle = 2 asin(s) ~ 2 s
  return (2.0 * std::atan2(s, q.w()) / s) * v;
}

// exp: R^3 -> SO(3).
Eigen::Quaterniond quaternion_exp(const Vec3& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) {
    Eigen::Quaterniond q(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
    return q.normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

}  // namespace

TaskSpace TaskSpace::vector(int n, std::vector<std::string> names) {
  if (n < 1 || n > kMaxDof || static_cast<int>(names.size()) != n)
    throw Error("a task space R^n has 1 to " + std::to_string(kMaxDof) +
                " coordinates, each named");
  TaskSpace s;
  s.kind_ = Kind::Vector;
  s.nv_ = s.npose_ = n;
  for (std::string& name : names)
    s.coordinates_.push_back({name, "m", 1.0, "mm", 1e3, false, name});
  return s;
}

TaskSpace TaskSpace::r3_so3() {
  TaskSpace s;
  s.kind_ = Kind::R3xSO3;
  s.nv_ = 6;
  s.npose_ = 7;
  for (const char* name : {"x", "y", "z"})
    s.coordinates_.push_back({name, "m", 1.0, "mm", 1e3, false, name});
  const char* const angles[] = {"roll", "pitch", "yaw"};
  const char* const axes[] = {"rx", "ry", "rz"};
  for (int i = 0; i < 3; ++i)
    s.coordinates_.push_back({angles[i], "deg", kRadToDeg, "mrad", 1e3, true, axes[i]});
  return s;
}

const TaskSpace& TaskSpace::translation() {
  static const TaskSpace space = vector(3, {"x", "y", "z"});
  return space;
}

TaskVector TaskSpace::so3_difference(const TaskPose& to, const TaskPose& from) const {
  TaskVector e(6);
  e.head<3>() = to.head<3>() - from.head<3>();
  e.tail<3>() = rotation_vector(quaternion_of(to) * quaternion_of(from).conjugate());
  return e;
}

TaskPose TaskSpace::so3_step(const TaskPose& x, const TaskVector& dx) const {
  TaskPose y(7);
  y.head<3>() = x.head<3>() + dx.head<3>();
  set_quaternion(y, (quaternion_exp(dx.tail<3>()) * quaternion_of(x)).normalized());
  return y;
}

void TaskSpace::so3_pose_rate(const double* x, const TaskVector& v, double* out) const {
  for (int i = 0; i < 3; ++i) out[i] = v(i);
  // q_dot = 1/2 (0, omega) * q with omega in the world frame.
  const Eigen::Quaterniond q(x[3], x[4], x[5], x[6]);
  const Eigen::Quaterniond w(0.0, v(3), v(4), v(5));
  const Eigen::Quaterniond r = w * q;
  out[3] = 0.5 * r.w(), out[4] = 0.5 * r.x(), out[5] = 0.5 * r.y(), out[6] = 0.5 * r.z();
}

TaskVector TaskSpace::to_file(const TaskPose& x) const {
  if (kind_ == Kind::Vector) return x;
  TaskVector c(6);
  c.head<3>() = x.head<3>();
  // R = Rz(yaw) Ry(pitch) Rx(roll): Eigen's eulerAngles(2, 1, 0) gives (yaw, pitch, roll).
  const Mat3 R = quaternion_of(x).normalized().toRotationMatrix();
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  // (+ 0.0: an angle of -0, pitch = asin(-0) at R = I, is written as 0.)
  c(3) = roll * kRadToDeg + 0.0, c(4) = pitch * kRadToDeg + 0.0, c(5) = yaw * kRadToDeg + 0.0;
  return c;
}

TaskPose TaskSpace::from_file(const TaskVector& c) const {
  if (c.size() != nv_)
    throw Error("a pose of this task space has " + std::to_string(nv_) + " coordinates, not " +
                std::to_string(c.size()));
  if (kind_ == Kind::Vector) return c;
  TaskPose x(7);
  x.head<3>() = c.head<3>();
  const Eigen::Quaterniond q = Eigen::AngleAxisd(c(5) / kRadToDeg, Vec3::UnitZ()) *
                               Eigen::AngleAxisd(c(4) / kRadToDeg, Vec3::UnitY()) *
                               Eigen::AngleAxisd(c(3) / kRadToDeg, Vec3::UnitX());
  set_quaternion(x, q.normalized());
  return x;
}

TaskMatrix inverse_of(const TaskMatrix& M) {
  return with_dimension(M.rows(), [&M](auto n) -> TaskMatrix {
    return typename Dim<n()>::Matrix(as_dim<n()>(M)).inverse();
  });
}

TaskVector solve_spd(const TaskMatrix& M, const TaskVector& b) {
  return with_dimension(M.rows(), [&](auto n) -> TaskVector {
    // Solved into the fixed-size type (Eigen unrolls its triangular solves there).
    const typename Dim<n()>::Vector x =
        typename Dim<n()>::Matrix(as_dim<n()>(M)).llt().solve(as_dim<n()>(b));
    return x;
  });
}

TaskVector mul_general(const TaskMatrix& A, const TaskVector& x) {
  TaskVector out;
  out.noalias() = A * x;
  return out;
}

TaskVector mul(const TaskMatrix& A, const Vec3& x) {
  if (A.rows() == 3 && A.cols() == 3) return as_dim<3>(A) * x;
  return A * x;
}

TaskMatrix mul(const TaskMatrix& A, const TaskMatrix& B) {
  if (A.rows() == 3 && A.cols() == 3 && B.rows() == 3 && B.cols() == 3)
    return Mat3(as_dim<3>(A) * as_dim<3>(B));
  if (A.rows() == 6 && A.cols() == 6 && B.rows() == 6 && B.cols() == 6)
    return Mat6(as_dim<6>(A) * as_dim<6>(B));
  return A * B;
}

}  // namespace pkmlab
