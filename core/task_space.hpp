// The spaces a machine's quantities live in (docs/ARCHITECTURE.md, "Task space and joint space"):
// the task space of the platform (its pose x, its velocity x_dot, accelerations, task-space forces
// and errors) and the joint space of the actuators (q, q_dot, joint forces f). Each has a type of
// its own, so that a quantity's space is in its declaration and a machine of other dimensions
// changes these types, not the code that uses them:
//   TaskPose    x        the platform's pose coordinates
//   TaskVector  nv       x_dot, x_ddot, e = x_d (-) x, task-space forces f_x
//   JointVector nq       q, q_dot, f
//   TaskMatrix  nv x nv  M_x, C_x
//   Jacobian    nq x nv  J = dq/dx (J^-1: nv x nq)
// Today every machine is 3-DOF translational (nq = nv = 3, the pose the platform centre): the
// types are Eigen's fixed 3-vectors and 3x3 matrices. kMaxDof bounds what they will hold when a
// machine with orientation comes (fixed capacity: the right-hand side never allocates).
//
// TaskSpace says how poses combine: the difference of two poses (a TaskVector: a controller's
// error e = x_d (-) x) and a pose moved by a TaskVector (an initial offset). A vector space (R^3
// here) is the one implementation today; R^3 x SO(3), with what its callers need (an integrator's
// pose rate, the coordinates' names for files), is the next.
#pragma once

#include "core/types.hpp"

namespace pkmlab {

inline constexpr int kMaxDof = 6;

using TaskPose = Vec3;
using TaskVector = Vec3;
using JointVector = Vec3;
using TaskMatrix = Mat3;
using Jacobian = Mat3;

// The task space of a machine (Machine::task_space()): a vector space (poses add and subtract)
// of dimension 3, the platform centre in m. Its operations are inline and exact: to - from and
// x + dx, the same floating-point operations as the expressions they replace.
class TaskSpace {
 public:
  static constexpr int kDim = 3;  // the dimension of TaskVector
  int nv() const { return kDim; }

  // e = to (-) from: the velocity that takes `from` to `to` in unit time (a controller's error
  // x_d (-) x).
  TaskVector difference(const TaskPose& to, const TaskPose& from) const { return to - from; }
  // x (+) dx: the pose displaced from x by dx (the initial offset from the desired pose).
  TaskPose step(const TaskPose& x, const TaskVector& dx) const { return x + dx; }
};

}  // namespace pkmlab
