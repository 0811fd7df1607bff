// One finite-difference helper for every derivative test (central differences), and the number
// format of the tests' recorded properties.
#pragma once

#include <algorithm>
#include <cstdio>
#include <functional>
#include <string>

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
