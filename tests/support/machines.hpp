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

// One random state of a machine: the pose p, a velocity and the kinematic state at p.
struct MachineState {
  Vec3 p = Vec3::Zero();
  Vec3 xdot = Vec3::Zero();
  std::unique_ptr<KinematicState> s;
};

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

  // A point of the default trajectory at a random time, plus the random offset.
  Vec3 position() {
    std::uniform_real_distribution<double> t(0.0, traj_->duration());
    return traj_->sample(t(rng_)).p + vector(offset_);
  }
  // Direction uniform on the sphere, magnitude uniform in [0, max_speed].
  Vec3 velocity() { return velocity(max_speed_); }
  Vec3 velocity(double max_speed) {
    std::normal_distribution<double> n(0.0, 1.0);
    Vec3 d(n(rng_), n(rng_), n(rng_));
    while (d.norm() < 1e-12) d = Vec3(n(rng_), n(rng_), n(rng_));
    std::uniform_real_distribution<double> u(0.0, max_speed);
    return u(rng_) * d.normalized();
  }
  // Each component uniform in [-scale, scale] (accelerations, errors, forces).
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
  const Machine* machine_;
  std::unique_ptr<Trajectory> traj_;
  std::mt19937_64 rng_;
  double offset_, max_speed_;
};

// A kinematic state of `m` at p (default singularity limits).
inline std::unique_ptr<KinematicState> state_of(const Machine& m, const Vec3& p) {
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

// The rate of a quantity of the kinematic state (J, M_x, ...) along the motion st.p + t st.xdot:
// d/dt of(state at st.p + t st.xdot) at t = 0 by central differences with step h.
template <class T, class Of>
T rate_along(const Machine& m, const MachineState& st, Of&& of, double h) {
  const auto s = m.create_state();
  return central_diff<T>(
      [&](double t) {
        m.kinematics(st.p + t * st.xdot, *s);
        return T(of(*s));
      },
      h);
}

}  // namespace pkmlab::testing
