// A machine's multibody model on Simbody 3.7: the virtual prototype modelled the way a multibody
// user would, by an engine nobody here wrote, to cross-check each machine's rigid-body model
// (core/machines/<name>/) as the paper's ADAMS model checks its own. One implementation per
// machine (solvers/simbody/<name>/), listed in solvers/simbody/registry.cpp.
//
// This header does not include Simbody (core/ and experiments/ stay free of it and of its NDEBUG
// trap; see docs/ARCHITECTURE.md). Every method is safe to call from several threads on one
// object (a mutex serialises them); for parallel speed give each thread its own model.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/machine.hpp"
#include "core/types.hpp"

namespace SimTK {
class State;
}

namespace pkmlab {

struct SimbodyModelOptions {
  // The legs' transverse radius (m): axial inertia m_l r^2 / 2, capped at 2 I_l so that the
  // triangle inequality holds for any I_l >= 0. It does not enter the dynamics (3-PRC legs rotate
  // about s_i0 only).
  double leg_radius = 0.005;
  // Largest position-constraint error (m) and platform offset from home (m) accepted after
  // assembling at home; construction throws Error beyond it.
  double assembly_tolerance = 1e-10;
};

// What Simbody's Assembler found at home (actuated joints locked at home, started off home).
struct SimbodyAssemblyReport {
  double constraint_error = 0;  // max |position error| of the loop-closure constraints (m)
  double platform_error = 0;    // |p_assembled - home| (m; with orientation: also r x the angle)
  double leg_angle_error = 0;   // max_i |theta_i| (rad): zero at home by construction
  double start_offset = 0;      // |p_start - home| (m) of the assembly's starting guess
};

struct SimbodyInverseDynamics {
  JointVector f;  // actuator forces (N or N m), along each actuated joint (nq of them)
  // |x_ddot of Simbody's constrained solution - the x_ddot asked| (m/s^2): the joint
  // accelerations prescribed from q_ddot = J x_ddot + J_dot x_dot must move the platform as asked.
  double platform_acceleration_residual = 0;
};

struct SimbodyEnergy {
  double kinetic = 0;    // J
  double potential = 0;  // J, gravity, zero at y = 0 (as potential_energy() of our prototype)
  double total() const { return kinetic + potential; }
};

// Simbody's own integrator (RungeKuttaMersonIntegrator, error-controlled, projecting onto the
// constraints), for open-loop runs independent of CVODE.
struct SimbodyIntegratorOptions {
  double accuracy = 1e-10;              // Simbody's relative accuracy per step
  double constraint_tolerance = 1e-12;  // position/velocity constraint tolerance of the projection
  // A deterministic work budget: at most this many integrator steps over the whole run (a normal
  // run takes thousands); beyond it the run fails with "too much work" and the time reached.
  long max_steps = 2000000;
};

struct SimbodySample {
  double t = 0;
  TaskPose x;                   // the platform's pose (npose coordinates)
  TaskVector xdot;              // its velocity (nv: the twist for a platform with orientation)
  double energy = 0;            // T + V (J)
  double constraint_error = 0;  // max |position constraint error| (m)
};

struct SimbodyRun {
  std::vector<SimbodySample> samples;  // at the requested times
  long steps = 0;                      // integrator steps taken
  long realizations = 0;               // realize() calls made by the integrator
};

// Joint forces (nq of them) as a function of time, for open-loop runs.
using SliderForceSchedule = std::function<JointVector(double t)>;

class SimbodyModel {
 public:
  virtual ~SimbodyModel() = default;
  SimbodyModel(const SimbodyModel&) = delete;
  SimbodyModel& operator=(const SimbodyModel&) = delete;

  // The machine modelled (its parameters: the true ones).
  virtual const Machine& machine() const = 0;
  virtual const SimbodyAssemblyReport& assembly() const = 0;
  // How the mechanism is modelled on Simbody, in words (the mobilizers, the constraints, what is
  // Simbody's own), for reports and crosscheck.json; empty when the model does not say.
  virtual std::string description() const { return {}; }

  // Every method below sets the Simbody state from the platform state (x, x_dot) and the
  // machine's kinematic state `s` at x (created and filled by machine()). Simbody errors are
  // rethrown as pkmlab::Error naming the call and the state.

  // Platform acceleration x_ddot under joint forces f, applied as mobility forces on the
  // actuated joints, from Simbody's constrained forward dynamics (realize(Acceleration)).
  virtual TaskVector forward_dynamics(const KinematicState& s, const TaskVector& xdot,
                                      const JointVector& f) const = 0;

  // Inverse dynamics by prescribed motion: the actuated joints' accelerations are prescribed
  // (q_ddot = J x_ddot + J_dot x_dot) and the actuator forces are read from Simbody's
  // prescribed-motion forces (whose sign is opposite to the applied force).
  virtual SimbodyInverseDynamics inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                                  const TaskVector& xddot) const = 0;

  // Inverse dynamics by solving for the joint forces: x_ddot is affine in f, so nq + 1 forward
  // dynamics give x_ddot = A f + b and f = A^-1 (x_ddot - b). No prescribed motion involved.
  virtual JointVector inverse_dynamics_solved(const KinematicState& s, const TaskVector& xdot,
                                              const TaskVector& xddot) const = 0;

  // Simbody's kinetic and gravitational potential energy at the state.
  virtual SimbodyEnergy energy(const KinematicState& s, const TaskVector& xdot) const = 0;

  // Max |position| and |velocity| constraint errors of the state set from (s, x_dot).
  struct ConstraintErrors {
    double position = 0, velocity = 0;
  };
  virtual ConstraintErrors constraint_errors(const KinematicState& s,
                                             const TaskVector& xdot) const = 0;

  // Open-loop forward dynamics on Simbody's own integrator from (x0, x_dot0) with the joint
  // forces f(t), sampled at `times` (increasing, the first >= 0; the run starts at t = 0).
  virtual SimbodyRun integrate(const TaskPose& x0, const TaskVector& xdot0,
                               const SliderForceSchedule& forces, const std::vector<double>& times,
                               const SimbodyIntegratorOptions& options = {}) const = 0;

 protected:
  SimbodyModel() = default;
};

// What every machine's Simbody model shares: the platform on a Translation mobiliser (or, for a
// platform with orientation, the machine's own: System::platform_mobilizer()), nq actuated
// one-mobility joints with their actuators, prescribed motions and scheduled forces, the
// forward/inverse-dynamics states, and every method of SimbodyModel on them. A machine's model
// derives from it and supplies a System (solvers/simbody/simbody_machine.hpp): its bodies and
// constraints, its assembly at home and how a kinematic state sets Simbody's coordinates.
class SimbodyMachineModel : public SimbodyModel {
 public:
  struct System;  // solvers/simbody/simbody_machine.hpp (includes Simbody)
  ~SimbodyMachineModel() override;

  const Machine& machine() const override { return *machine_; }
  const SimbodyAssemblyReport& assembly() const override;
  TaskVector forward_dynamics(const KinematicState& s, const TaskVector& xdot,
                              const JointVector& f) const override;
  SimbodyInverseDynamics inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                          const TaskVector& xddot) const override;
  JointVector inverse_dynamics_solved(const KinematicState& s, const TaskVector& xdot,
                                      const TaskVector& xddot) const override;
  SimbodyEnergy energy(const KinematicState& s, const TaskVector& xdot) const override;
  ConstraintErrors constraint_errors(const KinematicState& s,
                                     const TaskVector& xdot) const override;
  SimbodyRun integrate(const TaskPose& x0, const TaskVector& xdot0,
                       const SliderForceSchedule& forces, const std::vector<double>& times,
                       const SimbodyIntegratorOptions& options = {}) const override;

 protected:
  // Builds and assembles `system` (System::build()). Throws as that does.
  SimbodyMachineModel(MachinePtr machine, std::unique_ptr<System> system);
  // integrate(), calling `observe` with Simbody's state at every sample (realised to Dynamics).
  SimbodyRun integrate_observed(const TaskPose& x0, const TaskVector& xdot0,
                                const SliderForceSchedule& forces, const std::vector<double>& times,
                                const SimbodyIntegratorOptions& options,
                                const std::function<void(const SimTK::State&)>& observe) const;
  System& system() const { return *system_; }

 private:
  MachinePtr machine_;
  std::unique_ptr<System> system_;
};

// The Simbody model of `machine` (its type's entry in solvers/simbody/registry.cpp). Throws Error
// for a machine type without one, and like the model's constructor.
std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options = {});
// Whether a machine type has a Simbody model.
bool has_simbody_model(const std::string& type);

}  // namespace pkmlab
