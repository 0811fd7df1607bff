// An optimised excitation trajectory for identification (docs/MODEL.md section 8.2): a finite
// Fourier series per axis about a centre (core/trajectories/fourier.hpp), its coefficients
// chosen by NLopt to minimise the condition number of the stacked joint-space regressor over one
// period, within a box about the centre (|p_i - c_i| <= amplitude_m, every coefficient within
// amplitude_m / (2 L)), inside the workspace and the joint ranges over every t (checked; a
// point outside scores `penalty`), and under the prototype's peak joint force limit (a
// constraint).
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
  double amplitude_m = 0.03;
  double force_limit = 60.0;      // N or N m, the prototype's peak |f_i| along the motion
  double sample_rate_hz = 100.0;  // samples of the regressor over one period
  bool scaled = false;            // minimise the condition number with unit-norm columns
  double penalty = 1e3;           // log10(cond) of a trajectory that leaves the workspace
  std::vector<OptStage> stages;
  std::uint64_t seed = 0;
};

struct ExcitationResult {
  std::unique_ptr<FourierTrajectory> trajectory;
  OptResult opt;               // objective: log10 of the condition number
  double condition = 0;        // of the optimum (raw or scaled, as minimised)
  double start_condition = 0;  // of the start point
  double peak_force = 0;
};

// The objective and constraint at coefficients x (a_11..a_1L, b_11.., then y, then z): log10
// cond, and peak force / limit - 1.
OptValues excitation_values(const Machine& machine, const ExcitationOptions& o,
                            const std::vector<double>& x, double* peak_force = nullptr);
std::unique_ptr<FourierTrajectory> excitation_trajectory(const ExcitationOptions& o,
                                                         const std::vector<double>& x,
                                                         double duration);
// Throws Error when the start point is infeasible and OptimisationError from NLopt.
ExcitationResult optimise_excitation(const Machine& machine, const ExcitationOptions& o);

}  // namespace pkmlab
