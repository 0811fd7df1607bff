// White measurement noise on the joint values q, reproducible inside an adaptive ODE solver.
//
// The right-hand side of the closed loop is called at times the integrator chooses, several
// times per step and sometimes back in time (rejected steps), so noise drawn from a sequential
// generator would depend on the call order and the tolerances. Here the noise is a function of
// the time alone: it is held constant over the intervals [k h, (k + 1) h) of length h = hold_s
// (a zero-order hold, as a sampled encoder would give), and on interval k joint i reads
//
//   n_i(t) = sigma * N_i,k,    N_i,k = standard normal of the counter stream derive_key(key, k, i)
//
// (core/counter_rng.hpp). Independent across joints and intervals, zero mean, variance
// sigma^2; the same for any solver, thread or call order; and a loop started earlier (the
// forced response of the Table-2 metrics) sees the same noise for t >= 0 as the run itself.
// The noise is a piecewise-constant input: CVODE restarts at low order after each jump, so noise
// costs steps (use a hold interval no shorter than the control period).
#pragma once

#include <cmath>
#include <cstdint>

#include "core/counter_rng.hpp"
#include "core/task_space.hpp"
#include "core/types.hpp"

namespace pkmlab {

struct JointNoise {
  double sigma = 0.0;     // standard deviation of each joint's noise (m); 0 = no noise
  double hold_s = 1e-3;   // length of the hold intervals (s), > 0
  std::uint64_t key = 0;  // selects the noise sequence (e.g. derived from a seed and a trial)

  bool enabled() const { return sigma > 0.0; }

  // Index of the hold interval holding t; a time within 1e-9 of an interval's length below its
  // start (rounding of k h) counts as in it.
  std::int64_t interval(double t) const {
    return static_cast<std::int64_t>(std::floor(t / hold_s + 1e-9));
  }

  // n(t) of `joints` joints (m); zero when disabled.
  JointVector at(double t, int joints) const {
    if (!enabled()) return JointVector::Zero(joints);
    const auto k = static_cast<std::uint64_t>(interval(t));  // two's complement for t < 0
    JointVector n(joints);
    for (int i = 0; i < joints; ++i) {
      rng::CounterRng r(rng::derive_key(key, k, static_cast<std::uint64_t>(i)));
      n(i) = sigma * r.normal();
    }
    return n;
  }
};

}  // namespace pkmlab
