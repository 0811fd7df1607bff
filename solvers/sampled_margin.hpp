// A stability margin of a sampled-data closed loop, computed before running it (docs/MODEL.md
// section 5.12): the loop linearised about points of its desired motion and discretised over one
// control period, its eigenvalues, and the largest modulus. The map takes the loop's state at a
// sample instant to the next one: the plant's continuous states (x, x_dot and its internal
// states: actuator lag and rate limiter, friction bristles, the structural mode) under the
// command held by the zero-order hold, and the sensing's memory (the encoders' past readings
// that the measurement delay and the velocity difference use, and the velocity filter's state),
// through the sensing and the controller at the instant. Linearised by central differences of
// the plant's right-hand side and of the sensing-and-control path; the held command's effect
// over the period is exact for the linearised plant (the matrix exponential of the augmented
// system). Quantisation and joint noise are left out (they are not differentiable: the margin is
// the loop's without them), and a controller's own states (an adaptive law's estimates) are held
// at their initial values (the adaptation is slow against the loop's dynamics; its frozen-time
// eigenvalues at 1 would otherwise set the spectral radius).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "solvers/closed_loop.hpp"

namespace pkmlab {

struct MarginOptions {
  // Points of the desired motion where the loop is linearised: t_k = t_from + (t_end - t_from)
  // (k + 1/2) / points (0: no margin is computed). The margin is the worst of them.
  int points = 5;
  double t_from = 0.0;
  double relative_step = 1e-7;  // central differences: step relative_step max(1, |value|)
  // The operating point at each point t: the loop's tracking error there (e = x_d - x, e_dot)
  // and its controller's states (empty: initial_state()), e.g. from the ideal loop's run; no
  // function: on the desired motion (e = 0) with the controller's initial states.
  struct OperatingPoint {
    TaskVector e, edot;  // nv values each (empty: zero)
    std::vector<double> z;
  };
  std::function<OperatingPoint(double)> operating_point;
};

struct SampledMargin {
  bool computed = false;
  std::string note;               // why no margin was computed ("" when computed)
  double spectral_radius = 0;     // max |lambda| of the one-period map, the worst point's
  double frequency_hz = 0;        // of that eigenvalue: |arg lambda| / (2 pi T)
  double damping_ratio = 0;       // of that eigenvalue: -ln|lambda| / |ln lambda|
  double t_s = 0;                 // the worst point
  double t_from_s = 0;            // the points lie in [t_from, t_end]
  int dimension = 0;              // the map's size: plant states and sensing memory
  std::vector<double> radius_at;  // the spectral radius at each point
  // The radius at which the dominant mode grows tenfold over the run's t_end / T periods,
  // 10^(T / t_end): a mode inside it cannot show within the run (a real eigenvalue a hair above
  // 1, the frozen linearisation of a slow drift, is not an instability of the run).
  double radius_limit = 1.0;
  // Predicted stable: the spectral radius below radius_limit at every point.
  bool stable() const { return computed && spectral_radius < radius_limit; }
  double margin() const { return 1.0 - spectral_radius; }  // > 0: every mode decays
};

// SampledMargin::radius_limit of a run of `duration_s` seconds at `control_rate_hz`:
// 10^(T / duration), T = 1 / control_rate_hz (a duration below T counts as T).
double margin_radius_limit(double control_rate_hz, double duration_s);

// The margin of the loop (plant, controller, trajectory) under `options` (its sensing, its
// control rate, its t_end). Continuous control has no sampled-data margin (computed = false,
// with the reason). Never throws for a numerical failure at a point (a point where the machine
// cannot be evaluated is skipped and named in `note`); throws Error for bad options.
SampledMargin sampled_margin(const Plant& plant, const Controller& controller,
                             const Trajectory& trajectory, const SimulationOptions& options,
                             const MarginOptions& margin = {});

// The one-period map at the point t (for tests and diagnostics): its matrix, square of size
// SampledMargin::dimension. Throws KinematicsError where the machine cannot be evaluated.
Eigen::MatrixXd one_period_map(const Plant& plant, const Controller& controller,
                               const Trajectory& trajectory, const SimulationOptions& options,
                               double t, const MarginOptions& margin = {});

}  // namespace pkmlab
