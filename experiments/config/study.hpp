// A Monte-Carlo study file (TOML; pkmlab montecarlo --config FILE): what varies and how, which
// controllers, the trajectory, the number of trials, the seed, and an optional robust design.
// The machine sections, [simulation], [metrics] and [controllers.X] have the schema of
// table2.toml (read_simulation_config, make_controller). Every field is validated and unknown
// keys are refused, with the file, line, field, value and reason.
//
//   [study]     name, trials, seed, controllers = [keys of controllers.X], controller_mass_factor,
//               trajectory = "helix_eq21"
//   [vary.<key>]  a machine parameter that may be drawn (its ParameterSpec: the 3-PRC's m_p,
//               m_s, m_l, leg_com_fraction, leg_inertia):
//     relative (masses, inertias): the error of the true value,
//               distribution = "uniform": center_percent (0) +- half_width_percent
//               distribution = "normal":  mean_percent (0), sigma_percent
//               (an inertia that scales with a mass first scales with its drawn value)
//     absolute (a fraction such as the leg's centre of mass c, in [0, 1]):
//               "uniform": low, high;  "normal": mean, sigma
//   [vary.payload]            unknown payload on the platform, added to the TRUE platform mass:
//               "uniform": low_kg, high_kg;  "normal": mean_kg, sigma_kg;
//               radius_of_gyration_mm (0): a machine whose platform turns (the hexapod) gets
//               the payload's inertia m k^2 about each platform axis, centred on the platform's
//               centre of mass
//   [vary.initial_position]   x(0) - x_d(0), each axis independently:
//               "uniform": half_width_mm;  "normal": sigma_mm
//   [vary.initial_orientation]  a machine with orientation: the initial rotation error
//               R(0) = exp([r]) R_d(0), each component of r (world frame) independently:
//               "uniform": half_width_deg;  "normal": sigma_deg
//   [vary.measurement_noise]  white noise on q: sigma_um, hold_ms (core/joint_noise.hpp)
//   [robust_design]           controller, parameters (numeric keys of its section), lower,
//                             upper, start (default: the section's values, else the box's
//                             centre), scale ("log"), trials, max_evaluations,
//                             max_peak_force_N, algorithm (NLopt's name), initial_step,
//                             xtol_abs, validate
// An absent [vary.X] leaves X at its nominal value. distribution = "fixed" does the same.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/random_streams.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/toml.hpp"
#include "solvers/montecarlo.hpp"

namespace pkmlab {

// One drawable machine parameter (ParameterSpec::draw != None).
struct ParameterDraw {
  std::size_t index = 0;             // into the machine's ParameterSet
  std::optional<Distribution> dist;  // relative: delta (fraction; absent = 0); absolute: the
                                     // value (absent = the nominal value)
};

// What varies from trial to trial. Relative errors are fractions (0.2 = 20 %).
struct Perturbations {
  std::vector<ParameterDraw> parameters;  // every drawable parameter of the machine, spec order
  Distribution payload_kg;                // added to the true platform mass
  double payload_gyration_m = 0.0;        // the payload's radius of gyration about each axis
  Distribution initial_position_m;        // per axis
  Distribution initial_orientation_rad;   // per component of the rotation vector
  double noise_sigma_m = 0.0;             // joint noise standard deviation; 0 = none
  double noise_hold_s = 1e-3;
  EffectDraws effects;  // the [effects.*] values drawn (config/effects.hpp); none by default
};

struct RobustDesignConfig {
  std::string controller;               // a key of study.controllers
  std::vector<std::string> parameters;  // numeric keys of [controllers.<controller>]
  std::vector<double> lower, upper, start;
  bool log_scale = true;     // search over log(parameter)
  std::int64_t trials = 48;  // the common-random-number sample (its own draws)
  int max_evaluations = 40;  // hard budget
  // Constraint: the 95th percentile of the peak actuator force over the sample (N).
  std::optional<double> max_peak_force_N;
  std::string algorithm = "LN_SBPLX";  // NLopt's name (solvers/optimise.hpp); LN_COBYLA with
                                       // the force constraint
  double initial_step = 0.25;          // first step, fraction of the (log) box
  double xtol_abs = 1e-3;              // in the normalised box
  bool validate = true;  // evaluate the optimum (and the configured gains) on the study's trials
};

struct StudyController {
  std::string key, label;
};

struct StudyConfig {
  std::string name;
  std::int64_t trials = 0;
  std::uint64_t seed = 0;
  double controller_mass_factor = 1.0;
  std::vector<StudyController> controllers;
  SimulationConfig sim;
  Perturbations vary;
  std::optional<RobustDesignConfig> robust_design;
};

// Reads and validates everything but the controllers' own sections (the caller builds them with
// make_controller, then calls root.finish()). Throws ConfigError naming the field.
StudyConfig read_study_config(const TomlTable& root);

// The study's own stream purposes (trial_rng): core/random_streams.hpp, with every other.
inline constexpr std::uint64_t kStreamPayload = random_stream("montecarlo.payload"),
                               kStreamInitialPosition =
                                   random_stream("montecarlo.initial_position"),
                               kStreamNoise = random_stream("montecarlo.joint_noise"),
                               kStreamInitialOrientation =
                                   random_stream("montecarlo.initial_orientation");

}  // namespace pkmlab
