// Helpers of the Delta's tests: the default machine (built from its own specs, not through the
// registry), seeded random states near the path D1, and central differences.
#pragma once

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include "core/machines/delta/delta_d1.hpp"
#include "core/machines/delta/delta_machine.hpp"
#include "tests/support/numdiff.hpp"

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

// The finite differences and error measures of tests/support/numdiff.hpp.
using pkmlab::testing::central_diff;
using pkmlab::testing::central_diff2;
using pkmlab::testing::jacobian;
using pkmlab::testing::rel_err;
using pkmlab::testing::sci;

}  // namespace pkmlab::delta::testing
