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

}  // namespace pkmlab
