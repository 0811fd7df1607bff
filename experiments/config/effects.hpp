// The [effects.*] sections of a configuration (docs/MODEL.md section 7): what the paper left out
// (friction, actuator dynamics and limits, a structural mode, sampled-data sensing, payload steps
// and force pulses), each off unless its section is present, every key validated with its range
// and unit (the joint's: N and m/s for the 3-PRC's prismatic joints, N m and rad/s for the
// Delta's revolute ones):
//
//   [effects.friction]              the actuated joints
//     model = "stribeck" | "lugre"  viscous, coulomb, static (>= coulomb), stribeck_velocity;
//                                   stribeck: smoothing_velocity (<= stribeck_velocity / 10);
//                                   lugre: sigma0, sigma1, damping_velocity (passive: checked)
//   [effects.passive_friction.rotation], [effects.passive_friction.slide]
//                                   the passive joints' turning and sliding rates, the same keys
//   [effects.actuator]              rate_limit, rate_time_constant_s, force_limit, bandwidth_hz
//   [effects.structural_mode]       frequency_hz, damping_ratio, motor_fraction (the part of the
//                                   machine's drive inertia on the motor side, moved out of the
//                                   rigid body), encoder = "joint" | "motor"
//   [effects.sensing]               counts_per_m (prismatic) or counts_per_rad (revolute),
//                                   delay_periods, velocity = "exact" | "difference" | "filter",
//                                   filter_hz (sampled-data control only)
//   [effects.payload]               mass_kg, time_s
//   [effects.force_pulse]           force_N = [fx, fy, fz], start_s, duration_s
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/effects/plant_effects.hpp"
#include "core/effects/sensing.hpp"
#include "core/plant.hpp"
#include "core/random_streams.hpp"
#include "experiments/config/toml.hpp"
#include "solvers/montecarlo.hpp"

namespace pkmlab {

struct MachineConfig;
struct SimulationOptions;

struct EffectsConfig {
  effects::PlantEffects plant;
  effects::SampledSensing sensing;
  bool any() const { return plant.any() || sensing.on; }
};

// The effects one at a time (the per-effect figures), in the order of docs/MODEL.md section 7.
enum class EffectGroup {
  Friction,
  PassiveFriction,
  Actuator,
  StructuralMode,
  Sensing,
  Payload,
  ForcePulse
};
inline constexpr EffectGroup kEffectGroups[] = {
    EffectGroup::Friction,       EffectGroup::PassiveFriction, EffectGroup::Actuator,
    EffectGroup::StructuralMode, EffectGroup::Sensing,         EffectGroup::Payload,
    EffectGroup::ForcePulse};
const char* effect_key(EffectGroup g);    // "friction", "passive_friction", ...
const char* effect_label(EffectGroup g);  // "friction in the actuated joints", ...
bool has_effect(const EffectsConfig& e, EffectGroup g);
// `e` with every effect but `g` off.
EffectsConfig only_effect(const EffectsConfig& e, EffectGroup g);

// Reads [effects.*] for the machine and the simulation options (the control mode, its rate and
// the sensor, which sensing needs). The payload's time and the force pulse must fall within the
// simulated interval [-forced_lead_s, t_end) (the forced response's lead included): an event
// outside it would change nothing and be reported as an effect. Throws ConfigError naming the
// field.
EffectsConfig read_effects_config(const TomlTable& root, const MachineConfig& machine,
                                  const SimulationOptions& sim, double forced_lead_s);

// The plant `name` of `machine`, decorated with the plant-side effects when any is on (else the
// plain plant, unchanged). With a structural mode of motor_fraction > 0, the base plant is of
// machine->without_drive_inertia(motor_fraction) and the mode's motor side is that part of
// machine->drive_inertia(): one drive, its inertia counted once (docs/MODEL.md section 7.3).
std::unique_ptr<Plant> make_effects_plant(const std::string& name, const MachinePtr& machine,
                                          const effects::PlantEffects& e);

// Monte Carlo ([vary.*] of a study, config/study.cpp): the effects' values drawn per trial, each
// from its own stream (kStreamEffect*, numbered apart from the machines' and the study's).
//   [vary.friction]            every friction force of the actuated joints x (1 + delta)
//   [vary.passive_friction]    the same for the passive joints
//   [vary.actuator_bandwidth]  the force loop's bandwidth x (1 + delta)
//   [vary.mode_frequency], [vary.mode_damping]   the structural mode's f and zeta x (1 + delta)
//   [vary.encoder_resolution]  the encoders' resolution (m or rad per count) x (1 + delta)
//   (relative: "uniform" center_percent, half_width_percent or "normal" mean_percent,
//   sigma_percent, as the masses)
//   [vary.delay_periods]       "uniform" low, high: whole periods, each equally likely
struct EffectDraws {
  Distribution friction = Distribution::fixed(0.0), passive_friction = Distribution::fixed(0.0),
               actuator_bandwidth = Distribution::fixed(0.0),
               mode_frequency = Distribution::fixed(0.0), mode_damping = Distribution::fixed(0.0),
               encoder_resolution = Distribution::fixed(0.0);
  int delay_low = -1, delay_high = -1;  // -1: the configured delay
};
inline constexpr std::uint64_t kStreamEffectFriction = random_stream("effects.friction"),
                               kStreamEffectPassiveFriction =
                                   random_stream("effects.passive_friction"),
                               kStreamEffectBandwidth = random_stream("effects.actuator_bandwidth"),
                               kStreamEffectModeFrequency = random_stream("effects.mode_frequency"),
                               kStreamEffectModeDamping = random_stream("effects.mode_damping"),
                               kStreamEffectEncoder = random_stream("effects.encoder_resolution"),
                               kStreamEffectDelay = random_stream("effects.delay_periods");
// Trial k's effects: `base` with the draws applied (a pure function of (seed, k)).
EffectsConfig draw_effects(const EffectsConfig& base, const EffectDraws& draws, std::uint64_t seed,
                           std::int64_t k);

// The effects that are on, with their values (SI units), for result files.
nlohmann::json effects_json(const EffectsConfig& e, const Machine& machine);

}  // namespace pkmlab
