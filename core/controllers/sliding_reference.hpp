// The Slotine-Li reference signals shared by PBRC (the paper's Eqs. 48-50) and the adaptive law
// (MODEL.md section 6): with e = x_d (-) x and e_dot = x_dot_d - x_dot,
//   v = x_dot_d + Lambda e,   a = x_ddot_d + Lambda e_dot,   r = e_dot + Lambda e,
// and the model's regressor Y(x_dot, a, v). Written in Dim<N> (fixed size for 3 and 6
// coordinates), for a law that is.
#pragma once

#include "core/control.hpp"
#include "core/machine.hpp"
#include "core/task_space.hpp"

namespace pkmlab {

template <int N>
struct SlidingReference {
  static constexpr int kN = N;
  typename Dim<N>::Vector r;  // the sliding variable r = e_dot + Lambda e
  Regressor Y;                // Y(x_dot, a, v)
};

template <int N>
SlidingReference<N> sliding_reference(const Machine& model, const TaskSpace& space,
                                      const ControlInput& in, double Lambda) {
  using V = typename Dim<N>::Vector;
  const V e = space.template difference_as<N>(in.desired.p, in.x);
  const V e_dot = as_dim<N>(in.desired.v) - as_dim<N>(in.xdot);
  TaskVector v, a;
  assign(v, V(as_dim<N>(in.desired.v) + Lambda * e));      // Eq. 48
  assign(a, V(as_dim<N>(in.desired.a) + Lambda * e_dot));  // Eq. 49
  SlidingReference<N> ref;
  ref.r = e_dot + Lambda * e;  // Eq. 50
  model.regressor(*in.kin, in.xdot, a, v, ref.Y);
  return ref;
}

// K r on the sliding variable: K I for a vector space (the paper's); on R^3 x SO(3)
// blockdiag(K I, K_rotation I), the translations' gain in N s/m and the rotations' in N m s/rad
// (rotations_from: TaskSpace::rotations_from(), -1 for none).
template <class V>
V gain_times(const V& r, double K, double K_rotation, int rotations_from) {
  V out = K * r;
  if constexpr (V::SizeAtCompileTime == Eigen::Dynamic || V::SizeAtCompileTime >= 6) {
    if (rotations_from >= 0)
      out.segment(rotations_from, 3) = K_rotation * r.segment(rotations_from, 3);
  }
  return out;
}

// f(ref), ref the SlidingReference<N> of the controller's model and task space at `in`, N chosen
// from J^-1 as with_square_dimension does (3, 6, else Eigen::Dynamic): a law's joint forces.
template <class F>
JointVector with_sliding_reference(const Controller& c, const ControlInput& in, double Lambda,
                                   F&& f) {
  return with_square_dimension(in.kin->J_inv, [&](auto dim) -> JointVector {
    return f(sliding_reference<dim()>(c.model(), c.task_space(), in, Lambda));
  });
}

}  // namespace pkmlab
