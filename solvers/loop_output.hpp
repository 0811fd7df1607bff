// How the closed-loop simulator reads its outputs (internal to solvers/closed_loop.cpp): the state
// between CVODE's steps from a Hermite polynomial on the step, and a sample's poses and errors
// from the state.
#pragma once

#include "core/task_space.hpp"
#include "core/trajectory.hpp"
#include "solvers/closed_loop.hpp"

namespace pkmlab {

// The current step [t_a, t_b] of the integrator, with the state and its first and second
// derivatives at both ends (y'' only when `quintic`: the step's order is at least 2).
struct HermiteStep {
  double t_a = 0, t_b = 0;
  LoopState y_a, yd_a, ydd_a, y_b, yd_b, ydd_b;
  bool quintic = false;

  // y(t) for t in the step, in its first n values (n = 6: fixed size; the rest of y untouched):
  // quintic Hermite from y, y', y'' at both ends, else cubic from y, y'.
  void interpolate(double t, int n, LoopState& y) const {
    const double h = t_b - t_a;
    if (!(h > 0)) {
      y.head(n) = y_b.head(n);
    } else if (quintic) {
      const double s1 = (t - t_a) / h, s2 = s1 * s1, s3 = s2 * s1, s4 = s3 * s1, s5 = s4 * s1;
      const double h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5, h1 = s1 - 6 * s3 + 8 * s4 - 3 * s5,
                   h2 = 0.5 * (s2 - 3 * s3 + 3 * s4 - s5), h3 = 10 * s3 - 15 * s4 + 6 * s5,
                   h4 = -4 * s3 + 7 * s4 - 3 * s5, h5 = 0.5 * (s3 - 2 * s4 + s5);
      const double c1 = h1 * h, c2 = h2 * h * h, c4 = h4 * h, c5 = h5 * h * h;
      if (n == 6) {
        y.head<6>() = h0 * y_a.head<6>() + c1 * yd_a.head<6>() + c2 * ydd_a.head<6>() +
                      h3 * y_b.head<6>() + c4 * yd_b.head<6>() + c5 * ydd_b.head<6>();
      } else {
        y.head(n) = h0 * y_a.head(n) + c1 * yd_a.head(n) + c2 * ydd_a.head(n) + h3 * y_b.head(n) +
                    c4 * yd_b.head(n) + c5 * ydd_b.head(n);
      }
    } else {
      const double s1 = (t - t_a) / h, s2 = s1 * s1, s3 = s2 * s1;
      y.head(n) = (2 * s3 - 3 * s2 + 1) * y_a.head(n) + (s3 - 2 * s2 + s1) * h * yd_a.head(n) +
                  (-2 * s3 + 3 * s2) * y_b.head(n) + (s3 - s2) * h * yd_b.head(n);
    }
  }
};

// A sample's poses and errors at the loop state y = (x, x_dot, ...) for the desired point d:
// s.xd, s.x (the pose made a pose), s.e = x_d (-) x, s.edot = x_dot_d - x_dot. N = 3 or 6 for the
// vector spaces R^3 and R^6, in Eigen's fixed-size arithmetic (the same floating-point operations
// as the generic path), Eigen::Dynamic for any task space.
template <int N>
void record_errors(const TaskSpace& space, const TrajectoryPoint& d, const double* y, Sample& s) {
  if constexpr (N == Eigen::Dynamic) {
    const int npose = space.npose(), nv = space.nv();
    assign(s.xd, d.p);
    space.pose_from(y, s.x);
    assign(s.e, space.difference(d.p, s.x));
    assign(s.edot, d.v);
    for (int i = 0; i < nv; ++i) s.edot(i) -= y[npose + i];
  } else {
    using V = Eigen::Matrix<double, N, 1>;
    const Eigen::Map<const V> x(y), xdot(y + N);
    s.xd.resize(N);
    s.x.resize(N);
    s.e.resize(N);
    s.edot.resize(N);
    as_dim<N>(s.xd) = as_dim<N>(d.p);
    as_dim<N>(s.x) = x;
    as_dim<N>(s.e) = as_dim<N>(d.p) - x;
    as_dim<N>(s.edot) = as_dim<N>(d.v) - xdot;
  }
}

using RecordErrors = void (*)(const TaskSpace&, const TrajectoryPoint&, const double*, Sample&);

// record_errors for the space, its dimension chosen once (per run, not per sample).
inline RecordErrors record_errors_for(const TaskSpace& space) {
  if (space.kind() != TaskSpace::Kind::Vector) return &record_errors<Eigen::Dynamic>;
  return with_dimension(space.nv(), [](auto n) -> RecordErrors { return &record_errors<n()>; });
}

}  // namespace pkmlab
