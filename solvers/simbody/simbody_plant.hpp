// A machine's Simbody model as a plant: the controllers act on a multibody engine nobody here
// wrote, sensed through joint values, as the paper's MATLAB/ADAMS co-simulation did. The
// closed-loop simulator integrates the platform state (x, x_dot) with CVODE; each right-hand side
// sets the Simbody state from (x, x_dot), applies f as mobility forces on the actuated joints and
// reads the platform's acceleration from Simbody's constrained forward dynamics.
#pragma once

#include <memory>
#include <string>

#include "core/plant.hpp"
#include "solvers/simbody/simbody_model.hpp"

namespace pkmlab {

class SimbodyPlant final : public Plant {
 public:
  // Builds and assembles the Simbody model of `machine` (its true parameters). Throws like
  // make_simbody_model.
  explicit SimbodyPlant(MachinePtr machine, const SimbodyModelOptions& options = {})
      : machine_(std::move(machine)), model_(make_simbody_model(machine_, options)) {}
  const Machine& machine() const override { return *machine_; }
  TaskVector acceleration(const KinematicState& s, const TaskVector& xdot,
                          const JointVector& f) const override {
    return model_->forward_dynamics(s, xdot, f);
  }
  std::string name() const override { return "simbody"; }
  const SimbodyModel& model() const { return *model_; }

 private:
  MachinePtr machine_;
  std::unique_ptr<SimbodyModel> model_;
};

}  // namespace pkmlab
