// Plant interface: the machine the controllers act on, in task-space coordinates x (the platform
// centre) with state (x, x_dot). A new plant is one new class implementing Plant and one line in
// the plant registry (experiments/config/registries.cpp).
#pragma once

#include <limits>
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
  virtual void kinematics(const TaskPose& x, KinematicState& s) const {
    machine().kinematics(x, s);
  }
  // Platform acceleration under joint forces f at (s, x_dot).
  virtual TaskVector acceleration(const KinematicState& s, const TaskVector& xdot,
                                  const JointVector& f) const = 0;
  virtual std::string name() const = 0;

  // ---- plants with internal states beyond (x, x_dot): actuator lags, friction bristles,
  // motor-side masses, ... The simulator carries them (state_size() doubles after x, x_dot).
  virtual int state_size() const { return 0; }
  // Their values at the start of a run from (s, x_dot), in equilibrium with the joint forces f0
  // (the true machine's inverse dynamics along the desired motion at the start).
  virtual void initial_state(const KinematicState& s, const TaskVector& xdot, const JointVector& f0,
                             double* z) const {
    (void)s, (void)xdot, (void)f0, (void)z;
  }
  // x_ddot and dz/dt at time t under the commanded joint forces f; the default (no states) is
  // acceleration().
  virtual TaskVector dynamics(double t, const KinematicState& s, const TaskVector& xdot,
                              const JointVector& f, const double* z, double* zdot) const {
    (void)t, (void)z, (void)zdot;
    return acceleration(s, xdot, f);
  }
  // A rate (1/s) the plant's internal states can be as fast as (a stiff actuator lag, a
  // structural mode): the simulator's automatic choice of the integrator counts it; 0 for none.
  virtual double fastest_rate_rad_s() const { return 0.0; }
  // ---- sampled-data loops: states driven only by the held command (an actuator's rate limit,
  // saturation and lag), which the plant solves in closed form within a control period instead
  // of the integrator integrating them (docs/MODEL.md section 7.2). Their range in z, [first,
  // first + count); count 0: none. With such states the force reaching the machine is continuous
  // across a change of command, so the integrator need not restart at a control instant.
  struct HeldRange {
    int first = 0, count = 0;
  };
  virtual HeldRange held_states() const { return {}; }
  // A plant's data for one held command; create_hold() once per run, hold() at each control
  // instant t0 from the states z there, held_at() the held states at t >= t0 into z (only those).
  class Hold {
   public:
    virtual ~Hold() = default;
  };
  virtual std::unique_ptr<Hold> create_hold() const { return nullptr; }
  virtual void hold(double t0, const JointVector& f, const double* z, Hold& h) const {
    (void)t0, (void)f, (void)z, (void)h;
  }
  virtual void held_at(const Hold& h, double t, double* z) const { (void)h, (void)t, (void)z; }
  // The first instant after t at which dynamics() jumps in time (a payload taken on, a force
  // pulse's start and end); infinity for none. The integrator restarts there.
  virtual double next_event(double t) const {
    (void)t;
    return std::numeric_limits<double>::infinity();
  }
  // What the joint encoders read: the joints q = IK(x) and q_dot = J x_dot by default (a plant
  // with a motor-side mass may report the motor side instead).
  virtual void joint_readings(const KinematicState& s, const TaskVector& xdot, const double* z,
                              JointVector& q, JointVector& qdot) const {
    (void)z;
    assign(q, s.q);
    if (s.J.rows() == 3 && s.J.cols() == 3) {  // fixed-size, into qdot's own storage
      qdot.resize(3);
      as_dim<3>(qdot) = as_dim<3>(s.J) * as_dim<3>(xdot);
    } else {
      qdot = mul(s.J, xdot);
    }
  }
  // Whether joint_readings() are the joints' own q = IK(x), q_dot = J x_dot at every state (the
  // default); false for a plant that reads something else (a motor-side encoder).
  virtual bool reads_joints() const { return true; }
};

// The rigid-body virtual prototype of a machine with its (true) parameters.
class RigidBodyPlant final : public Plant {
 public:
  explicit RigidBodyPlant(MachinePtr machine) : machine_(std::move(machine)) {}
  const Machine& machine() const override { return *machine_; }
  TaskVector acceleration(const KinematicState& s, const TaskVector& xdot,
                          const JointVector& f) const override {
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
  TaskVector acceleration(const KinematicState& s, const TaskVector& xdot,
                          const JointVector& f) const override {
    return machine_->simplified_forward_dynamics(s, xdot, f);
  }
  std::string name() const override { return "simplified"; }

 private:
  MachinePtr machine_;
};

}  // namespace pkmlab
