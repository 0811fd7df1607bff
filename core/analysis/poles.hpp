// Poles of linearised error loops, for the controllers' bandwidth rules (Controller::
// bandwidth_hz): the fastest pole of e'' + D e' + S e = 0.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/control.hpp"
#include "core/errors.hpp"
#include "core/machine.hpp"
#include "core/trajectory.hpp"
#include "core/types.hpp"

namespace pkmlab {

// The largest |eigenvalue| of the error loop e'' + D e' + S e = 0 (S, D per unit mass).
double max_pole(const TaskMatrix& S, const TaskMatrix& D);

// The same for a scalar loop e'' + d e' + k e = 0 (per axis), in closed form: a repeated root
// at zeta = 1 is exact here, where an eigensolver would perturb it by sqrt(machine epsilon).
double max_pole(double k, double d);

// The slowest decay rate of the same loops: min over the poles of -Re(pole) (1/s); 0 (or
// negative) for a loop that is not asymptotically stable.
double slowest_decay(const TaskMatrix& S, const TaskMatrix& D);
double slowest_decay(double k, double d);

// max over ctx.samples points of the trajectory in [0, ctx.t_end] of fn(kinematic state of
// `model` at the desired point, desired point). Throws ParameterError for fewer than 2 samples
// and Error without a trajectory.
template <class F>
double max_along(const Machine& model, const BandwidthContext& ctx, F&& fn) {
  if (ctx.samples < 2)
    throw ParameterError("optimise_gains.bandwidth_samples", ctx.samples, "must be >= 2");
  if (ctx.trajectory == nullptr) throw Error("loop bandwidth: no trajectory given");
  double best = -INFINITY;
  const auto s = model.create_state();
  for (int k = 0; k < ctx.samples; ++k) {
    const double t = ctx.t_end * k / (ctx.samples - 1);
    const TrajectoryPoint pt = ctx.trajectory->sample(t);
    model.kinematics(pt.p, *s);
    best = std::max(best, fn(*s, pt));
  }
  return best;
}

// The same with the minimum.
template <class F>
double min_along(const Machine& model, const BandwidthContext& ctx, F&& fn) {
  return -max_along(model, ctx,
                    [&](const KinematicState& s, const TrajectoryPoint& pt) { return -fn(s, pt); });
}

}  // namespace pkmlab
