// The measurement path (MODEL.md section 5): the controller sees the joints, q = IK(x) and
// q_dot = J x_dot, and recovers x by Newton-Raphson forward kinematics (warm-started from the
// last estimate) and x_dot = J^-1 q_dot, as the paper does on-line. Or, as an option, the exact
// state.
#pragma once

#include "core/errors.hpp"
#include "core/joint_noise.hpp"
#include "core/kinematics.hpp"

namespace pkmlab {

struct SensorOptions {
  bool exact_state = false;  // true: skip the joint path, hand the true state to the controller
  FkOptions fk{};
  JointNoise noise{};  // optional white noise on q (joint path only; see core/joint_noise.hpp)
};

class JointSensor {
 public:
  JointSensor(const Geometry& geom, const SensorOptions& opt) : geom_(&geom), opt_(opt) {}

  void reset(const Vec3& x0) {
    guess_ = x0;
    fk_iterations_ = 0;
    fk_calls_ = 0;
  }

  // From the plant's true kinematic state and velocity, the measured state and the kinematic
  // state at the measured position. Throws KinematicsError when FK fails.
  void measure(const KinematicState& truth, const Vec3& xdot, Vec3& x_m, Vec3& xdot_m,
               KinematicState& kin_m) {
    if (opt_.exact_state) {
      x_m = truth.p;
      xdot_m = xdot;
      kin_m = truth;
      return;
    }
    if (opt_.noise.enabled())
      throw Error("JointSensor: joint noise depends on the time: call measure(t, ...)");
    measure_joints(truth, truth.q, xdot, x_m, xdot_m, kin_m);
  }

  // The same at time t: with SensorOptions::noise enabled, q + n(t) is measured instead of q
  // (q_dot = J x_dot stays exact).
  void measure(double t, const KinematicState& truth, const Vec3& xdot, Vec3& x_m, Vec3& xdot_m,
               KinematicState& kin_m) {
    if (opt_.exact_state || !opt_.noise.enabled()) {
      measure(truth, xdot, x_m, xdot_m, kin_m);
      return;
    }
    measure_joints(truth, truth.q + opt_.noise.at(t), xdot, x_m, xdot_m, kin_m);
  }

  long fk_iterations() const { return fk_iterations_; }
  long fk_calls() const { return fk_calls_; }
  const SensorOptions& options() const { return opt_; }

 private:
  void measure_joints(const KinematicState& truth, const Vec3& q, const Vec3& xdot, Vec3& x_m,
                      Vec3& xdot_m, KinematicState& kin_m) {
    const Vec3 qdot = truth.J * xdot;
    const FkResult r = forward_kinematics(*geom_, q, guess_, opt_.fk);
    fk_iterations_ += r.iterations;
    ++fk_calls_;
    guess_ = r.p;
    x_m = r.p;
    compute_kinematics(*geom_, x_m, kin_m, opt_.fk.limits);
    xdot_m = kin_m.J_inv * qdot;
  }

  const Geometry* geom_;
  SensorOptions opt_;
  Vec3 guess_ = Vec3::Zero();
  long fk_iterations_ = 0, fk_calls_ = 0;
};

}  // namespace pkmlab
