// What the hexapod's tests share: the default machine, poses along H1 and off it, and
// differences on the group (x (+) dx = TaskSpace::step: p + dp, exp(dphi) R).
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

// d f / dx at x on the group: column k = (f(x (+) h e_k) - f(x (+) -h e_k)) / 2h.
template <class F>
Eigen::MatrixXd group_jacobian(const TaskSpace& space, F&& f, const TaskPose& x, double h) {
  Eigen::MatrixXd J;
  for (int k = 0; k < space.nv(); ++k) {
    TaskVector e = TaskVector::Zero(space.nv());
    e(k) = h;
    const Eigen::VectorXd d = (f(space.step(x, e)) - f(space.step(x, -e))) / (2.0 * h);
    if (k == 0) J.resize(d.size(), space.nv());
    J.col(k) = d;
  }
  return J;
}

}  // namespace pkmlab::testing
