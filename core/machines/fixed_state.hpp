// Fixed-size views of the interface's types for a machine's own algorithms: a machine of N
// degrees of freedom reads and writes its KinematicState, TaskSpaceDynamics and RigidBodyDynamics
// through Eigen maps of dimension N, so its arithmetic is Eigen's fixed-size arithmetic and
// nothing is copied between a fixed and a generic representation.
#pragma once

#include <type_traits>

#include "core/machine.hpp"

namespace pkmlab {

// A machine's kinematic state whose own algorithms work in fixed-size types: pf, qf, Jf and
// Jf_inv are views of dimension N of the generic part (KinematicState's p, q, J, J_inv), so the
// machine writes the interface's state directly, in Eigen's fixed-size products and closed-form
// inverses.
template <int N>
class FixedKinematicState : public KinematicState {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  Eigen::Map<Vector> pf;  // the pose (p)
  Eigen::Map<Vector> qf;  // the joints (q)
  Eigen::Map<Matrix> Jf;  // J
  Eigen::Map<Matrix> Jf_inv;

 protected:
  FixedKinematicState() : pf(p.data()), qf(q.data()), Jf(J.data()), Jf_inv(J_inv.data()) {
    resize(N, N, N);
  }
  // A copy's views are of its own storage.
  FixedKinematicState(const FixedKinematicState& o)
      : KinematicState(o), pf(p.data()), qf(q.data()), Jf(J.data()), Jf_inv(J_inv.data()) {}
  FixedKinematicState& operator=(const FixedKinematicState& o) {
    KinematicState::operator=(o);
    return *this;
  }
};

// The dynamics' matrices as fixed-size views of the interface's (TaskSpaceDynamics,
// RigidBodyDynamics), sized N by the constructor: a machine's model computes them in place.
template <int N>
struct FixedTaskSpaceDynamics {
  explicit FixedTaskSpaceDynamics(TaskSpaceDynamics& d)
      : M((d.M.resize(N, N), d.M.data())),
        C((d.C.resize(N, N), d.C.data())),
        G((d.G.resize(N), d.G.data())) {}
  Eigen::Map<Eigen::Matrix<double, N, N>> M, C;
  Eigen::Map<Eigen::Matrix<double, N, 1>> G;
};
template <int N>
struct FixedRigidBodyDynamics {
  explicit FixedRigidBodyDynamics(RigidBodyDynamics& d)
      : M((d.M.resize(N, N), d.M.data())), h((d.h.resize(N), d.h.data())) {}
  Eigen::Map<Eigen::Matrix<double, N, N>> M;
  Eigen::Map<Eigen::Matrix<double, N, 1>> h;
};

}  // namespace pkmlab
