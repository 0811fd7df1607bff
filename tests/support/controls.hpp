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

// A desired motion near st, drawn from `states` in this order: x_d = p (+) an offset (nv
// components in [-dp, dp], moved on the task space's group), x_dot_d = x_dot + one in [-dv, dv],
// x_ddot_d in [-da, da] (for three coordinates the draws and sums of the 3-DOF helper).
inline TrajectoryPoint desired_near(const MachineState& st, MachineStates& states, double dp,
                                    double dv, double da) {
  TrajectoryPoint d;
  d.p = states.near(st.p, dp);
  d.v = st.xdot + states.task_vector(dv);
  d.a = states.task_vector(da);
  return d;
}

}  // namespace pkmlab::testing
