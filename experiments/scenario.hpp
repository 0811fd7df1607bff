// The one place that assembles a run from a configuration (after Drake's DiagramBuilder): the
// true machine and its plant, the trajectory, the controllers' model for an uncertainty factor,
// a controller built from its section, the simulation and metrics options, and the tracking run
// (the run, its forced response, the Table-2 metrics). Every command and study builds its loops
// here.
#pragma once

#include <memory>
#include <string>

#include "core/control.hpp"
#include "core/controllers/context.hpp"
#include "core/plant.hpp"
#include "core/trajectory.hpp"
#include "experiments/config/controllers.hpp"
#include "experiments/config/simulation.hpp"
#include "solvers/tracking.hpp"

namespace pkmlab {

class Scenario {
 public:
  // Builds the configured plant of the configured machine and the machine's trajectory.
  explicit Scenario(SimulationConfig cfg);
  // The same with another trajectory (experiments/config/trajectories.hpp: checked against the
  // workspace by whoever made it).
  Scenario(SimulationConfig cfg, std::unique_ptr<Trajectory> trajectory);

  const SimulationConfig& config() const { return cfg_; }
  const MachinePtr& machine() const { return cfg_.machine.machine; }  // the true machine
  const Plant& plant() const { return *plant_; }
  const Trajectory& trajectory() const { return *trajectory_; }
  const SimulationOptions& options() const { return cfg_.sim; }
  MetricsOptions metrics() const { return MetricsOptions{cfg_.settle_fraction, cfg_.stability}; }

  // The controllers' model: the true machine with every mass x `uncertainty_factor` (w and the
  // readings of the configuration).
  MachinePtr controller_model(double uncertainty_factor) const;
  ControllerContext context(double uncertainty_factor) const;
  // A controller from its section (ConfigError at the offending key).
  std::unique_ptr<Controller> controller(const TomlTable& section, double factor) const;
  std::unique_ptr<Controller> controller(const TomlTable& section, const ControllerSpec& spec,
                                         double factor) const;

  // The tracking run of `controller` on the scenario's plant, or on another plant of the same
  // machine type, with the scenario's options or others.
  TrackingOutcome track(ClosedLoopSimulator& sim, const Controller& controller) const;
  TrackingOutcome track(ClosedLoopSimulator& sim, const Plant& plant, const Controller& controller,
                        const SimulationOptions& options) const;

  // Another machine of the scenario's type (a Monte-Carlo trial's true machine) with its own
  // effects: its configured plant, and its ideal plant (the sampled-data margin's operating
  // point). Throws ParameterError where the machine with its effects is not physical.
  struct Plants {
    std::unique_ptr<Plant> plant, ideal;
  };
  Plants plants_for(const MachinePtr& machine, const effects::PlantEffects& effects) const;
  // The scenario's options with a sensing of its own (a trial's drawn encoder): the one place
  // where the sampled sensing of the effects reaches the simulator.
  SimulationOptions options_with(const effects::SampledSensing& sensing) const;
  // The tracking run on such plants, written into `out` (its buffers reused from run to run).
  void track(ClosedLoopSimulator& sim, const Plants& plants, const Controller& controller,
             const SimulationOptions& options, TrackingOutcome& out) const;

 private:
  SimulationConfig cfg_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<Plant> ideal_;  // the margin's operating point (make_ideal_plant)
  std::unique_ptr<Trajectory> trajectory_;
};

}  // namespace pkmlab
