// One finite-difference helper for every derivative test (central differences), and the number
// format of the tests' recorded properties. The derivatives with respect to a pose are taken on
// the task space's group (core/task_space.hpp): along a TaskVector direction e, d/dx f is
// (f(x (+) h e) - f(x (+) -h e)) / 2h with x (+) dx = TaskSpace::step (for R^3 x SO(3) the
// world-frame exponential (p + dp, exp(dphi) R)), so that a derivative is in the coordinates of
// the twist, as J = dq/dx, M, h and G_x are; for a vector space R^n these are the differences of
// x + dx, the very floating-point operations of the vector-space helpers.
#pragma once

#include <algorithm>
#include <cstdio>
#include <functional>
#include <string>

#include "core/task_space.hpp"
#include "core/types.hpp"

namespace pkmlab::testing {

// d/dt f(t) at t = 0 by central differences, for vector or matrix valued f.
template <class T>
T central_diff(const std::function<T(double)>& f, double h) {
  return (f(h) - f(-h)) / (2.0 * h);
}

// d^2/dt^2 f(t) at t = 0.
template <class T>
T central_diff2(const std::function<T(double)>& f, double h) {
  return (f(h) - 2.0 * f(0.0) + f(-h)) / (h * h);
}

// Gradient of a scalar function of a 3-vector at x.
inline Vec3 gradient(const std::function<double(const Vec3&)>& f, const Vec3& x, double h) {
  Vec3 g;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e(k) = h;
    g(k) = (f(x + e) - f(x - e)) / (2.0 * h);
  }
  return g;
}

// Jacobian of a 3-vector function of a 3-vector at x (column k = d f / d x_k).
inline Mat3 jacobian(const std::function<Vec3(const Vec3&)>& f, const Vec3& x, double h) {
  Mat3 J;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e(k) = h;
    J.col(k) = (f(x + e) - f(x - e)) / (2.0 * h);
  }
  return J;
}

// ---- on the task space's group

// h e_k: the TaskVector of nv values that is h in coordinate k and 0 elsewhere.
inline TaskVector unit_step(int nv, int k, double h) {
  TaskVector e = TaskVector::Zero(nv);
  e(k) = h;
  return e;
}

// The gradient of a scalar function of the pose at x, in the twist's coordinates (nv values):
// component k = (f(x (+) h e_k) - f(x (+) -h e_k)) / 2h, the generalised force conjugate to the
// twist (for a potential energy: the static load in the twist's wrench coordinates).
template <class F>
TaskVector group_gradient(const TaskSpace& space, F&& f, const TaskPose& x, double h) {
  const int n = space.nv();
  TaskVector g(n);
  for (int k = 0; k < n; ++k) {
    const TaskVector e = unit_step(n, k, h);
    g(k) = (f(space.step(x, e)) - f(space.step(x, -e))) / (2.0 * h);
  }
  return g;
}

// The Jacobian of a vector function of the pose at x in the twist's coordinates (column k =
// (f(x (+) h e_k) - f(x (+) -h e_k)) / 2h): for f = IK it is J = dq/dx, nq x nv. Out is a
// dynamic-size matrix type (Jacobian by default; Eigen::MatrixXd for a longer f).
template <class Out = Jacobian, class F>
Out group_jacobian(const TaskSpace& space, F&& f, const TaskPose& x, double h) {
  const int n = space.nv();
  Out J;
  for (int k = 0; k < n; ++k) {
    const TaskVector e = unit_step(n, k, h);
    const auto plus = f(space.step(x, e)).eval();
    const auto minus = f(space.step(x, -e)).eval();
    if (k == 0) J.resize(plus.size(), n);
    J.col(k) = (plus - minus) / (2.0 * h);
  }
  return J;
}

// The velocity of a pose path x(t) at t = 0 in the twist's coordinates: the central difference
// difference(x(h), x(-h)) / 2h (TaskSpace::difference; for the rotation log(R(h) R(-h)^T) / 2h,
// the world-frame angular velocity to O(h^2)).
template <class F>
TaskVector pose_velocity(const TaskSpace& space, F&& x_of_t, double h) {
  return space.difference(x_of_t(h), x_of_t(-h)) / (2.0 * h);
}

// The term of Lagrange's equations that the twist's coordinates add (Boltzmann-Hamel: a twist is
// a quasi-velocity, not the rate of a coordinate, and the rotations' directions do not commute):
// with T = x_dot^T M x_dot / 2 and the gradients taken along the group (group_gradient),
//   h(x, x_dot) = M_dot x_dot - dT/dx + grad V + hamel_term(M x_dot, x_dot),
// where for R^3 x SO(3) with the world-frame twist (p_dot, omega) and momentum (l, pi) = M x_dot
// hamel_term = (0, pi x omega); zero for a vector space. (For a free rigid body pi = I_w omega,
// M_dot omega = omega x pi and dT/dphi = pi x omega: h = omega x pi, Euler's equations in the
// world frame; tests/machines/test_group_differences.cpp checks it against a body's closed form.)
inline TaskVector hamel_term(const TaskSpace& space, const TaskVector& momentum,
                             const TaskVector& xdot) {
  TaskVector out = TaskVector::Zero(space.nv());
  const Eigen::Index r = space.rotations_from();
  // (The sizes checked, which also tells the compiler that the rotation lies within the values.)
  if (r < 0 || momentum.size() < r + 3 || xdot.size() < r + 3 || out.size() < r + 3) return out;
  const Vec3 pi = momentum.segment<3>(r), omega = xdot.segment<3>(r);
  out.segment<3>(r) = pi.cross(omega);
  return out;
}

template <class A, class B>
double rel_err(const A& approx, const B& exact) {
  const double scale = std::max(1.0e-300, static_cast<double>(exact.norm()));
  return (approx - exact).norm() / scale;
}

// A number for RecordProperty, in scientific notation.
inline std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

}  // namespace pkmlab::testing
