// The virtual prototype on Simbody 3.7 (issue 6): the 3-PRC machine modelled the way a multibody
// user would, by an engine nobody here wrote, to cross-check the rigid-body model of
// core/rigid_body_model.hpp (MODEL.md section 4) as the paper's ADAMS model checks its own.
//
// The multibody model (ground = the base frame O, y up, gravity -g y_hat):
//   platform  a Translation mobilizer on ground: q = p, u = x_dot (it cannot rotate);
//   limb i    a Slider on ground along the rail d_i0 through A_i (q = d_i), then the leg on a Pin
//             about s_i0 at the slider (q = theta_i, zero at home);
//   C joint   Constraint::PointOnLine: the leg's lower end B_i stays on the line through B'_i
//             along s_i0, fixed in the platform (2 equations per limb; the platform cannot rotate,
//             so no orientation constraint is needed and the loop is not over-constrained).
// 9 mobilities - 6 constraint equations = 3 degrees of freedom. Masses, the legs' centre of mass
// (fraction c from C_i) and their inertia about s_i0 come from the same RigidBodyModel as our
// prototype; each leg is a physical rod (axial inertia m_l r^2 / 2 for a small radius r, so the
// triangle inequality Simbody checks holds). Assembled at home at construction: the sliders are
// locked at d = 0, Simbody's Assembler finds the platform and the legs, and the result is checked.
//
// This header does not include Simbody (core/ and experiments/ stay free of it and of its NDEBUG
// trap; see TOOLCHAIN.md). Every method is safe to call from several threads on one object (a
// mutex serialises them); for parallel speed give each thread its own prototype.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/kinematics.hpp"
#include "core/machine.hpp"
#include "core/rigid_body_model.hpp"
#include "core/types.hpp"

namespace pkmlab {

struct SimbodyModelOptions {
  // The legs' transverse radius (m): axial inertia m_l r^2 / 2, capped at 2 I_l so that the
  // triangle inequality holds for any I_l >= 0. It does not enter the dynamics (legs rotate about
  // s_i0 only).
  double leg_radius = 0.005;
  // Largest position-constraint error (m) and platform offset from home (m) accepted after
  // assembling at home; construction throws Error beyond it.
  double assembly_tolerance = 1e-10;
};

// What Simbody's Assembler found at home (sliders locked at d = 0, started off home).
struct SimbodyAssemblyReport {
  double constraint_error = 0;  // max |position error| of the six point-on-line equations (m)
  double platform_error = 0;    // |p_assembled - (0, h0, 0)| (m)
  double leg_angle_error = 0;   // max_i |theta_i| (rad): zero at home by construction of the pins
  double start_offset = 0;      // |p_start - home| (m) of the assembly's starting guess
};

struct SimbodyInverseDynamics {
  Vec3 f = Vec3::Zero();  // actuator forces (N), the force applied to each slider along d_i0
  // |x_ddot of Simbody's constrained solution - the x_ddot asked| (m/s^2): the slider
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
};

struct SimbodySample {
  double t = 0;
  Vec3 x = Vec3::Zero(), xdot = Vec3::Zero();
  double energy = 0;            // T + V (J)
  double constraint_error = 0;  // max |position constraint error| (m)
};

struct SimbodyRun {
  std::vector<SimbodySample> samples;  // at the requested times
  long steps = 0;                      // integrator steps taken
  long realizations = 0;               // realize() calls made by the integrator
};

// Slider forces as a function of time, for open-loop runs.
using SliderForceSchedule = std::function<Vec3(double t)>;

class SimbodyPrototype {
 public:
  // Builds, realises and assembles the system at home. Throws ParameterError for a bad model or
  // options and Error when the assembly misses the tolerance or Simbody refuses the model.
  SimbodyPrototype(const Geometry& geom, const RigidBodyModel& model,
                   const SimbodyModelOptions& options = {});
  ~SimbodyPrototype();
  SimbodyPrototype(const SimbodyPrototype&) = delete;
  SimbodyPrototype& operator=(const SimbodyPrototype&) = delete;

  const Geometry& geometry() const;
  const RigidBodyModel& model() const;
  const SimbodyAssemblyReport& assembly() const;

  // Every method below sets the Simbody state from the platform state: q = p and u = x_dot for
  // the platform, the sliders' d_i and d_dot_i = J_i x_dot and the legs' angles and rates from
  // the kinematic state `s` at p (closed-form IK of core/kinematics.hpp). Simbody errors are
  // rethrown as pkmlab::Error naming the call and the state.

  // Platform acceleration x_ddot under slider forces f (N), applied as mobility forces on the
  // sliders, from Simbody's constrained forward dynamics (realize(Acceleration)).
  Vec3 forward_dynamics(const KinematicState& s, const Vec3& xdot, const Vec3& f) const;

  // Inverse dynamics by prescribed motion: the sliders' accelerations are prescribed
  // (Motion::Custom at acceleration level, q_ddot = J x_ddot + J_dot x_dot) and the actuator
  // forces are read from Simbody's prescribed-motion forces (whose sign is opposite to the applied
  // force; tests/simbody checks it on one body).
  SimbodyInverseDynamics inverse_dynamics(const KinematicState& s, const Vec3& xdot,
                                          const Vec3& xddot) const;

  // Inverse dynamics by solving for the slider forces: x_ddot is affine in f, so four forward
  // dynamics give x_ddot = A f + b and f = A^-1 (x_ddot - b). No prescribed motion involved.
  Vec3 inverse_dynamics_solved(const KinematicState& s, const Vec3& xdot, const Vec3& xddot) const;

  // Simbody's kinetic and gravitational potential energy at the state.
  SimbodyEnergy energy(const KinematicState& s, const Vec3& xdot) const;

  // Max |position| (m) and |velocity| (m/s) constraint errors of the state set from (s, x_dot).
  struct ConstraintErrors {
    double position = 0, velocity = 0;
  };
  ConstraintErrors constraint_errors(const KinematicState& s, const Vec3& xdot) const;

  // Open-loop forward dynamics on Simbody's own integrator from (x0, x_dot0) with the slider
  // forces f(t), sampled at `times` (increasing, the first >= 0; the run starts at t = 0).
  SimbodyRun integrate(const Vec3& x0, const Vec3& xdot0, const SliderForceSchedule& forces,
                       const std::vector<double>& times,
                       const SimbodyIntegratorOptions& options = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pkmlab
