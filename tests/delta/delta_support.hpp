// Helpers of the Delta's tests: the default machine (built from its own specs, not through the
// registry), seeded random states near the path D1, and central differences.
#pragma once

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include "core/machines/delta/delta_machine.hpp"
#include "core/trajectories/delta_d1.hpp"

namespace pkmlab::delta::testing {

inline std::shared_ptr<const DeltaMachine> machine(const ParameterSet& p) {
  return std::dynamic_pointer_cast<const DeltaMachine>(make(p));
}
inline ParameterSet defaults() { return ParameterSet(parameter_specs()); }
inline std::shared_ptr<const DeltaMachine> default_delta() { return machine(defaults()); }
inline std::shared_ptr<const DeltaMachine> delta_with(const std::string& name, double value) {
  ParameterSet p = defaults();
  p.set(name, value);
  return machine(p);
}

// Points of D1 at random times plus a random offset (each component in [-offset, offset]).
class RandomStates {
 public:
  explicit RandomStates(unsigned seed, double offset_m = 0.02) : rng_(seed), offset_(offset_m) {}
  Vec3 position() {
    std::uniform_real_distribution<double> t(0.0, d1_.duration());
    return d1_.sample(t(rng_)).p + vector(offset_);
  }
  Vec3 vector(double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    const double a = u(rng_), b = u(rng_), c = u(rng_);
    return Vec3(a, b, c);
  }

 private:
  DeltaD1Trajectory d1_;
  std::mt19937_64 rng_;
  double offset_;
};

template <class T>
T central_diff(const std::function<T(double)>& f, double h) {
  return (f(h) - f(-h)) / (2.0 * h);
}
template <class T>
T central_diff2(const std::function<T(double)>& f, double h) {
  return (f(h) - 2.0 * f(0.0) + f(-h)) / (h * h);
}
inline Mat3 jacobian(const std::function<Vec3(const Vec3&)>& f, const Vec3& x, double h) {
  Mat3 J;
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = h * Vec3::Unit(k);
    J.col(k) = (f(x + e) - f(x - e)) / (2.0 * h);
  }
  return J;
}
template <class A, class B>
double rel_err(const A& approx, const B& exact) {
  const double scale = std::max(1.0e-300, static_cast<double>(exact.norm()));
  return (approx - exact).norm() / scale;
}
inline std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

}  // namespace pkmlab::delta::testing
