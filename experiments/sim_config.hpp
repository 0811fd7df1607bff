// Configuration of closed-loop experiments: the machine, the simulation, the plant and the
// uncertainty, read from TOML (every key optional; defaults are the paper's experiment).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/control.hpp"
#include "core/plant.hpp"
#include "core/trajectory.hpp"
#include "experiments/config.hpp"
#include "solvers/closed_loop.hpp"

namespace pkmlab {

struct SimulationConfig {
  MachineConfig machine;
  SimulationOptions sim;          // [simulation]
  std::string plant = "rigid";    // [simulation] plant = "rigid" | "simplified" | "simbody"
  double forced_lead_s = 10.0;    // [metrics] forced_response_lead_s: T_pre of MODEL.md
  double settle_fraction = 0.02;  // [metrics] settle_fraction
};

// Reads the machine sections, [simulation] and [metrics] (does not finish()).
SimulationConfig read_simulation_config(const TomlTable& root);

// Overrides the configuration's plant (e.g. from --plant); refuses an unknown name, naming `what`.
void set_plant(SimulationConfig& cfg, const std::string& plant, const std::string& what);

// The plant named by the configuration, with the true parameters.
std::unique_ptr<Plant> make_plant(const SimulationConfig& cfg, const Geometry& geom);

// The controller's own model: the configuration's [model] (w, M_l reading) with the true masses
// scaled by the uncertainty factor.
ControllerModel controller_model(const SimulationConfig& cfg, const Geometry& geom,
                                 double uncertainty_factor);

// What a controller factory may need besides its own section.
struct ControllerContext {
  const Geometry* geom = nullptr;
  ControllerModel model;
  RigidBodyModel true_prototype;  // for bounds computed along the trajectory
  const Trajectory* trajectory = nullptr;
  double t_end = 2.0;
};

// A controller section: `type` picks the controller, the other keys are its parameters.
//   type = "idc" | "ridc" | "pbrc" | "pd_gravity"
// Every key is validated; finish() of the document reports misspelt ones.
std::unique_ptr<Controller> make_controller(const TomlTable& section, const ControllerContext& ctx);

// The names make_controller() accepts, for messages and help.
std::vector<std::string> controller_types();

}  // namespace pkmlab
