// An optimised excitation trajectory for identification (docs/MODEL.md section 8.2): a finite
// Fourier series per axis about a centre (core/trajectories/fourier.hpp), its coefficients
// chosen by NLopt to minimise the condition number of the stacked joint-space regressor of the
// prototype's base parameters (Machine::prototype_regressor) over one period, within the
// machine's limits: every coefficient within +-amplitude_m (a box wide enough that it is not
// what binds), and three constraints over the period, the excursion |p_i - c_i| <= amplitude_m,
// the actuated joints inside their ranges and the prototype's peak joint force <= force_limit
// (the actuator's); a motion that leaves the workspace, a passive joint's range or the regular
// region anywhere scores `penalty`.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/machine.hpp"
#include "core/trajectories/fourier.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

struct ExcitationOptions {
  Vec3 centre = Vec3::Zero();
  int harmonics = 3;
  double base_frequency_hz = 0.5;  // the period 1 / f is the identification's duration
  double amplitude_m = 0.03;       // |p_i - c_i| <= amplitude_m, every coefficient within it
  double force_limit = 60.0;       // N or N m, the actuator's peak |f_i| along the motion
  double sample_rate_hz = 100.0;   // samples of the regressor over one period
  bool scaled = false;             // minimise the condition number with unit-norm columns
  double penalty = 1e3;            // log10(cond) of a trajectory that leaves the workspace
  std::vector<OptStage> stages;
  std::uint64_t seed = 0;
};

// The constraints, c_j <= 0 feasible, in this order.
inline const std::vector<std::string>& excitation_constraint_names() {
  static const std::vector<std::string> names = {"peak_force_over_limit_minus_1",
                                                 "excursion_over_amplitude_minus_1",
                                                 "joint_range_use_minus_1"};
  return names;
}

struct ExcitationResult {
  std::unique_ptr<FourierTrajectory> trajectory;
  OptResult opt;               // objective: log10 of the condition number
  double condition = 0;        // of the optimum (raw or scaled, as minimised)
  double start_condition = 0;  // of the start point
  double peak_force = 0;
  std::vector<double> constraints;  // at the optimum, excitation_constraint_names()
  int coefficients_at_bound = 0;    // coefficients within 1e-6 of the box's +-amplitude_m
};

// The objective and constraints at coefficients x (a_11..a_1L, b_11.., then y, then z): log10
// cond, and excitation_constraint_names().
OptValues excitation_values(const Machine& machine, const ExcitationOptions& o,
                            const std::vector<double>& x, double* peak_force = nullptr);
std::unique_ptr<FourierTrajectory> excitation_trajectory(const ExcitationOptions& o,
                                                         const std::vector<double>& x,
                                                         double duration);
// Throws Error when the start point is infeasible and OptimisationError from NLopt.
ExcitationResult optimise_excitation(const Machine& machine, const ExcitationOptions& o);

}  // namespace pkmlab
