// Plant interface: the machine the controllers act on, in task-space coordinates x (the platform
// centre) with state (x, x_dot). A new plant is one new class implementing Plant.
#pragma once

#include <string>

#include "core/kinematics.hpp"
#include "core/machine.hpp"
#include "core/rigid_body_model.hpp"
#include "core/simplified_model.hpp"

namespace pkmlab {

class Plant {
 public:
  virtual ~Plant() = default;
  virtual const Geometry& geometry() const = 0;
  // Kinematic state at the true position x (IK, J, ...). Throws KinematicsError.
  virtual void kinematics(const Vec3& x, KinematicState& s) const {
    compute_kinematics(geometry(), x, s);
  }
  // Platform acceleration under joint forces f at (s, x_dot).
  virtual Vec3 acceleration(const KinematicState& s, const Vec3& xdot, const Vec3& f) const = 0;
  virtual std::string name() const = 0;
};

// The rigid-body virtual prototype (MODEL.md section 4) with the true parameters.
class RigidBodyPlant final : public Plant {
 public:
  RigidBodyPlant(const Geometry& geom, const RigidBodyModel& model) : geom_(geom), model_(model) {
    model_.validate();
  }
  const Geometry& geometry() const override { return geom_; }
  Vec3 acceleration(const KinematicState& s, const Vec3& xdot, const Vec3& f) const override {
    return rigid_forward_dynamics(geom_, model_, s, xdot, f);
  }
  std::string name() const override { return "rigid"; }
  const RigidBodyModel& model() const { return model_; }

 private:
  Geometry geom_;
  RigidBodyModel model_;
};

// The simplified model used as a plant (for perfect-model checks and model-error studies).
class SimplifiedPlant final : public Plant {
 public:
  SimplifiedPlant(const Geometry& geom, const SimplifiedModel& model) : geom_(geom), model_(model) {
    model_.validate();
  }
  const Geometry& geometry() const override { return geom_; }
  Vec3 acceleration(const KinematicState& s, const Vec3& xdot, const Vec3& f) const override {
    return simplified_forward_dynamics(geom_, model_, s, xdot, f);
  }
  std::string name() const override { return "simplified"; }
  const SimplifiedModel& model() const { return model_; }

 private:
  Geometry geom_;
  SimplifiedModel model_;
};

}  // namespace pkmlab
