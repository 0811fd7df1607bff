// The measurement path (docs/MODEL.md section 5): the controller sees the joints, q = IK(x) and
// q_dot = J x_dot, and recovers x by Newton-Raphson forward kinematics (warm-started from the
// last estimate) and x_dot = J^-1 q_dot, as the paper does on-line. Or, as an option, the exact
// state. The sensor is const; its warm start and counters are per-loop data (SensorData), so
// that an observer can measure with its own data without moving the loop's.
#pragma once

#include <memory>

#include "core/effects/sensing.hpp"
#include "core/errors.hpp"
#include "core/joint_noise.hpp"
#include "core/machine.hpp"

namespace pkmlab {

// Where the joint path's Newton-Raphson FK starts. The FK solution is unique in the assembly
// mode, so the start changes the iterations, not the answer beyond FK's tolerance: from the
// plant's true position (the exact preimage of noise-free readings) one step lands within
// round-off of it; from the last estimate (what an on-line controller has) about three steps
// leave a jitter of up to the tolerance (1e-14 m) that high-order Adams steps feel.
enum class FkStart { TruePosition, LastEstimate };

struct SensorOptions {
  bool exact_state = false;  // true: skip the joint path, hand the true state to the controller
  FkStart fk_start = FkStart::TruePosition;
  FkOptions fk{};
  JointNoise noise{};  // optional white noise on q (joint path only; see core/joint_noise.hpp)
  // Sampled-data sensing: quantisation, delay, velocity from positions (core/effects/sensing.hpp;
  // sampled-data control only). Off by default.
  effects::SampledSensing sampled{};
};

struct SensorData {
  explicit SensorData(const Machine& m) : kin(m.create_state()) {}
  std::unique_ptr<KinematicState> kin;  // at the measured position
  TaskPose guess;                       // FK start: the last estimate (or the true position)
  long fk_iterations = 0, fk_calls = 0;
  effects::SensingHistory history;  // the encoders' past readings (sampled sensing only)
};

class JointSensor {
 public:
  JointSensor(const Machine& machine, const SensorOptions& opt) : machine_(&machine), opt_(opt) {}

  std::unique_ptr<SensorData> create_data() const {
    return std::make_unique<SensorData>(*machine_);
  }
  void reset(SensorData& d, const TaskPose& x0) const {
    d.guess = x0;
    d.fk_iterations = 0;
    d.fk_calls = 0;
    d.history.primed = false;
  }

  // From the plant's true kinematic state and velocity at time t, the measured state (x_m,
  // x_dot_m) and the kinematic state at the measured position (the truth itself for an exact
  // sensor, else d.kin). With noise enabled, q + n(t) is measured instead of q (q_dot = J x_dot
  // stays exact). Throws KinematicsError when FK fails.
  const KinematicState& measure(double t, const KinematicState& truth, const TaskVector& xdot,
                                SensorData& d, TaskPose& x_m, TaskVector& xdot_m) const {
    if (opt_.exact_state) {
      x_m = truth.p;
      xdot_m = xdot;
      return truth;
    }
    if (opt_.fk_start == FkStart::TruePosition) d.guess = truth.p;
    return measure_joints(t, truth.q, mul(truth.J, xdot), d, x_m, xdot_m);
  }

  // The joint path from the encoders' readings q, q_dot at time t (q + noise n(t) when enabled),
  // FK started at d.guess (set it to the true position first for FkStart::TruePosition).
  const KinematicState& measure_joints(double t, const JointVector& q, const JointVector& qdot,
                                       SensorData& d, TaskPose& x_m, TaskVector& xdot_m) const {
    const FkResult r = opt_.noise.enabled()
                           ? machine_->forward_kinematics(
                                 q + opt_.noise.at(t, static_cast<int>(q.size())), d.guess, opt_.fk)
                           : machine_->forward_kinematics(q, d.guess, opt_.fk);
    return from_fk(r, qdot, d, x_m, xdot_m);
  }

  // The sampled path (options().sampled.on; once per sample instant t): the readings q (+ noise
  // n(t)) quantised into the history, the controller given those of delay_periods instants ago
  // with their velocity (exact, by backward difference or filtered), then FK as above.
  const KinematicState& measure_sampled(double t, const JointVector& q, const JointVector& qdot,
                                        SensorData& d, TaskPose& x_m, TaskVector& xdot_m) const {
    JointVector q_m, qdot_m;
    effects::sampled_readings(
        opt_.sampled, d.history,
        opt_.noise.enabled() ? JointVector(q + opt_.noise.at(t, static_cast<int>(q.size()))) : q,
        qdot, q_m, qdot_m);
    return from_fk(machine_->forward_kinematics(q_m, d.guess, opt_.fk), qdot_m, d, x_m, xdot_m);
  }

  const SensorOptions& options() const { return opt_; }
  const Machine& machine() const { return *machine_; }

 private:
  const KinematicState& from_fk(const FkResult& r, const JointVector& qdot, SensorData& d,
                                TaskPose& x_m, TaskVector& xdot_m) const {
    d.fk_iterations += r.iterations;
    ++d.fk_calls;
    assign(d.guess, r.p);
    assign(x_m, r.p);
    machine_->kinematics(x_m, *d.kin, opt_.fk.limits);
    mul_to(xdot_m, d.kin->J_inv, qdot);
    return *d.kin;
  }

  const Machine* machine_;
  SensorOptions opt_;
};

}  // namespace pkmlab
