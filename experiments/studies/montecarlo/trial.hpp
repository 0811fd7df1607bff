// One Monte-Carlo trial: the machine drawn, and one controller's closed loop on it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/analysis/metrics.hpp"
#include "core/parameters.hpp"
#include "core/types.hpp"
#include "experiments/config/effects.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/sampled_margin.hpp"

namespace pkmlab {

// The machine of one trial, as drawn.
struct TrialDraw {
  std::int64_t trial = 0;
  ParameterSet parameters;        // the true machine's (the platform mass without the payload)
  double payload_kg = 0;          // on the platform (true plant only)
  double payload_gyration_m = 0;  // its radius of gyration (a platform that turns)
  // x(0) - x_d(0) in the task space's coordinates: the position's (m), then, on a machine with
  // orientation, the rotation vector r of R(0) = exp([r]) R_d(0) (rad, world frame).
  TaskVector initial_offset;
  std::uint64_t noise_key = 0;
  EffectsConfig effects;  // the trial's [effects.*] (config/effects.hpp), drawn or as configured
  // The drawn effects' values, in the order of trial_effect_cells (empty without [vary.*] of an
  // effect). The rows carry saturated_s when effects.plant has a force limit.
  std::vector<double> effect_values;
  // 100 (moving mass of the true machine with its payload / of the controllers' model - 1): the
  // error of the total moving mass the controllers' model assumes.
  double moving_mass_error_percent = 0;
};

// One controller's closed loop on one trial's machine.
struct TrialOutcome {
  bool ok = false;
  std::string reason;     // "" when ok; cvode, unreachable, singular, fk_not_converged, error,
                          // invalid_parameters (the drawn machine is not physical), metrics
  std::string failed_in;  // "" when ok; machine, run, forced_response, metrics
  std::string message;    // the failure's full message
  double failure_t = 0;   // s
  std::optional<Table2Metrics> metrics;
  double peak_force_N = 0;
  std::optional<double> saturated_s;  // with a force limit in the plant (TrackingOutcome's)
  StabilityVerdict stability;         // TrackingOutcome's (undetermined for a machine failure)
  bool sampled = false;               // sampled-data control: the margin's columns exist
  SampledMargin margin;               // TrackingOutcome's (not computed for a machine failure)
  SimulationStats run, forced;
};

}  // namespace pkmlab
