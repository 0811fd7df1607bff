#include "experiments/config/simulation.hpp"

#include <fmt/core.h>

#include <cmath>
#include <utility>

#include "experiments/config/limits.hpp"
#include "solvers/simbody/simbody_plant.hpp"

namespace pkmlab {

// Every default is the structs' own (SimulationConfig, SimulationOptions, SensorOptions,
// FkOptions, VerdictOptions initialisers): the reader names none.
SimulationConfig read_simulation_config(const TomlTable& root) {
  SimulationConfig cfg;
  cfg.machine = read_machine_config(root);
  const TomlTable s = root.sub("simulation");
  SimulationOptions& o = cfg.sim;
  using namespace limits;
  o.t_end = s.positive("t_end", o.t_end);
  if (o.t_end > kMaxDuration_s)
    throw s.error("t_end", fmt::format("at most {:g} s per run", kMaxDuration_s));
  o.output_rate_hz = s.positive("output_rate_hz", o.output_rate_hz);
  if (o.output_rate_hz > kMaxRate_hz)
    throw s.error("output_rate_hz", fmt::format("at most {:g} Hz", kMaxRate_hz));
  const double samples = std::floor(o.t_end * o.output_rate_hz + 1e-9) + 1;
  if (samples < 2)
    throw s.error("t_end", fmt::format("gives {:g} output sample(s) at {:g} Hz: a run needs at "
                                       "least 2 (t_end >= 1 / output_rate_hz)",
                                       samples, o.output_rate_hz));
  if (samples > kMaxSamples)
    throw s.error("output_rate_hz",
                  fmt::format("{:g} samples over t_end = {:g} s (about {} in memory) exceed the "
                              "limit of {:g} samples",
                              samples, o.t_end, bytes_text(samples * sizeof(Sample)), kMaxSamples));
  o.mode = s.choice("control", {"continuous", "sampled"},
                    o.mode == ControlMode::Continuous ? "continuous" : "sampled") == "continuous"
               ? ControlMode::Continuous
               : ControlMode::Sampled;
  o.control_rate_hz = s.positive("control_rate_hz", o.control_rate_hz);
  if (o.control_rate_hz > kMaxControlRate_hz)
    throw s.error("control_rate_hz", fmt::format("at most {:g} Hz", kMaxControlRate_hz));
  o.sampled_integration =
      s.choice("sampled_integration", {"hold", "restart"},
               o.sampled_integration == SampledIntegration::Hold ? "hold" : "restart") == "hold"
          ? SampledIntegration::Hold
          : SampledIntegration::Restart;
  const std::string method = s.choice("method", {"auto", "adams", "bdf"},
                                      o.auto_method                           ? "auto"
                                      : o.integrator.method == OdeMethod::Bdf ? "bdf"
                                                                              : "adams");
  o.auto_method = method == "auto";
  o.integrator.method = method == "bdf" ? OdeMethod::Bdf : OdeMethod::Adams;
  o.stiff_pole_rad_s = s.number_in("stiff_pole_rad_s", 1.0, 1e9, o.stiff_pole_rad_s);
  o.integrator.rtol = s.number_in("rtol", 1e-14, 1e-2, o.integrator.rtol);
  o.integrator.atol = s.number_in("atol", 1e-16, 1e-2, o.integrator.atol);
  o.integrator.max_steps =
      static_cast<long>(s.integer_in("max_steps", 1, 100000000, o.integrator.max_steps));
  o.integrator.max_step = s.number_in("max_step", 0.0, o.t_end, o.integrator.max_step);
  o.max_steps_per_second =
      s.number_in("max_steps_per_second", 1.0, kMaxStepsPerSecond, o.max_steps_per_second);
  o.joint_limits = s.boolean("joint_limits", o.joint_limits);
  using Interp = SimulationOptions::Interpolation;
  const std::string interp = s.choice("interpolation", {"cvode", "hermite", "quintic"},
                                      o.interpolation == Interp::Cvode     ? "cvode"
                                      : o.interpolation == Interp::Hermite ? "hermite"
                                                                           : "quintic");
  o.interpolation = interp == "cvode"     ? SimulationOptions::Interpolation::Cvode
                    : interp == "hermite" ? SimulationOptions::Interpolation::Hermite
                                          : SimulationOptions::Interpolation::Quintic;
  o.sensor.exact_state =
      s.choice("sensor", {"joints", "exact"}, o.sensor.exact_state ? "exact" : "joints") == "exact";
  o.sensor.fk_start =
      s.choice("fk_start", {"true_position", "last_estimate"},
               o.sensor.fk_start == FkStart::LastEstimate ? "last_estimate" : "true_position") ==
              "last_estimate"
          ? FkStart::LastEstimate
          : FkStart::TruePosition;
  o.sensor.fk.tol = s.number_in("fk_tol", 1e-16, 1e-6, o.sensor.fk.tol);
  o.sensor.fk.max_iter =
      static_cast<int>(s.integer_in("fk_max_iter", 1, 1000, o.sensor.fk.max_iter));
  const std::vector<std::string> plants = plant_names();
  cfg.plant =
      s.choice("plant", std::vector<std::string_view>(plants.begin(), plants.end()), cfg.plant);
  const TomlTable m = root.sub("metrics");
  cfg.forced_lead_s = m.positive("forced_response_lead_s", cfg.forced_lead_s);
  if (cfg.forced_lead_s > kMaxDuration_s)
    throw m.error("forced_response_lead_s", fmt::format("at most {:g} s", kMaxDuration_s));
  cfg.lead_decay = m.number_in("forced_response_decay", 0.0, 0.5, cfg.lead_decay);
  const double updates = (o.t_end + cfg.forced_lead_s) * o.control_rate_hz;
  if (o.mode == ControlMode::Sampled && updates > kMaxControlUpdates)
    throw s.error("control_rate_hz",
                  fmt::format("{:g} control updates over the run and its forced response "
                              "({:g} s) exceed the limit of {:g}",
                              updates, o.t_end + cfg.forced_lead_s, kMaxControlUpdates));
  cfg.settle_fraction = m.number_in("settle_fraction", 1e-6, 0.5, cfg.settle_fraction);
  VerdictOptions& v = cfg.stability;
  v.window_fraction = m.number_in("stability_window_fraction", 0.05, 1.0, v.window_fraction);
  v.event_guard_s = m.number_in("stability_event_guard_s", 0.0, 10.0, v.event_guard_s);
  v.band_low_hz = m.number_in("stability_band_hz", 0.1, 1e5, v.band_low_hz);
  v.threshold_counts = m.number_in("stability_threshold_counts", 0.0, 1e6, v.threshold_counts);
  v.threshold_floor_m = m.number_in("stability_floor_m", 1e-12, 1.0, v.threshold_floor_m);
  v.command_fraction =
      m.number_in("stability_command_percent", 0.01, 1000.0, 100.0 * v.command_fraction) / 100.0;
  set_effects(cfg, read_effects_config(root, cfg.machine, o, cfg.forced_lead_s));
  return cfg;
}

void set_effects(SimulationConfig& cfg, const EffectsConfig& effects) {
  cfg.effects = effects;
  cfg.sim.sensor.sampled = effects.sensing;
}

double read_uncertainty_factor(const TomlTable& root) {
  return root.sub("uncertainty")
      .number_in("factor", kMinUncertaintyFactor, kMaxUncertaintyFactor, 0.8);
}

std::vector<double> read_uncertainty_factors(const TomlTable& t, std::string_view key,
                                             std::optional<std::vector<double>> def) {
  const std::vector<double> v = t.number_set(key, std::move(def));
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(v[i] >= kMinUncertaintyFactor && v[i] <= kMaxUncertaintyFactor))
      throw t.element_error(key, i,
                            fmt::format("an uncertainty factor must lie in [{:g}, {:g}]",
                                        kMinUncertaintyFactor, kMaxUncertaintyFactor));
  return v;
}

double check_uncertainty_factor(double f, const std::string& option) {
  if (!(f >= kMinUncertaintyFactor && f <= kMaxUncertaintyFactor))
    throw Error(fmt::format("{} {}: an uncertainty factor must lie in [{:g}, {:g}]", option, f,
                            kMinUncertaintyFactor, kMaxUncertaintyFactor));
  return f;
}

// ---------------------------------------------------------------------------------------------
// Plants

namespace {

using PlantFactory = std::unique_ptr<Plant> (*)(const MachinePtr&);

// The plants pkmlab knows. A new plant: one class implementing Plant and one line here.
const std::vector<std::pair<std::string, PlantFactory>>& plant_registry() {
  static const std::vector<std::pair<std::string, PlantFactory>> r = {
      {"rigid",
       [](const MachinePtr& m) -> std::unique_ptr<Plant> {
         return std::make_unique<RigidBodyPlant>(m);
       }},
      {"simplified",
       [](const MachinePtr& m) -> std::unique_ptr<Plant> {
         return std::make_unique<SimplifiedPlant>(m);
       }},
      // The machine's Simbody multibody model (solvers/simbody/).
      {"simbody",
       [](const MachinePtr& m) -> std::unique_ptr<Plant> {
         return std::make_unique<SimbodyPlant>(m);
       }},
  };
  return r;
}

std::string quoted_list(const std::vector<std::string>& names, const char* last_sep) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? last_sep : ", ";
    out += "\"" + names[i] + "\"";
  }
  return out;
}

}  // namespace

std::vector<std::string> plant_names() {
  std::vector<std::string> out;
  for (const auto& [name, f] : plant_registry()) out.push_back(name);
  return out;
}

void set_plant(SimulationConfig& cfg, const std::string& plant, const std::string& what) {
  for (const auto& [name, f] : plant_registry())
    if (name == plant) {
      cfg.plant = plant;
      return;
    }
  throw Error(what + " " + plant + ": must be " + quoted_list(plant_names(), " or "));
}

std::unique_ptr<Plant> make_ideal_plant(const std::string& name, const MachinePtr& machine) {
  return make_plant(name == "simplified" ? "simplified" : "rigid", machine);
}

std::unique_ptr<Plant> make_plant(const std::string& name, const MachinePtr& machine) {
  for (const auto& [n, factory] : plant_registry())
    if (n == name) return factory(machine);
  throw Error("unknown plant '" + name + "': must be " + quoted_list(plant_names(), " or "));
}

}  // namespace pkmlab
