// The Simbody virtual prototype as a plant (issue 6): the controllers act on a multibody engine
// nobody here wrote, sensed through joint values, as the paper's MATLAB/ADAMS co-simulation did.
// The closed-loop simulator integrates its platform state (x, x_dot) with CVODE; each right-hand
// side sets the Simbody state from (x, x_dot), applies f as mobility forces on the sliders and
// reads the platform's acceleration from Simbody's constrained forward dynamics.
#pragma once

#include <string>

#include "core/plant.hpp"
#include "solvers/simbody/simbody_prototype.hpp"

namespace pkmlab {

class SimbodyPlant final : public Plant {
 public:
  // Builds and assembles the Simbody model of `model` (the true parameters). Throws like
  // SimbodyPrototype's constructor.
  SimbodyPlant(const Geometry& geom, const RigidBodyModel& model,
               const SimbodyModelOptions& options = {})
      : prototype_(geom, model, options) {}
  const Geometry& geometry() const override { return prototype_.geometry(); }
  Vec3 acceleration(const KinematicState& s, const Vec3& xdot, const Vec3& f) const override {
    return prototype_.forward_dynamics(s, xdot, f);
  }
  std::string name() const override { return "simbody"; }
  const SimbodyPrototype& prototype() const { return prototype_; }

 private:
  SimbodyPrototype prototype_;
};

}  // namespace pkmlab
