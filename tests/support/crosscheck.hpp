// Shared by the Simbody cross-check tests of both machines (tests/simbody/, tests/delta/): the
// open-loop forward run of the two plants from the same state under the same forces, and the
// checks of its differences against their bounds.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>

#include "solvers/simbody/crosscheck.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab::testing {

// crosscheck_forward's options with the run's length (s) and output rate (Hz), the integrators'
// defaults otherwise.
inline ForwardCrosscheckOptions forward_options(double duration_s, double rate_hz) {
  ForwardCrosscheckOptions opt;
  opt.duration_s = duration_s;
  opt.rate_hz = rate_hz;
  return opt;
}

// The largest differences a forward cross-check may show.
struct ForwardBounds {
  std::size_t samples;                  // output times of the run
  double same_position, same_velocity;  // m, m/s: both plants on CVODE (only the models differ)
  double own_position, own_velocity;    // m, m/s: Simbody on its own integrator against ours
  double constraint;                    // m, Simbody's projection
};

// Every difference of fc within its bound; the position differences recorded as properties.
inline void expect_forward_agreement(const ForwardCrosscheck& fc, const ForwardBounds& b) {
  ASSERT_EQ(fc.t.size(), b.samples);
  EXPECT_LT(fc.same_integrator_position, b.same_position);
  EXPECT_LT(fc.same_integrator_velocity, b.same_velocity);
  EXPECT_LT(fc.own_integrator_position, b.own_position);
  EXPECT_LT(fc.own_integrator_velocity, b.own_velocity);
  EXPECT_LT(fc.max_constraint_error, b.constraint);
  ::testing::Test::RecordProperty("same_integrator_position_m", sci(fc.same_integrator_position));
  ::testing::Test::RecordProperty("own_integrator_position_m", sci(fc.own_integrator_position));
}

}  // namespace pkmlab::testing
