// Controller interface: what a controller sees and what it returns. A new controller is one new
// file in core/controllers/ implementing Controller, with a typed parameter struct, plus one line
// in the controller registry (experiments/config/controllers.cpp).
//
// A controller is const once built (its model and gains); what changes while it runs lives in
// its ControllerData (create_data(): per thread, per loop), so that a worker copies data, not
// controllers, and an observer can evaluate it without touching the loop's data.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/machine.hpp"
#include "core/trajectory.hpp"
#include "core/types.hpp"

namespace pkmlab {

// What the controller knows at time t: the measured (sensed) state, the kinematic state at the
// measured position (J, J^-1, ... already computed by the plant's machine), and the desired
// motion.
struct ControlInput {
  double t = 0;
  TaskPose x;                           // measured platform pose (FK of the sensed joints)
  TaskVector xdot;                      // measured platform velocity (J^-1 q_dot)
  const KinematicState* kin = nullptr;  // at x
  TrajectoryPoint desired;              // x_d, x_dot_d, x_ddot_d
  // A controller with states (state_size() > 0): their values, and where to write their rates
  // (nullptr when the caller only wants the forces, e.g. a recording observer).
  const double* z = nullptr;
  double* zdot = nullptr;
};

// Diagnostics a controller may expose for its last evaluation (for tests and plots).
struct ControlDiagnostics {
  TaskVector robust_term;      // RIDC's r; PBRC's dtheta (first nv components); empty: none
  double robust_norm_arg = 0;  // ||mu|| (RIDC) or ||xi|| (PBRC)
  bool saturated = false;      // true: the unit-vector branch; false: the boundary layer
};

// A controller's per-loop data. Controllers with more scratch derive from it.
struct ControllerData {
  virtual ~ControllerData() = default;
  ControlDiagnostics diagnostics;
};

// Where a controller's loop bandwidth is evaluated (the models' maxima along a trajectory).
struct BandwidthContext {
  const Trajectory* trajectory = nullptr;
  double t_end = 2.0;
  int samples = 201;  // points of the trajectory over [0, t_end] for the maxima
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::unique_ptr<ControllerData> create_data() const {
    return std::make_unique<ControllerData>();
  }
  // Actuator (joint) forces f for the input. Must not allocate: it runs inside the ODE RHS.
  virtual JointVector joint_forces(const ControlInput& in, ControllerData& data) const = 0;
  virtual std::string name() const = 0;
  // The effective design parameters (name, value in SI units), for result files; not hot.
  virtual std::vector<std::pair<std::string, double>> parameters() const { return {}; }
  // The unit of each of parameters() by name, as its declaration states it ("" dimensionless;
  // a name without an entry has no single unit).
  virtual std::vector<std::pair<std::string, std::string>> parameter_units() const { return {}; }
  // The fastest pole of the controller's linearised error loop, in Hz (the gain optimisation's
  // bandwidth constraint), and the rule in words; nullopt for a controller without a rule.
  virtual std::optional<double> bandwidth_hz(const BandwidthContext&) const { return std::nullopt; }
  virtual std::string bandwidth_rule() const { return "none"; }
  // The slowest decay rate of the same linearised loop (1/s): how long a start-up transient
  // lasts (the forced response's adaptive lead); nullopt without a rule.
  virtual std::optional<double> slowest_decay_rate(const BandwidthContext&) const {
    return std::nullopt;
  }
  // ---- controllers with states (an adaptive law's estimates): the simulator integrates them
  // (state_size() doubles after the plant's); joint_forces() writes their rates to in.zdot.
  virtual int state_size() const { return 0; }
  virtual void initial_state(double* z) const { (void)z; }
  // Whether the forced response (solvers/tracking.hpp) holds these states at initial_state()
  // throughout its lead, t < the run's start, so that they evolve only from the start on, as in
  // the run (an adaptive law's estimates: theta^ held at theta^(0), adapting from t = 0).
  virtual bool hold_states_in_forced_lead() const { return false; }
  // The controller's own model of the machine.
  const Machine& model() const { return *model_; }
  const MachinePtr& model_ptr() const { return model_; }
  // The model's task space (how poses combine: the errors x_d (-) x), looked up once.
  const TaskSpace& task_space() const { return *space_; }

 protected:
  // Throws Error for a null model.
  Controller(MachinePtr model, const std::string& name);

 private:
  MachinePtr model_;
  const TaskSpace* space_ = nullptr;
};

}  // namespace pkmlab
