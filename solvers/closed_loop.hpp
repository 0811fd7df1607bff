// The closed-loop simulator: plant + sensor + controller integrated by CVODE. It knows none of
// them by name (Plant, Controller and Trajectory are interfaces; the sensor is the joint path).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/control.hpp"
#include "core/plant.hpp"
#include "core/sensor.hpp"
#include "core/trajectory.hpp"
#include "solvers/cvode_integrator.hpp"

namespace pkmlab {

enum class ControlMode {
  Continuous,  // the controller is evaluated inside the right-hand side
  Sampled,     // sampled-data control with zero-order hold at control_rate_hz
};

// How a sampled-data loop is integrated between control instants (docs/MODEL.md section 7.7):
//  - Hold (the default): the plant solves the states driven only by the held command (the
//    actuator chain) in closed form (Plant::held_states), so the force reaching the machine is
//    continuous across a control instant and CVODE continues through it, restarting only at the
//    plant's events (Plant::next_event). With method "auto" such a loop takes Adams: what is
//    left in the integrator (the structural mode, friction) costs fewer right-hand sides without
//    BDF's Newton iteration and difference-quotient Jacobian (docs/SPEED.md). A plant with no
//    held states is integrated as with Restart.
//  - Restart: every state integrated, CVODE restarted at every control instant (the method of
//    pkmlab 0.1 to issue 21; for comparison).
enum class SampledIntegration { Hold, Restart };

struct SimulationOptions {
  double t_start = 0.0;  // the loop starts here on the desired state (< 0: forced response)
  double t_end = 2.0;
  double output_rate_hz = 1000.0;  // samples written on t = k / rate within [max(t_start,0), t_end]
  ControlMode mode = ControlMode::Continuous;
  double control_rate_hz = 1000.0;                                    // Sampled mode only
  SampledIntegration sampled_integration = SampledIntegration::Hold;  // Sampled mode only
  IntegratorOptions integrator{OdeMethod::Adams, 1e-8, 1e-10, 100000, 0.0, 0.0, 0, true};
  // Choose the method per loop (integrator.method is then ignored): BDF (Newton with a dense
  // Jacobian) when the loop's fastest pole (Controller::bandwidth_hz, Plant::fastest_rate_rad_s)
  // exceeds stiff_pole_rad_s, Adams otherwise. A stiff loop such as the paper's PBRC (Lambda = 200
  // 1/s) takes several times fewer steps with BDF.
  bool auto_method = true;
  double stiff_pole_rad_s = 100.0;
  SensorOptions sensor{};
  // x(t_start) = x_d(t_start) (+) offset, x_dot(t_start) = x_dot_d(t_start) + velocity offset:
  // nv values each, or none (empty: zero).
  TaskVector initial_position_offset;
  TaskVector initial_velocity_offset;
  // Record the actuator forces at the output times: an observer evaluates the sensing and the
  // controller at each output on its own data (its own FK warm start), so recording never
  // changes the loop. Off: Sample::f is left zero, and only the errors are recorded
  // (metric-only studies).
  bool record_forces = true;
  // Work budget: at most this many CVODE steps per simulated second (a normal run of Eq. 21
  // takes 100-500). A loop so stiff that it exceeds it fails as "cvode" (too much work) instead
  // of running for minutes.
  double max_steps_per_second = 20000.0;
  // Size limits, checked before anything is allocated or run: output samples kept in memory, and
  // the sampled-data control updates of one run.
  double max_samples = 1e6;
  double max_control_updates = 2e6;
  // Check every joint's range at the true state (Machine::check_joint_limits): leaving it ends
  // the run as a failure "joint_limit" naming the joint and the excess.
  bool joint_limits = true;
  // How outputs are read between CVODE's steps (continuous mode): CVODE's own interpolant
  // (CVodeGetDky at every output, the integrator's order), or a Hermite polynomial on each step
  // from the state and its derivatives at the step's ends, read once per step: cubic (y, y';
  // 4th order) or quintic (y, y', y''; 6th order). The tests bound the differences.
  enum class Interpolation { Cvode, Hermite, Quintic };
  Interpolation interpolation = Interpolation::Quintic;
  // Keep the plant's and the controller's internal states at every output (SimulationResult::
  // states), e.g. an adaptive law's estimates for a figure.
  bool record_states = false;
};

// The loop's state: (x, x_dot), then the plant's internal states, then the controller's; at
// most kMaxLoopStates (fixed capacity: the right-hand side never allocates).
inline constexpr int kMaxLoopStates = 64;
using LoopState = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxLoopStates, 1>;
// (x, x_dot): the machine's pose coordinates, then its velocity.
using MechanicalState =
    Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxPoseCoords + kMaxDof, 1>;

struct Sample {
  // Provided, so that a sample made in place (res.samples.emplace_back()) is not first
  // zero-filled as a value-initialised aggregate would be: every field is written after.
  Sample() noexcept {}
  double t = 0;
  TaskPose xd, x;      // desired and true pose
  TaskVector e, edot;  // e = x_d (-) x and e_dot from the true state
  JointVector f;       // the actuator forces
};

struct SimulationStats {
  long steps = 0, rhs_evals = 0, error_test_fails = 0, nonlin_conv_fails = 0;
  long fk_iterations = 0, fk_calls = 0, control_updates = 0, reinits = 0;
  double wall_time_s = 0;
};

struct SimulationResult {
  bool ok = true;
  // On failure: the kind ("cvode", "unreachable", "singular", "fk_not_converged",
  // "joint_limit", "error"),
  // the message (with the time and the state), and where.
  std::string failure_kind, failure_message;
  double failure_t = 0;
  MechanicalState failure_state;  // (x, x_dot) at the failure
  std::vector<Sample> samples;    // up to the failure, if any
  // With SimulationOptions::record_states: the internal states (plant's, then controller's)
  // at each sample, states_per_sample values a sample, sample after sample.
  int states_per_sample = 0;
  std::vector<double> states;
  SimulationStats stats;
};

// One simulator per thread: it owns its CVODE integrator and reinitialises it between runs.
class ClosedLoopSimulator {
 public:
  ClosedLoopSimulator();
  ~ClosedLoopSimulator();
  ClosedLoopSimulator(const ClosedLoopSimulator&) = delete;
  ClosedLoopSimulator& operator=(const ClosedLoopSimulator&) = delete;

  // Never throws for a numerical failure of the run: it is returned in the result.
  // The plant's machine and the controller's model must be of one type.
  SimulationResult run(const Plant& plant, const Controller& controller,
                       const Trajectory& trajectory, const SimulationOptions& options);
  // The same into `out`, reusing its sample buffer (no allocation when runs repeat).
  void run(const Plant& plant, const Controller& controller, const Trajectory& trajectory,
           const SimulationOptions& options, SimulationResult& out);

 private:
  struct Loop;
  static void rhs(void* ctx, double t, const double* y, double* ydot);
  // The desired motion on the output grid of the last run (k0..k1 at rate_hz of the trajectory
  // instance_id), kept for the next run on the same grid: a run's forced response, the trials
  // of a study and an optimisation's evaluations sample it once.
  struct DesiredOnGrid {
    std::uint64_t trajectory_id = 0;
    long k0 = 0, k1 = -1;
    double rate_hz = 0;
    std::vector<TrajectoryPoint> points;
  };
  const DesiredOnGrid& desired_on_grid(const Trajectory& trajectory, long k0, long k1,
                                       double rate_hz);
  std::unique_ptr<CvodeIntegrator> integrator_;
  IntegratorOptions integrator_options_{};
  int integrator_size_ = 0;
  DesiredOnGrid desired_;
};

}  // namespace pkmlab
