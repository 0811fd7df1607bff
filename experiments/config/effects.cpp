#include "experiments/config/effects.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "experiments/config/machine.hpp"
#include "experiments/config/simulation.hpp"

namespace pkmlab {

namespace {

using effects::FrictionLaw;

// The units of a joint kind, for messages.
struct Units {
  const char *force, *rate, *viscous, *stiffness, *damping;
};
constexpr Units kSlide{"N", "m/s", "N s/m", "N/m", "N s/m"};
constexpr Units kTurn{"N m", "rad/s", "N m s/rad", "N m/rad", "N m s/rad"};

bool prismatic(const Machine& m) { return m.joints()[0].unit == "m"; }

// A friction law of one joint kind.
FrictionLaw read_law(const TomlTable& s, const Units& u) {
  FrictionLaw f;
  const std::string model = s.choice("model", {"stribeck", "lugre"}, "stribeck");
  f.model = model == "lugre" ? FrictionLaw::Model::LuGre : FrictionLaw::Model::Stribeck;
  f.viscous = s.number_in("viscous", 0.0, 1e5, 0.0);
  f.coulomb = s.number_in("coulomb", 0.0, 1e4, 0.0);
  f.stiction = s.number_in("static", 0.0, 1e4, f.coulomb);
  if (f.stiction < f.coulomb)
    throw s.error("static",
                  fmt::format("the break-away force ({}) must be at least coulomb = {} {}", u.force,
                              f.coulomb, u.force));
  if (f.stiction > f.coulomb) {
    if (!s.contains("stribeck_velocity"))
      throw s.error("static", fmt::format("a break-away force above coulomb = {} {} needs "
                                          "stribeck_velocity beside it (the Stribeck term's "
                                          "velocity)",
                                          f.coulomb, u.force));
    f.stribeck_velocity = s.number_in("stribeck_velocity", 1e-9, 10.0);
  } else if (s.contains("stribeck_velocity")) {
    throw s.error("stribeck_velocity", "is used only with static > coulomb (a Stribeck term)");
  }
  if (!f.enabled())
    throw s.error("coulomb",
                  "the section switches friction on: give viscous, coulomb or static "
                  "a positive value (or remove the section)");
  const double g_max = f.stiction;
  if (f.model == FrictionLaw::Model::Stribeck) {
    for (const char* k : {"sigma0", "sigma1", "damping_velocity"})
      if (s.contains(k)) throw s.error(k, "is a LuGre parameter (model = \"lugre\")");
    if (!(g_max > 0.0) && s.contains("smoothing_velocity"))
      throw s.error("smoothing_velocity",
                    "smooths the Coulomb and break-away forces: it needs coulomb or static > 0");
    if (g_max > 0.0) {
      f.smoothing_velocity = s.number_in("smoothing_velocity", 1e-12, 1.0);
      if (f.stribeck_velocity > 0.0 && f.smoothing_velocity > 0.1 * f.stribeck_velocity)
        throw s.error("smoothing_velocity",
                      fmt::format("must be well below stribeck_velocity = {} {} (at most a "
                                  "tenth of it) so that the smoothing does not hide the curve",
                                  f.stribeck_velocity, u.rate));
    }
  } else {
    if (s.contains("smoothing_velocity"))
      throw s.error("smoothing_velocity",
                    "the LuGre model needs no smoothing (its bristles handle zero velocity)");
    if (!(g_max > 0.0)) throw s.error("coulomb", "the LuGre model needs coulomb > 0");
    f.sigma0 = s.number_in("sigma0", 1e-3, 1e10);
    f.sigma1 = s.number_in("sigma1", 0.0, 1e8, 0.0);
    f.damping_velocity = s.number_in("damping_velocity", 0.0, 10.0, 0.0);
    if (f.sigma1 > 0.0 && !(f.damping_velocity > 0.0))
      throw s.error("damping_velocity",
                    "a constant sigma1 > 0 is not passive at every velocity: give "
                    "damping_velocity > 0 (sigma1(v) = sigma1 exp(-(v / damping_velocity)^2))");
    const double margin = effects::lugre_passivity_margin(f);
    if (margin > 0.0)
      throw s.error("sigma1",
                    fmt::format("breaks passivity: sigma1 damping_velocity / sqrt(2 e) = {:.6g} "
                                "must be at most 4 coulomb = {:.6g} {} (docs/MODEL.md 7.1)",
                                margin + 4.0 * f.coulomb, 4.0 * f.coulomb, u.force));
  }
  return f;
}

nlohmann::json law_json(const FrictionLaw& f) {
  nlohmann::json j = {{"model", f.lugre() ? "lugre" : "stribeck"},
                      {"viscous", f.viscous},
                      {"coulomb", f.coulomb},
                      {"static", f.stiction},
                      {"stribeck_velocity", f.stribeck_velocity}};
  if (f.lugre()) {
    j["sigma0"] = f.sigma0;
    j["sigma1"] = f.sigma1;
    j["damping_velocity"] = f.damping_velocity;
  } else {
    j["smoothing_velocity"] = f.smoothing_velocity;
  }
  return j;
}

}  // namespace

const char* effect_key(EffectGroup g) {
  switch (g) {
    case EffectGroup::Friction:
      return "friction";
    case EffectGroup::PassiveFriction:
      return "passive_friction";
    case EffectGroup::Actuator:
      return "actuator";
    case EffectGroup::StructuralMode:
      return "structural_mode";
    case EffectGroup::Sensing:
      return "sensing";
    case EffectGroup::Payload:
      return "payload";
    case EffectGroup::ForcePulse:
      return "force_pulse";
  }
  return "";
}

const char* effect_label(EffectGroup g) {
  switch (g) {
    case EffectGroup::Friction:
      return "friction in the actuated joints";
    case EffectGroup::PassiveFriction:
      return "friction in the passive joints";
    case EffectGroup::Actuator:
      return "actuator rate limit, saturation and lag";
    case EffectGroup::StructuralMode:
      return "structural mode (two-mass drive)";
    case EffectGroup::Sensing:
      return "sampled sensing (quantisation, delay, velocity from positions)";
    case EffectGroup::Payload:
      return "payload step";
    case EffectGroup::ForcePulse:
      return "force pulse on the platform";
  }
  return "";
}

bool has_effect(const EffectsConfig& e, EffectGroup g) {
  switch (g) {
    case EffectGroup::Friction:
      return e.plant.actuated.enabled();
    case EffectGroup::PassiveFriction:
      return e.plant.passive_rotation.enabled() || e.plant.passive_slide.enabled();
    case EffectGroup::Actuator:
      return e.plant.actuator.enabled();
    case EffectGroup::StructuralMode:
      return e.plant.mode.enabled();
    case EffectGroup::Sensing:
      return e.sensing.on;
    case EffectGroup::Payload:
      return e.plant.disturbances.payload();
    case EffectGroup::ForcePulse:
      return e.plant.disturbances.pulse();
  }
  return false;
}

EffectsConfig only_effect(const EffectsConfig& e, EffectGroup g) {
  EffectsConfig o;
  switch (g) {
    case EffectGroup::Friction:
      o.plant.actuated = e.plant.actuated;
      break;
    case EffectGroup::PassiveFriction:
      o.plant.passive_rotation = e.plant.passive_rotation;
      o.plant.passive_slide = e.plant.passive_slide;
      break;
    case EffectGroup::Actuator:
      o.plant.actuator = e.plant.actuator;
      break;
    case EffectGroup::StructuralMode:
      o.plant.mode = e.plant.mode;
      break;
    case EffectGroup::Sensing:
      o.sensing = e.sensing;
      break;
    case EffectGroup::Payload:
      o.plant.disturbances.payload_kg = e.plant.disturbances.payload_kg;
      o.plant.disturbances.payload_time_s = e.plant.disturbances.payload_time_s;
      break;
    case EffectGroup::ForcePulse:
      o.plant.disturbances.pulse_force_N = e.plant.disturbances.pulse_force_N;
      o.plant.disturbances.pulse_start_s = e.plant.disturbances.pulse_start_s;
      o.plant.disturbances.pulse_duration_s = e.plant.disturbances.pulse_duration_s;
      break;
  }
  return o;
}

EffectsConfig read_effects_config(const TomlTable& root, const MachineConfig& mc,
                                  const SimulationOptions& sim, double forced_lead_s) {
  EffectsConfig cfg;
  const TomlTable ef = root.sub("effects");
  if (!ef.present()) return cfg;
  const Machine& m = *mc.machine;
  const bool slide_joints = prismatic(m);
  const Units& u = slide_joints ? kSlide : kTurn;
  effects::PlantEffects& p = cfg.plant;

  if (const TomlTable s = ef.sub("friction"); s.present()) p.actuated = read_law(s, u);
  if (const TomlTable pf = ef.sub("passive_friction"); pf.present()) {
    bool has_slides = false;
    for (const PassiveRateInfo& r : m.passive_rates()) has_slides |= r.unit == "m/s";
    if (const TomlTable s = pf.sub("rotation"); s.present())
      p.passive_rotation = read_law(s, kTurn);
    if (const TomlTable s = pf.sub("slide"); s.present()) {
      if (!has_slides)
        throw pf.error("slide", "the '" + m.type() + "' machine has no sliding passive joints");
      p.passive_slide = read_law(s, kSlide);
    }
    if (!p.passive_rotation.enabled() && !p.passive_slide.enabled())
      throw pf.error("rotation", "give [effects.passive_friction.rotation] or .slide");
  }
  if (const TomlTable s = ef.sub("actuator"); s.present()) {
    effects::ActuatorDynamics& a = p.actuator;
    if (s.contains("rate_limit")) {
      a.rate_limit = s.number_in("rate_limit", 1e-6, 1e12);
      a.rate_time_constant_s = s.number_in("rate_time_constant_s", 1e-8, 1e-2, 1e-5);
    } else if (s.contains("rate_time_constant_s")) {
      throw s.error("rate_time_constant_s", "is the rate limiter's: it needs rate_limit");
    }
    if (s.contains("force_limit")) a.force_limit = s.number_in("force_limit", 1e-6, 1e7);
    if (s.contains("bandwidth_hz")) a.bandwidth_hz = s.number_in("bandwidth_hz", 1e-3, 1e6);
    if (!a.enabled())
      throw s.error("force_limit",
                    "give rate_limit, force_limit or bandwidth_hz (or remove the "
                    "section)");
  }
  if (const TomlTable s = ef.sub("structural_mode"); s.present()) {
    effects::StructuralMode& md = p.mode;
    md.frequency_hz = s.number_in("frequency_hz", 1e-3, 1e5);
    md.damping_ratio = s.number_in("damping_ratio", 0.0, 10.0);
    for (const char* gone : {"motor_mass_kg", "motor_inertia_kg_m2"})
      if (s.contains(gone))
        throw s.error(gone,
                      "the motor side is the drive's own inertia, moved out of the rigid body "
                      "(docs/MODEL.md section 7.3): give motor_fraction, the part of it on the "
                      "motor side, instead of an added mass");
    md.motor_fraction = s.number_in("motor_fraction", 1e-6, 1.0);
    const DriveInertia drive = m.drive_inertia();
    if (!(drive.value > 0.0))
      throw s.error("motor_fraction",
                    fmt::format("the '{}' machine declares no drive inertia", m.type()));
    try {
      (void)m.without_drive_inertia(md.motor_fraction);
    } catch (const ParameterError& e) {
      throw s.error("motor_fraction",
                    fmt::format("{:g} of the drive's inertia leaves no valid rigid body: {}",
                                md.motor_fraction, e.what()));
    }
    md.motor_mass = md.motor_fraction * drive.value;
    md.encoder_on_motor = s.choice("encoder", {"joint", "motor"}, "joint") == "motor";
  }
  if (const TomlTable s = ef.sub("sensing"); s.present()) {
    effects::SampledSensing& se = cfg.sensing;
    const char* key = slide_joints ? "counts_per_m" : "counts_per_rad";
    const char* other = slide_joints ? "counts_per_rad" : "counts_per_m";
    if (s.contains(other))
      throw s.error(other, fmt::format("the '{}' machine's joints are {}: use {}", m.type(),
                                       slide_joints ? "prismatic" : "revolute", key));
    if (sim.mode != ControlMode::Sampled)
      throw s.error(s.contains(key) ? key : "delay_periods",
                    "sampled sensing (quantisation, delay, velocity from positions) needs "
                    "sampled-data control: set simulation.control = \"sampled\"");
    if (sim.sensor.exact_state)
      throw s.error(key, "sampled sensing reads the joints: needs simulation.sensor = \"joints\"");
    se.on = true;
    const double counts = s.number_in(key, 0.0, 1e15, 0.0);
    se.resolution = counts > 0.0 ? 1.0 / counts : 0.0;
    se.delay_periods =
        static_cast<int>(s.integer_in("delay_periods", 0, effects::kMaxDelayPeriods, 0));
    const std::string v = s.choice("velocity", {"exact", "difference", "filter"}, "exact");
    se.velocity = v == "exact"        ? effects::SampledSensing::Velocity::Exact
                  : v == "difference" ? effects::SampledSensing::Velocity::Difference
                                      : effects::SampledSensing::Velocity::Filter;
    if (se.velocity == effects::SampledSensing::Velocity::Filter)
      se.filter_hz = s.number_in("filter_hz", 1e-3, 0.5 * sim.control_rate_hz);
    else if (s.contains("filter_hz"))
      throw s.error("filter_hz", "is used only with velocity = \"filter\"");
    se.period_s = 1.0 / sim.control_rate_hz;
  }
  if (const TomlTable s = ef.sub("payload"); s.present()) {
    p.disturbances.payload_kg = s.number_in("mass_kg", 1e-6, 1e3);
    try {
      (void)m.with_payload(p.disturbances.payload_kg);  // the loaded machine must be one
    } catch (const ParameterError& e) {
      throw s.error("mass_kg",
                    fmt::format("the platform with this payload ({} = {} kg) is not a "
                                "valid machine: {}",
                                e.field(), ParameterError::format_value(e.value()), e.what()));
    }
    p.disturbances.payload_time_s = s.number_in("time_s", -1e3, 1e3);
    if (!(p.disturbances.payload_time_s >= -forced_lead_s &&
          p.disturbances.payload_time_s < sim.t_end))
      throw s.error("time_s", fmt::format("outside the simulated interval [{:g}, {:g}) s (the "
                                          "forced response's lead of {:g} s, then t_end): the "
                                          "payload would never be taken on",
                                          -forced_lead_s, sim.t_end, forced_lead_s));
  }
  if (const TomlTable s = ef.sub("force_pulse"); s.present()) {
    // A task-space force: one component per task coordinate (with orientation the wrench, the
    // force in N, then the moment in N m about the world's axes).
    const std::vector<double> F = s.number_list("force_N");
    const std::size_t nv = static_cast<std::size_t>(m.nv());
    if (F.size() != nv)
      throw s.error("force_N", nv == 3 ? std::string("needs three components [fx, fy, fz] (N)")
                                       : fmt::format("needs {} components (the force in N, then "
                                                     "the moment in N m)",
                                                     nv));
    for (double v : F)
      if (!(std::abs(v) <= 1e5)) throw s.error("force_N", "each component within +-1e5 N");
    p.disturbances.pulse_force_N.resize(static_cast<Eigen::Index>(nv));
    for (std::size_t k = 0; k < nv; ++k)
      p.disturbances.pulse_force_N(static_cast<Eigen::Index>(k)) = F[k];
    if (!(p.disturbances.pulse_force_N.norm() > 0.0))
      throw s.error("force_N", "a pulse of zero force: remove the section instead");
    p.disturbances.pulse_start_s = s.number_in("start_s", -1e3, 1e3);
    p.disturbances.pulse_duration_s = s.number_in("duration_s", 1e-9, 1e3);
    const double start = p.disturbances.pulse_start_s;
    const double end = start + p.disturbances.pulse_duration_s;
    if (!(start < sim.t_end && end > -forced_lead_s))
      throw s.error(start >= sim.t_end ? "start_s" : "duration_s",
                    fmt::format("the pulse [{:g}, {:g}] s lies outside the simulated interval "
                                "[{:g}, {:g}) s (the forced response's lead of {:g} s, then "
                                "t_end): it would never act",
                                start, end, -forced_lead_s, sim.t_end, forced_lead_s));
  }
  return cfg;
}

EffectsConfig draw_effects(const EffectsConfig& base, const EffectDraws& dr, std::uint64_t seed,
                           std::int64_t k) {
  EffectsConfig e = base;
  const auto factor = [&](const Distribution& d, std::uint64_t purpose) {
    if (d.kind == Distribution::Kind::Fixed && d.a == 0.0) return 1.0;
    rng::CounterRng r = trial_rng(seed, k, purpose);
    return 1.0 + d.sample(r);
  };
  const auto scale_law = [](FrictionLaw& f, double c) {
    f.viscous *= c;
    f.coulomb *= c;
    f.stiction *= c;
    f.sigma0 *= c;
    f.sigma1 *= c;
  };
  scale_law(e.plant.actuated, factor(dr.friction, kStreamEffectFriction));
  const double cp = factor(dr.passive_friction, kStreamEffectPassiveFriction);
  scale_law(e.plant.passive_rotation, cp);
  scale_law(e.plant.passive_slide, cp);
  e.plant.actuator.bandwidth_hz *= factor(dr.actuator_bandwidth, kStreamEffectBandwidth);
  e.plant.mode.frequency_hz *= factor(dr.mode_frequency, kStreamEffectModeFrequency);
  e.plant.mode.damping_ratio *= factor(dr.mode_damping, kStreamEffectModeDamping);
  e.sensing.resolution *= factor(dr.encoder_resolution, kStreamEffectEncoder);
  if (dr.delay_low >= 0) {
    rng::CounterRng r = trial_rng(seed, k, kStreamEffectDelay);
    const double u = r.uniform();
    const int n = dr.delay_high - dr.delay_low + 1;
    e.sensing.delay_periods =
        dr.delay_low + std::min(n - 1, static_cast<int>(std::floor(u * static_cast<double>(n))));
  }
  return e;
}

std::unique_ptr<Plant> make_effects_plant(const std::string& name, const MachinePtr& machine,
                                          const effects::PlantEffects& e) {
  if (!e.any()) return make_plant(name, machine);
  // One drive model: the mode's motor side is motor_fraction of this machine's drive inertia
  // (a drawn m_s scales both parts), taken out of the rigid body the base plant simulates.
  effects::PlantEffects pe = e;
  MachinePtr body = machine;
  if (pe.mode.enabled() && pe.mode.motor_fraction > 0.0) {
    const DriveInertia drive = machine->drive_inertia();
    pe.mode.motor_mass = pe.mode.motor_fraction * drive.value;
    pe.mode.motor_gravity = pe.mode.motor_mass * drive.gravity;
    body = machine->without_drive_inertia(pe.mode.motor_fraction);
  }
  std::unique_ptr<Plant> loaded;
  if (pe.disturbances.payload())
    loaded = make_plant(name, body->with_payload(pe.disturbances.payload_kg));
  return std::make_unique<effects::EffectsPlant>(make_plant(name, body), std::move(loaded), pe);
}

nlohmann::json effects_json(const EffectsConfig& e, const Machine& m) {
  nlohmann::json j = nlohmann::json::object();
  const effects::PlantEffects& p = e.plant;
  j["joint_unit"] = m.joints()[0].unit;
  if (p.actuated.enabled()) j["friction"] = law_json(p.actuated);
  if (p.passive_rotation.enabled())
    j["passive_friction"]["rotation"] = law_json(p.passive_rotation);
  if (p.passive_slide.enabled()) j["passive_friction"]["slide"] = law_json(p.passive_slide);
  if (p.actuator.enabled())
    j["actuator"] = {{"rate_limit", p.actuator.rate_limit},
                     {"rate_time_constant_s", p.actuator.rate_time_constant_s},
                     {"force_limit", p.actuator.force_limit},
                     {"bandwidth_hz", p.actuator.bandwidth_hz}};
  if (p.mode.enabled()) {
    effects::StructuralMode md = p.mode;  // the motor side of this machine's drive
    if (md.motor_fraction > 0.0) md.motor_mass = md.motor_fraction * m.drive_inertia().value;
    j["structural_mode"] = {{"frequency_hz", md.frequency_hz},
                            {"damping_ratio", md.damping_ratio},
                            {"motor_fraction", md.motor_fraction},
                            {"motor_mass", md.motor_mass},
                            {"stiffness", md.stiffness()},
                            {"damping", md.damping()},
                            {"encoder", md.encoder_on_motor ? "motor" : "joint"}};
  }
  if (e.sensing.on) {
    const char* v = e.sensing.velocity == effects::SampledSensing::Velocity::Exact ? "exact"
                    : e.sensing.velocity == effects::SampledSensing::Velocity::Difference
                        ? "difference"
                        : "filter";
    j["sensing"] = {{"resolution", e.sensing.resolution},
                    {"delay_periods", e.sensing.delay_periods},
                    {"velocity", v},
                    {"filter_hz", e.sensing.filter_hz},
                    {"period_s", e.sensing.period_s}};
  }
  if (p.disturbances.payload())
    j["payload"] = {{"mass_kg", p.disturbances.payload_kg},
                    {"time_s", p.disturbances.payload_time_s}};
  if (p.disturbances.pulse())
    j["force_pulse"] = {{"force_N", std::vector<double>(p.disturbances.pulse_force_N.data(),
                                                        p.disturbances.pulse_force_N.data() +
                                                            p.disturbances.pulse_force_N.size())},
                        {"start_s", p.disturbances.pulse_start_s},
                        {"duration_s", p.disturbances.pulse_duration_s}};
  return j;
}

}  // namespace pkmlab
