// What the hexapod's tests share: the default machine and poses along H1 and off it (the
// differences on the group are tests/support/numdiff.hpp's).
#pragma once

#include <algorithm>
#include <functional>
#include <memory>
#include <vector>

#include "core/machines/hexapod/hexapod_machine.hpp"
#include "core/trajectory.hpp"

namespace pkmlab::testing {

inline MachinePtr default_hexapod() { return hexapod::make(ParameterSet(hexapod::parameter_specs())); }
inline const hexapod::HexapodMachine& as_hexapod(const MachinePtr& m) {
  return dynamic_cast<const hexapod::HexapodMachine&>(*m);
}

inline double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

// Points of H1 (pose, twist, its rate) at a few instants, and the same poses displaced.
inline std::vector<TrajectoryPoint> hexapod_points(const Machine& m) {
  const auto traj = m.default_trajectory();
  std::vector<TrajectoryPoint> out;
  for (double t : {0.0, 0.13, 0.41, 0.77, 1.26, 1.9}) out.push_back(traj->sample(t));
  TaskVector off(6);
  off << 0.004, -0.003, 0.002, 0.03, -0.02, 0.05;
  TrajectoryPoint d = out[2];
  d.p = m.task_space().step(d.p, off);
  out.push_back(d);
  return out;
}

}  // namespace pkmlab::testing
