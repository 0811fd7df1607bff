// Every machine of the registry (core/machines/registry.hpp) with seeded random test states, for
// the generic tests that run on each machine unchanged (tests/machines/). The states come from
// the machine's own default trajectory, so a new machine gets valid states for free: a point of
// default_trajectory() at a random time in [0, duration], a small random offset, and a random
// velocity.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/machine.hpp"
#include "core/machines/registry.hpp"
#include "core/trajectory.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab::testing {

// The names of machine_types(), in the registry's order.
inline std::vector<std::string> machine_names() {
  std::vector<std::string> out;
  for (const MachineType& t : machine_types()) out.push_back(t.name);
  return out;
}

// For INSTANTIATE_TEST_SUITE_P(..., ValuesIn(machine_names()), MachineParamName()).
struct MachineParamName {
  std::string operator()(const ::testing::TestParamInfo<std::string>& info) const {
    return info.param;
  }
};

// One random state of a machine: the pose p (npose coordinates), a velocity (the twist, nv) and
// the kinematic state at p.
struct MachineState {
  TaskPose p;
  TaskVector xdot;
  std::unique_ptr<KinematicState> s;
};

// The draws are in the machine's own dimensions: offsets and velocities have nv() values (for
// R^3 x SO(3) a twist: m and rad, m/s and rad/s alike), joint vectors nq(). For three
// coordinates they are the very draws, in the same order, of the 3-DOF helpers they replace.
class MachineStates {
 public:
  // offset_m: each component of the offset from the trajectory uniform in [-offset_m, offset_m];
  // max_speed: the velocity's magnitude uniform in [0, max_speed] (m/s), its direction uniform.
  MachineStates(const Machine& machine, unsigned seed, double offset_m = 0.005,
                double max_speed = 0.3)
      : machine_(&machine),
        traj_(machine.default_trajectory()),
        rng_(seed),
        offset_(offset_m),
        max_speed_(max_speed) {}

  // A point of the default trajectory at a random time, moved by the random offset on the task
  // space's group: x (+) dx with dx = task_vector(offset_m).
  // (The offset is drawn first, then the time: the order in which GCC evaluated the 3-DOF
  // helper's `sample(t).p + vector(offset)`, which keeps the 3-DOF machines' states.)
  TaskPose position() {
    const TaskVector offset = task_vector(offset_);
    std::uniform_real_distribution<double> t(0.0, traj_->duration());
    return machine_->task_space().step(traj_->sample(t(rng_)).p, offset);
  }
  // x (+) dx with each component of dx (nv values) uniform in [-scale, scale].
  TaskPose near(const TaskPose& x, double scale) {
    return machine_->task_space().step(x, task_vector(scale));
  }
  // Direction uniform on the unit sphere of the nv coordinates, magnitude uniform in
  // [0, max_speed].
  TaskVector velocity() { return velocity(max_speed_); }
  TaskVector velocity(double max_speed) {
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, max_speed);
    const int nv = machine_->nv();
    if (nv == 3) {
      // (As the 3-DOF helper drew it, in Vec3: the order in which the compiler evaluates the
      // constructor's arguments is the order of the draws, which keeps the 3-DOF machines'
      // states.)
      Vec3 d(n(rng_), n(rng_), n(rng_));
      while (d.norm() < 1e-12) d = Vec3(n(rng_), n(rng_), n(rng_));
      const Vec3 v = u(rng_) * d.normalized();
      return v;
    }
    TaskVector d(nv);
    do {
      for (int i = 0; i < nv; ++i) d(i) = n(rng_);
    } while (d.norm() < 1e-12);
    return u(rng_) * d.normalized();
  }
  // Each of nv (task_vector: accelerations, offsets, task-space forces) or nq (joint_vector:
  // joint forces) components uniform in [-scale, scale], drawn in order.
  TaskVector task_vector(double scale) { return uniform(machine_->nv(), scale); }
  JointVector joint_vector(double scale) { return uniform(machine_->nq(), scale); }
  // Three components uniform in [-scale, scale] (a 3-DOF machine's own tests).
  Vec3 vector(double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    const double a = u(rng_), b = u(rng_), c = u(rng_);
    return Vec3(a, b, c);
  }
  // A state: position(), velocity() and the machine's kinematics at the position.
  MachineState next() {
    MachineState st;
    st.p = position();
    st.xdot = velocity();
    st.s = machine_->create_state();
    machine_->kinematics(st.p, *st.s);
    return st;
  }

  const Trajectory& trajectory() const { return *traj_; }

 private:
  TaskVector uniform(int n, double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    TaskVector v(n);
    for (int i = 0; i < n; ++i) v(i) = u(rng_);
    return v;
  }

  const Machine* machine_;
  std::unique_ptr<Trajectory> traj_;
  std::mt19937_64 rng_;
  double offset_, max_speed_;
};

// A kinematic state of `m` at p (default singularity limits).
inline std::unique_ptr<KinematicState> state_of(const Machine& m, const TaskPose& p) {
  auto s = m.create_state();
  m.kinematics(p, *s);
  return s;
}

// Calls f(st) for n states st = states.next(), in order; or f(st, states), for an f that draws
// more from the same generator after each state (an acceleration, a force).
template <class F>
void for_states(MachineStates states, int n, F&& f) {
  for (int k = 0; k < n; ++k) {
    const MachineState st = states.next();
    if constexpr (std::is_invocable_v<F&, const MachineState&, MachineStates&>) {
      f(st, states);
    } else {
      f(st);
    }
  }
}

// The largest of err(st) (or err(st, states), as in for_states) over n states.
template <class F>
double worst_over_states(MachineStates states, int n, F&& err) {
  double worst = 0;
  for_states(std::move(states), n, [&](const MachineState& st, MachineStates& more) {
    double e = 0;
    if constexpr (std::is_invocable_v<F&, const MachineState&, MachineStates&>) {
      e = err(st, more);
    } else {
      e = err(st);
    }
    worst = std::max(worst, e);
  });
  return worst;
}

// The pose reached from x along the constant twist xdot in time t: x (+) t xdot (for
// R^3 x SO(3) (p + t p_dot, exp(t omega) R), a motion whose world-frame twist is xdot
// throughout, so that x_ddot = 0 along it and q_ddot = J_dot x_dot; for R^n x + t x_dot).
inline TaskPose along(const Machine& m, const TaskPose& x, const TaskVector& xdot, double t) {
  return m.task_space().step(x, t * xdot);
}

// The rate of a quantity of the kinematic state (J, M_x, ...) along the motion
// along(m, st.p, st.xdot, t): d/dt of(state there) at t = 0 by central differences with step h.
template <class T, class Of>
T rate_along(const Machine& m, const MachineState& st, Of&& of, double h) {
  const auto s = m.create_state();
  return central_diff<T>(
      [&](double t) {
        m.kinematics(along(m, st.p, st.xdot, t), *s);
        return T(of(*s));
      },
      h);
}

}  // namespace pkmlab::testing
