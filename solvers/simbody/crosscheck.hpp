// The cross-check of the two virtual prototypes of a machine: our rigid-body model (the
// machine's prototype in core/machines/<name>/, projected Newton-Euler in x) against its Simbody
// multibody model (solvers/simbody/<name>/). Pure computation; `pkmlab crosscheck` writes the
// results.
//
//   forces     inverse dynamics along the trajectory (Eq. 21 for the 3-PRC) on both: Simbody by
//   prescribed slider motion and,
//              as a second route, by solving its forward dynamics for f;
//   static     the forces holding the machine at rest at home;
//   forward    open-loop forward dynamics from the same initial state x_d(0), x_dot_d(0) with
//              the same forces f(t) (our prototype's inverse dynamics along Eq. 21, a function of
//              time only): (a) both plants through the same integrator (our CVODE wrapper, same
//              options), which isolates the models; (b) Simbody on its own integrator
//              (Runge-Kutta-Merson with constraint projection) against ours on CVODE;
//   energy     free motion (f = 0) on Simbody's integrator: drift of Simbody's T + V, and
//              Simbody's energy against ours at the same states.
// In the machine's own spaces (TaskPose, TaskVector, JointVector): a pose's difference is the task
// space's (its translation and, for a platform with orientation, its rotation reported apart).
#pragma once

#include <vector>

#include "core/plant.hpp"
#include "core/trajectory.hpp"
#include "core/types.hpp"
#include "solvers/cvode_integrator.hpp"
#include "solvers/simbody/simbody_plant.hpp"

namespace pkmlab {

// Sample times k / rate_hz for k = 0 .. floor(t_end rate_hz).
std::vector<double> sample_times(double t_end, double rate_hz);

struct ForceCrosscheck {
  std::vector<double> t;
  std::vector<JointVector> rigid, simbody, simbody_solved;  // actuator forces (N), nq each
  // max over t and i of |f_simbody,i - f_rigid,i| / |f_rigid,i|
  double max_rel_diff = 0;         // prescribed motion
  double max_rel_diff_solved = 0;  // solved for f
  double max_abs_diff_N = 0;       // prescribed motion, N
  double min_abs_force_N = 0;      // min |f_rigid,i| along the path (the smallest denominator)
  double max_platform_acceleration_residual = 0;  // m/s^2, see SimbodyInverseDynamics
};
ForceCrosscheck crosscheck_forces(const RigidBodyPlant& rigid, const SimbodyPlant& simbody,
                                  const Trajectory& trajectory, double t_end, double rate_hz);

struct StaticCrosscheck {
  JointVector rigid, simbody, simbody_solved;  // N
  double max_rel_diff = 0;
};
StaticCrosscheck crosscheck_static(const RigidBodyPlant& rigid, const SimbodyPlant& simbody);

// A loop state (x, x_dot): the pose's npose coordinates, then the velocity's nv.
using OpenLoopState =
    Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxPoseCoords + kMaxDof, 1>;

// The difference of two loop states a - b of a machine whose task space is `space`: the poses'
// difference (TaskSpace::difference) split into its translation (m) and rotation (rad; 0 without
// orientation), the velocities' into linear (m/s) and angular (rad/s) parts, each a norm. A
// space without orientation has only the translational parts (its every coordinate).
struct LoopDifference {
  double position = 0, rotation = 0, velocity = 0, angular_velocity = 0;
};
LoopDifference loop_difference(const TaskSpace& space, const OpenLoopState& a,
                               const OpenLoopState& b);

// Open-loop forward dynamics of any plant through our CVODE wrapper.
struct OpenLoopRun {
  std::vector<double> t;
  std::vector<OpenLoopState> y;  // (x, x_dot)
  IntegratorStats stats;
};
OpenLoopRun integrate_open_loop(const Plant& plant, const TaskPose& x0, const TaskVector& xdot0,
                                const SliderForceSchedule& forces, const std::vector<double>& times,
                                const IntegratorOptions& options);

struct ForwardCrosscheckOptions {
  double duration_s = 2.0;
  double rate_hz = 1000.0;
  IntegratorOptions cvode{OdeMethod::Adams, 1e-10, 1e-12, 1000000, 0.0, 0.0, 0, true};
  SimbodyIntegratorOptions simbody{1e-10, 1e-12};
};

struct ForwardCrosscheck {
  ForwardCrosscheckOptions options;
  std::vector<double> t;
  std::vector<OpenLoopState> rigid_cvode, simbody_cvode, simbody_own;
  std::vector<double> simbody_constraint_error;  // m, Simbody's own run
  // max over t of |x_a - x_b| (m) and |x_dot_a - x_dot_b| (m/s) (the translational parts:
  // LoopDifference), and of the rotational parts (rad, rad/s; 0 without orientation)
  double same_integrator_position = 0, same_integrator_velocity = 0;  // simbody_cvode - rigid
  double own_integrator_position = 0, own_integrator_velocity = 0;    // simbody_own - rigid
  double same_integrator_rotation = 0, same_integrator_angular_velocity = 0;
  double own_integrator_rotation = 0, own_integrator_angular_velocity = 0;
  double max_constraint_error = 0;  // m
  // max |x_rigid (-) x_d| (m, the translation): how far the open loop wanders
  double max_drift_from_eq21 = 0;
  IntegratorStats rigid_stats, simbody_stats;
  long simbody_own_steps = 0;
};
ForwardCrosscheck crosscheck_forward(const RigidBodyPlant& rigid, const SimbodyPlant& simbody,
                                     const Trajectory& trajectory,
                                     const ForwardCrosscheckOptions& options = {});

struct EnergyCrosscheck {
  double duration_s = 0;
  std::vector<double> t, energy_simbody, energy_ours;  // J, at Simbody's states
  double max_drift_J = 0;                              // max |E(t) - E(0)|, Simbody's own T + V
  double max_kinetic_J = 0;     // largest kinetic energy reached (the scale of the exchange)
  double max_model_diff_J = 0;  // max |E_simbody - E_ours| at the same states
  double max_constraint_error = 0;
};
// Free motion (f = 0) from (x0, x_dot0) on Simbody's own integrator.
EnergyCrosscheck crosscheck_energy(const RigidBodyPlant& rigid, const SimbodyPlant& simbody,
                                   const TaskPose& x0, const TaskVector& xdot0, double duration_s,
                                   double rate_hz, const SimbodyIntegratorOptions& options = {});

}  // namespace pkmlab
