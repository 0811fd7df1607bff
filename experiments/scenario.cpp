#include "experiments/scenario.hpp"

namespace pkmlab {

Scenario::Scenario(SimulationConfig cfg)
    : cfg_(std::move(cfg)),
      plant_(make_effects_plant(cfg_.plant, cfg_.machine.machine, cfg_.effects.plant)),
      ideal_(make_ideal_plant(cfg_.plant, cfg_.machine.machine)),
      trajectory_(cfg_.machine.machine->default_trajectory()) {}

Scenario::Scenario(SimulationConfig cfg, std::unique_ptr<Trajectory> trajectory)
    : cfg_(std::move(cfg)),
      plant_(make_effects_plant(cfg_.plant, cfg_.machine.machine, cfg_.effects.plant)),
      ideal_(make_ideal_plant(cfg_.plant, cfg_.machine.machine)),
      trajectory_(std::move(trajectory)) {
  if (!trajectory_) trajectory_ = cfg_.machine.machine->default_trajectory();
}

MachinePtr Scenario::controller_model(double uncertainty_factor) const {
  return machine()->with_masses_scaled(uncertainty_factor);
}

ControllerContext Scenario::context(double uncertainty_factor) const {
  return ControllerContext{controller_model(uncertainty_factor), machine(), trajectory_.get(),
                           cfg_.sim.t_end};
}

std::unique_ptr<Controller> Scenario::controller(const TomlTable& section, double factor) const {
  return make_controller(section, context(factor));
}

std::unique_ptr<Controller> Scenario::controller(const TomlTable& section,
                                                 const ControllerSpec& spec, double factor) const {
  return build_controller(section, spec, context(factor));
}

Scenario::Plants Scenario::plants_for(const MachinePtr& machine,
                                      const effects::PlantEffects& effects) const {
  Plants p;
  p.plant = make_effects_plant(cfg_.plant, machine, effects);
  p.ideal = make_ideal_plant(cfg_.plant, machine);
  return p;
}

SimulationOptions Scenario::options_with(const effects::SampledSensing& sensing) const {
  SimulationOptions o = cfg_.sim;
  o.sensor.sampled = sensing;
  return o;
}

void Scenario::track(ClosedLoopSimulator& sim, const Plants& plants, const Controller& controller,
                     const SimulationOptions& options, TrackingOutcome& out) const {
  run_tracking(sim, *plants.plant, controller, *trajectory_, options, cfg_.forced_lead_s, metrics(),
               out, cfg_.lead_decay, plants.ideal.get());
}

TrackingOutcome Scenario::track(ClosedLoopSimulator& sim, const Controller& controller) const {
  return track(sim, *plant_, controller, cfg_.sim);
}

TrackingOutcome Scenario::track(ClosedLoopSimulator& sim, const Plant& plant,
                                const Controller& controller,
                                const SimulationOptions& options) const {
  // The margin's operating point from the ideal loop of the scenario's machine (another plant's
  // machine is not known here: its margin is about the desired motion).
  return run_tracking(sim, plant, controller, *trajectory_, options, cfg_.forced_lead_s, metrics(),
                      cfg_.lead_decay, &plant == plant_.get() ? ideal_.get() : nullptr);
}

}  // namespace pkmlab
