// The Simbody side of SimbodyMachineModel (simbody_model.hpp): the multibody system every
// machine's model builds on. A machine's System adds its bodies and constraints (add_bodies(),
// setting `actuated`), assembles at home and maps a kinematic state to Simbody's coordinates;
// the actuators, the prescribed motions, the scheduled forces and the two states are made here.
// Included only by the Simbody models' translation units (compiled without NDEBUG).
#pragma once

#include <array>
#include <exception>
#include <mutex>
#include <string>

#include "core/errors.hpp"
#include "solvers/simbody/simbody_common.hpp"  // Simbody, without NDEBUG
#include "solvers/simbody/simbody_model.hpp"

namespace pkmlab {

struct SimbodyMachineModel::System {
  // Throws ParameterError for bad options. `label` names the model in messages ("Simbody
  // Delta").
  System(std::string label, const SimbodyModelOptions& options);
  virtual ~System() = default;
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  std::string label;
  SimbodyModelOptions options;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Translation platform;    // q = p, u = x_dot
  std::array<SimTK::MobilizedBody, 3> actuated;  // one mobility each (sliders, arm pins)
  std::array<SimTK::Force::MobilityConstantForce, 3> actuator;
  std::array<SimTK::Motion::Custom, 3> actuated_motion;  // enabled in `inv` only
  std::array<double, 3> prescribed_udot{};  // read by the actuated joints' Motion::Custom
  SliderForceSchedule schedule;             // read by the scheduled forces (open-loop runs)
  SimTK::State fwd;                         // prescribed motions disabled: forward dynamics
  SimTK::State inv;  // prescribed motions enabled: inverse dynamics by prescribed motion
  int qp = 0, up = 0;
  SimbodyAssemblyReport assembly;
  std::mutex mutex;

  // add_bodies(), the shared elements, realisation, assemble_at_home(); Simbody's exceptions
  // become Error ("<label>: building the multibody model failed: ...").
  void build();
  Vec3 platform_udot(const SimTK::State& st) const {
    const SimTK::Vector& udot = st.getUDot();
    return Vec3(udot[up], udot[up + 1], udot[up + 2]);
  }
  // x_ddot in `fwd` (its state already set) under actuator forces f.
  Vec3 forward_acceleration(const Vec3& f) {
    for (int i = 0; i < 3; ++i) actuator[i].setForce(fwd, f(i));
    system.realize(fwd, SimTK::Stage::Acceleration);
    return platform_udot(fwd);
  }
  // Runs `fn`, turning Simbody's exceptions into Error with the call and the state.
  template <class F>
  auto guarded(const char* what, const Vec3& p, const Vec3& xdot, F&& fn) const {
    try {
      return fn();
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw Error(label + ": " + what + " at p = " + simbody_common::vec_str(p) +
                  " m, x_dot = " + simbody_common::vec_str(xdot) + " m/s failed: " + e.what());
    }
  }

  // ---- the machine's part
  // Gravity, the platform's body on `platform`, the machine's bodies and constraints; sets
  // actuated[i].
  virtual void add_bodies() = 0;
  // Assembles at home from `fwd` and fills `assembly`; throws Error beyond the tolerance.
  virtual void assemble_at_home() = 0;
  // Every coordinate and speed of `st` from the machine's kinematic state at x and x_dot.
  virtual void set_state(SimTK::State& st, const KinematicState& s, const Vec3& xdot) const = 0;
};

}  // namespace pkmlab
