// Configuration of closed-loop experiments: the machine, the simulation, the plant and the
// metrics, read from TOML (every key optional; defaults are the paper's experiment), and the
// registry of plants.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/analysis/metrics.hpp"
#include "core/plant.hpp"
#include "core/trajectory.hpp"
#include "experiments/config/effects.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/config/toml.hpp"
#include "solvers/closed_loop.hpp"

namespace pkmlab {

struct SimulationConfig {
  MachineConfig machine;
  SimulationOptions sim;          // [simulation]
  std::string plant = "rigid";    // [simulation] plant = "rigid" | "simplified" | "simbody"
  double forced_lead_s = 10.0;    // [metrics] forced_response_lead_s: T_pre of docs/MODEL.md
  double lead_decay = 0.0;        // [metrics] forced_response_decay: adaptive lead (0: fixed)
  double settle_fraction = 0.02;  // [metrics] settle_fraction
  VerdictOptions stability;       // [metrics] stability_* (docs/MODEL.md section 5.11)
  EffectsConfig effects;          // [effects.*] (config/effects.hpp): all off by default
};

// Sets a configuration's effects, and with them its sensor's sampled sensing (the one place a
// configuration's effects reach the simulation options).
void set_effects(SimulationConfig& cfg, const EffectsConfig& effects);

// Reads the machine sections, [simulation] and [metrics] (does not finish()).
SimulationConfig read_simulation_config(const TomlTable& root);

// An uncertainty factor (the controllers' masses = the true masses x factor) lies in
// [kMinUncertaintyFactor, kMaxUncertaintyFactor] whatever its source: a file, a list, --factor.
inline constexpr double kMinUncertaintyFactor = 0.01, kMaxUncertaintyFactor = 100.0;
// [uncertainty] factor (default 0.8).
double read_uncertainty_factor(const TomlTable& root);
// A list of distinct factors at `key` of `t` (table2's uncertainty_factors, adaptive's factors),
// each in the range, a bad one named by its index; `def` when absent.
std::vector<double> read_uncertainty_factors(const TomlTable& t, std::string_view key,
                                             std::optional<std::vector<double>> def);
// A factor given on the command line as `option` ("--factor"): the same range.
double check_uncertainty_factor(double f, const std::string& option);

// The plants pkmlab knows ("rigid", "simplified", "simbody"), for messages and help.
std::vector<std::string> plant_names();
// Overrides the configuration's plant (e.g. from --plant); refuses an unknown name, naming `what`.
void set_plant(SimulationConfig& cfg, const std::string& plant, const std::string& what);
// The plant `name` of `machine` (its true parameters). Throws Error for an unknown name.
std::unique_ptr<Plant> make_plant(const std::string& name, const MachinePtr& machine);
// The ideal plant whose continuous loop gives the sampled-data margin its operating point
// (solvers/tracking.hpp run_tracking): the simplified model for plant "simplified", else the
// rigid-body prototype (Simbody's is the same machine).
std::unique_ptr<Plant> make_ideal_plant(const std::string& name, const MachinePtr& machine);

}  // namespace pkmlab
