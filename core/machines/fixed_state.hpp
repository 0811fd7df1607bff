// A machine's kinematic state whose own algorithms work in fixed-size types: its pose, joints, J
// and J^-1 of dimension N (pf, qf, Jf, Jf_inv), which publish() copies into the generic part
// (KinematicState's p, q, J, J_inv) once per pose. The machine's dynamics then runs on Eigen's
// fixed-size products and closed-form inverses, and the interfaces see the machine's dimensions.
#pragma once

#include "core/machine.hpp"

namespace pkmlab {

template <int N>
class FixedKinematicState : public KinematicState {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  Vector pf = Vector::Zero();  // the pose (p)
  Vector qf = Vector::Zero();  // the joints (q)
  Matrix Jf = Matrix::Zero();  // J
  Matrix Jf_inv = Matrix::Zero();
  // The generic part from the fixed one (the end of the machine's compute_kinematics).
  void publish() {
    p = pf;
    q = qf;
    J = Jf;
    J_inv = Jf_inv;
  }

 protected:
  FixedKinematicState() { resize(N, N, N); }
  FixedKinematicState(const FixedKinematicState&) = default;
  FixedKinematicState& operator=(const FixedKinematicState&) = default;
};

// The dynamics' matrices in fixed-size types, where a machine's model computes them, then stored
// in the interface's (TaskSpaceDynamics, RigidBodyDynamics): Eigen evaluates a fixed-size
// product into a fixed-size destination in its own order, which the results keep.
template <int N>
struct FixedTaskSpaceDynamics {
  Eigen::Matrix<double, N, N> M = Eigen::Matrix<double, N, N>::Zero(), C = M;
  Eigen::Matrix<double, N, 1> G = Eigen::Matrix<double, N, 1>::Zero();
  void store(TaskSpaceDynamics& out) const {
    out.M = M;
    out.C = C;
    out.G = G;
  }
};
template <int N>
struct FixedRigidBodyDynamics {
  Eigen::Matrix<double, N, N> M = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> h = Eigen::Matrix<double, N, 1>::Zero();
  void store(RigidBodyDynamics& out) const {
    out.M = M;
    out.h = h;
  }
};

}  // namespace pkmlab
