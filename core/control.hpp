// Controller interface: what a controller sees and what it returns. A new controller is one new
// file implementing Controller plus one line where controllers are listed (experiments/).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/kinematics.hpp"
#include "core/machine.hpp"
#include "core/simplified_model.hpp"
#include "core/trajectory.hpp"
#include "core/types.hpp"

namespace pkmlab {

// What the controller knows at time t: the measured (sensed) state, the kinematic state at the
// measured position (J, J^-1, ... already computed), and the desired motion.
struct ControlInput {
  double t = 0;
  Vec3 x = Vec3::Zero();                // measured platform position (FK of the sensed joints)
  Vec3 xdot = Vec3::Zero();             // measured platform velocity (J^-1 q_dot)
  const KinematicState* kin = nullptr;  // at x
  TrajectoryPoint desired;              // x_d, x_dot_d, x_ddot_d
};

// Diagnostics a controller may expose for the last evaluation (for tests and plots).
struct ControlDiagnostics {
  Vec3 robust_term = Vec3::Zero();  // RIDC's r, PBRC's dtheta
  double robust_norm_arg = 0;       // ||mu|| (RIDC) or ||xi|| (PBRC)
  bool saturated = false;           // true: the unit-vector branch; false: the boundary layer
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Actuator (joint) forces f for the input. Must not allocate: it runs inside the ODE RHS.
  virtual Vec3 joint_forces(const ControlInput& in) = 0;
  virtual std::string name() const = 0;
  virtual ControlDiagnostics diagnostics() const { return {}; }
  // The effective design parameters (name, value in SI units), for result files; not hot.
  virtual std::vector<std::pair<std::string, double>> parameters() const { return {}; }
};

// The controller's own (nominal, perturbed) model: geometry plus a SimplifiedModel.
struct ControllerModel {
  const Geometry* geom = nullptr;
  SimplifiedModel model;  // nominal masses = true masses x uncertainty factor; w = 0.58
};

}  // namespace pkmlab
