// Plant interface: the machine the controllers act on, in task-space coordinates x (the platform
// centre) with state (x, x_dot). A new plant is one new class implementing Plant and one line in
// the plant registry (experiments/config/registries.cpp).
#pragma once

#include <memory>
#include <string>

#include "core/machine.hpp"

namespace pkmlab {

class Plant {
 public:
  virtual ~Plant() = default;
  // The true machine: its kinematics and parameters.
  virtual const Machine& machine() const = 0;
  // Kinematic state at the true position x (IK, J, ...). Throws KinematicsError.
  virtual void kinematics(const Vec3& x, KinematicState& s) const { machine().kinematics(x, s); }
  // Platform acceleration under joint forces f at (s, x_dot).
  virtual Vec3 acceleration(const KinematicState& s, const Vec3& xdot, const Vec3& f) const = 0;
  virtual std::string name() const = 0;
};

// The rigid-body virtual prototype of a machine with its (true) parameters.
class RigidBodyPlant final : public Plant {
 public:
  explicit RigidBodyPlant(MachinePtr machine) : machine_(std::move(machine)) {}
  const Machine& machine() const override { return *machine_; }
  Vec3 acceleration(const KinematicState& s, const Vec3& xdot, const Vec3& f) const override {
    return machine_->prototype_forward_dynamics(s, xdot, f);
  }
  std::string name() const override { return "rigid"; }

 private:
  MachinePtr machine_;
};

// The simplified model used as a plant (for perfect-model checks and model-error studies).
class SimplifiedPlant final : public Plant {
 public:
  explicit SimplifiedPlant(MachinePtr machine) : machine_(std::move(machine)) {}
  const Machine& machine() const override { return *machine_; }
  Vec3 acceleration(const KinematicState& s, const Vec3& xdot, const Vec3& f) const override {
    return machine_->simplified_forward_dynamics(s, xdot, f);
  }
  std::string name() const override { return "simplified"; }

 private:
  MachinePtr machine_;
};

}  // namespace pkmlab
