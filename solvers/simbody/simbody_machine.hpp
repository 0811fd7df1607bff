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
  // The platform of a machine that only translates: q = p, u = x_dot. A machine whose platform
  // turns leaves it empty and gives its own (platform_mobilizer() and the platform_* methods).
  SimTK::MobilizedBody::Translation platform;
  int nq = 3;  // actuated joints: the first nq of the arrays below (add_bodies() sets it)
  std::array<SimTK::MobilizedBody, kMaxDof> actuated;  // one mobility each (sliders, arm pins)
  std::array<SimTK::Force::MobilityConstantForce, kMaxDof> actuator;
  std::array<SimTK::Motion::Custom, kMaxDof> actuated_motion;  // enabled in `inv` only
  std::array<double, kMaxDof> prescribed_udot{};  // read by the actuated joints' Motion::Custom
  SliderForceSchedule schedule;                   // read by the scheduled forces (open-loop runs)
  SimTK::State fwd;                               // prescribed motions disabled: forward dynamics
  SimTK::State inv;    // prescribed motions enabled: inverse dynamics by prescribed motion
  int qp = 0, up = 0;  // the platform mobilizer's first q and u
  SimbodyAssemblyReport assembly;
  std::mutex mutex;

  // add_bodies(), the shared elements, realisation, assemble_at_home(); Simbody's exceptions
  // become Error ("<label>: building the multibody model failed: ...").
  void build();
  // x_ddot in `fwd` (its state already set) under actuator forces f.
  TaskVector forward_acceleration(const JointVector& f) {
    for (int i = 0; i < nq; ++i) actuator[i].setForce(fwd, f(i));
    system.realize(fwd, SimTK::Stage::Acceleration);
    return platform_acceleration(fwd);
  }
  // Runs `fn`, turning Simbody's exceptions into Error with the call and the state.
  template <class F>
  auto guarded(const char* what, const TaskPose& p, const TaskVector& xdot, F&& fn) const {
    try {
      return fn();
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw Error(label + ": " + what + " at p = " + simbody_common::vec_str(p) +
                  " m, x_dot = " + simbody_common::vec_str(xdot) + " m/s failed: " + e.what());
    }
  }

  // ---- the platform's coordinates; by default those of `platform` (q = p, u = x_dot, so
  // x_ddot = u_dot). A machine whose platform turns overrides all four.
  virtual const SimTK::MobilizedBody& platform_mobilizer() const { return platform; }
  virtual TaskPose platform_pose(const SimTK::State& st) const {
    const SimTK::Vector& q = st.getQ();
    return Vec3(q[qp], q[qp + 1], q[qp + 2]);
  }
  virtual TaskVector platform_velocity(const SimTK::State& st) const {
    const SimTK::Vector& u = st.getU();
    return Vec3(u[up], u[up + 1], u[up + 2]);
  }
  virtual TaskVector platform_acceleration(const SimTK::State& st) const {
    const SimTK::Vector& udot = st.getUDot();
    return Vec3(udot[up], udot[up + 1], udot[up + 2]);
  }

  // ---- the machine's part
  // Gravity, the platform's body on `platform` (or the machine's own platform mobilizer), the
  // machine's bodies and constraints; sets nq and actuated[i], i < nq.
  virtual void add_bodies() = 0;
  // Assembles at home from `fwd` and fills `assembly`; throws Error beyond the tolerance.
  virtual void assemble_at_home() = 0;
  // Every coordinate and speed of `st` from the machine's kinematic state at x and x_dot.
  virtual void set_state(SimTK::State& st, const KinematicState& s,
                         const TaskVector& xdot) const = 0;
};

}  // namespace pkmlab
