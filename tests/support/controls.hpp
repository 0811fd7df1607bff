// A controller's input at a random state of tests/support/machines.hpp: the measured pose,
// velocity and kinematic state from the state, and a desired motion.
#pragma once

#include "core/control.hpp"
#include "core/trajectory.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab::testing {

// The input at st (which must outlive it: in.kin points into st) towards `desired`, at time t,
// without controller states (z, zdot null).
inline ControlInput input_at(const MachineState& st, const TrajectoryPoint& desired,
                             double t = 0.0) {
  ControlInput in;
  in.t = t;
  in.x = st.p;
  in.xdot = st.xdot;
  in.kin = st.s.get();
  in.desired = desired;
  return in;
}

// A desired motion near st, drawn from `states` in this order: x_d = p + an offset (components
// in [-dp, dp]), x_dot_d = x_dot + one in [-dv, dv], x_ddot_d in [-da, da].
inline TrajectoryPoint desired_near(const MachineState& st, MachineStates& states, double dp,
                                    double dv, double da) {
  TrajectoryPoint d;
  d.p = st.p + states.vector(dp);
  d.v = st.xdot + states.vector(dv);
  d.a = states.vector(da);
  return d;
}

}  // namespace pkmlab::testing
