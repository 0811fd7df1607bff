// The spaces a machine's quantities live in (docs/ARCHITECTURE.md, "Task space and joint space"):
// the task space of the platform (its pose x, its velocity x_dot, accelerations, task-space forces
// and errors) and the joint space of the actuators (q, q_dot, joint forces f). Each has a type of
// its own, so that a quantity's space is in its declaration:
//   TaskPose    npose    the platform's pose coordinates (R^n: n; R^3 x SO(3): p, then the
//                        unit quaternion (w, x, y, z) of R, 7)
//   TaskVector  nv       x_dot, x_ddot, e = x_d (-) x, task-space forces f_x (R^3 x SO(3): the
//                        twist (p_dot, omega), omega in the world frame; the wrench (f, n))
//   JointVector nq       q, q_dot, f
//   TaskMatrix  nv x nv  M_x, C_x
//   Jacobian    nq x nv  J = dq/dx (J^-1: nv x nq)
// The types have fixed capacities (kMaxDof, kMaxPoseCoords) and a size set by the machine: the
// right-hand side never allocates, and a 3-DOF machine's vectors hold 3 numbers.
//
// TaskSpace says how poses combine (Machine::task_space()): the difference of two poses (a
// TaskVector: a controller's error e = x_d (-) x), a pose moved by a TaskVector (an initial
// offset), the pose's rate for a velocity (what the simulator integrates), and the coordinates'
// names and units for files. Two kinds: a vector space R^n (today's translational machines; the
// operations are to - from, x + dx, x_dot, the same floating-point operations as the expressions
// they replace) and R^3 x SO(3) (a platform with orientation; docs/MODEL.md section 9).
#pragma once

#include <string>
#include <type_traits>
#include <vector>

#include "core/types.hpp"

namespace pkmlab {

inline constexpr int kMaxDof = 6;         // nq, nv
inline constexpr int kMaxPoseCoords = 7;  // npose: R^3 x SO(3) with a unit quaternion

using TaskPose = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxPoseCoords, 1>;
using TaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDof, 1>;
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDof, 1>;
using TaskMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDof, kMaxDof>;
using Jacobian =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDof, kMaxDof>;

// Dim<N>::Vector / Matrix: Eigen's fixed-size types for N = 3 or 6 (pkmlab's machines), the
// fixed-capacity dynamic ones for Eigen::Dynamic (see with_dimension below).
template <int N>
struct Dim {
  static constexpr int kMax = N == Eigen::Dynamic ? kMaxDof : N;
  using Vector = Eigen::Matrix<double, N, 1, Eigen::ColMajor, kMax, 1>;
  using Matrix = Eigen::Matrix<double, N, N, Eigen::ColMajor, kMax, kMax>;
};

// One task coordinate, for files and figures: the name of the pose's coordinate as files give it
// ("x", "roll") and its unit there (m, deg); the name of the TaskVector's coordinate (an error's,
// a velocity's: "x", or "rx" for the rotation about the world's x axis; in SI: m, rad) and its
// unit in metrics (mm x 1e3, mrad x 1e3).
struct TaskCoordinate {
  std::string name;
  std::string unit;        // of the pose coordinate as files give it: "m" or "deg"
  double to_file = 1.0;    // pose value in files = to_file x the internal value (rad -> deg)
  std::string error_unit;  // of an error in metrics: "mm" or "mrad"
  double to_error = 1e3;   // metric value = to_error x the error in SI
  bool rotation = false;
  std::string rate_name;  // of the TaskVector's coordinate: "x"; "rx", "ry", "rz"
};

class TaskSpace {
 public:
  enum class Kind { Vector, R3xSO3 };
  // R^n, n in [1, kMaxDof], the coordinates named `names` (m).
  static TaskSpace vector(int n, std::vector<std::string> names);
  // R^3 x SO(3): p (m), then R; files give R as roll, pitch, yaw (deg) with
  // R = Rz(yaw) Ry(pitch) Rx(roll).
  static TaskSpace r3_so3();
  // R^3 (x, y, z): the space of today's translational machines.
  static const TaskSpace& translation();

  Kind kind() const { return kind_; }
  int nv() const { return nv_; }        // the dimension (TaskVector's size)
  int npose() const { return npose_; }  // the pose's coordinates (TaskPose's size)
  bool has_orientation() const { return kind_ == Kind::R3xSO3; }
  // The first rotational coordinate of a TaskVector (R^3 x SO(3): 3), -1 for none.
  int rotations_from() const { return kind_ == Kind::R3xSO3 ? 3 : -1; }
  // The nv coordinates of a TaskVector, in order (errors, velocities), and their units.
  const std::vector<TaskCoordinate>& coordinates() const { return coordinates_; }

  // e = to (-) from: the velocity that takes `from` to `to` in unit time (a controller's error
  // x_d (-) x). R^3 x SO(3): (p_to - p_from, log(R_to R_from^T)), the rotation in the world frame.
  TaskVector difference(const TaskPose& to, const TaskPose& from) const {
    if (kind_ == Kind::Vector) return to - from;
    return so3_difference(to, from);
  }
  // difference() as Dim<N>'s vector (N = nv(), or Eigen::Dynamic), for a law written in Dim<N>.
  template <int N>
  typename Dim<N>::Vector difference_as(const TaskPose& to, const TaskPose& from) const;
  // x (+) dx: the pose displaced from x by dx (R^3 x SO(3): p + dp, exp(dphi) R).
  TaskPose step(const TaskPose& x, const TaskVector& dx) const {
    if (kind_ == Kind::Vector) return x + dx;
    return so3_step(x, dx);
  }
  // dx/dt of the pose coordinates x[0, npose) at velocity v, into out[0, npose) (R^3 x SO(3):
  // p_dot = v, q_dot = 1/2 (0, omega) * q).
  void pose_rate(const double* x, const TaskVector& v, double* out) const {
    if (kind_ == Kind::Vector) {
      for (int i = 0; i < nv_; ++i) out[i] = v(i);
      return;
    }
    so3_pose_rate(x, v, out);
  }
  // The pose as an integrator leaves it, made a pose (R^3 x SO(3): the quaternion normalised).
  void normalise(TaskPose& x) const {
    if (kind_ == Kind::R3xSO3) x.tail<4>().normalize();
  }
  // x = the pose in the first npose() values at y (a loop state), made a pose (normalise()).
  void pose_from(const double* y, TaskPose& x) const;
  // The pose's coordinates as files give them (m; R^3 x SO(3): x, y, z, roll, pitch, yaw in
  // deg), nv values; and back (throws Error for a wrong count).
  TaskVector to_file(const TaskPose& x) const;
  TaskPose from_file(const TaskVector& c) const;

 private:
  TaskSpace() = default;
  TaskVector so3_difference(const TaskPose& to, const TaskPose& from) const;
  TaskPose so3_step(const TaskPose& x, const TaskVector& dx) const;
  void so3_pose_rate(const double* x, const TaskVector& v, double* out) const;

  Kind kind_ = Kind::Vector;
  int nv_ = 0, npose_ = 0;
  std::vector<TaskCoordinate> coordinates_;
};

// Off the hot path (the decompositions of bounds, decay rates and conditioning, run once per
// run or per controller): f(M) with M a fixed 3 x 3 for three coordinates, which keeps the 3-DOF
// machines' floating-point operations and so their results' digits, else as it is (the
// fixed-capacity dynamic type, no allocation). Not instantiated for a fixed 6 x 6: Eigen's
// EigenSolver and JacobiSVD of one are among the slowest code of the build to compile (most of a
// minute each under the sanitizers), for no speed that matters here.
template <class F>
auto with_fixed_3x3(const TaskMatrix& M, F&& f) {
  if (M.rows() == 3 && M.cols() == 3) return f(Mat3(M));
  return f(M);
}
// The same for a dimension: f(N) with N = 3 for three coordinates, Eigen::Dynamic otherwise.
template <class F>
auto with_dimension_3(Eigen::Index n, F&& f) {
  if (n == 3) return f(std::integral_constant<int, 3>{});
  return f(std::integral_constant<int, Eigen::Dynamic>{});
}
// f(N) with N an std::integral_constant: 3 or 6 for those dimensions, Eigen::Dynamic otherwise,
// so that f can write a formula once in the types Dim<N>::Vector / Matrix and run it in Eigen's
// fixed-size arithmetic for the dimensions of pkmlab's machines.
template <class F>
auto with_dimension(Eigen::Index n, F&& f) {
  if (n == 3) return f(std::integral_constant<int, 3>{});
  if (n == 6) return f(std::integral_constant<int, 6>{});
  return f(std::integral_constant<int, Eigen::Dynamic>{});
}

// v (a TaskPose, TaskVector, JointVector, TaskMatrix or Jacobian, or a const one) seen as
// Dim<N>'s type: for N = 3 or 6 a fixed-size Eigen map of its storage (v must have that size),
// for Eigen::Dynamic a map of its own size. No copy: a formula on the views runs in Eigen's
// fixed-size arithmetic on the interface's storage.
template <int N, class V>
auto as_dim(V& v) {
  using Plain = std::remove_const_t<V>;
  constexpr bool kVector = Plain::ColsAtCompileTime == 1;
  using T = std::conditional_t<kVector, typename Dim<N>::Vector, typename Dim<N>::Matrix>;
  using Target = std::conditional_t<std::is_const_v<V>, const T, T>;
  if constexpr (N == Eigen::Dynamic) {
    if constexpr (kVector)
      return Eigen::Map<Target>(v.data(), v.size());
    else
      return Eigen::Map<Target>(v.data(), v.rows(), v.cols());
  } else {
    eigen_assert(v.size() == (kVector ? N : N * N));
    return Eigen::Map<Target>(v.data());
  }
}

// dst = src for a pose or vector of a machine: for 3 and 6 coordinates by fixed-size moves, not by
// the memcpy call with which Eigen copies a fixed-capacity vector (the hot path copies many).
template <class Dst, class Src>
EIGEN_ALWAYS_INLINE void assign(Dst& dst, const Src& src) {
  if constexpr (Src::SizeAtCompileTime != Eigen::Dynamic) {  // a fixed-size source
    dst.resize(Src::SizeAtCompileTime);
    as_dim<Src::SizeAtCompileTime>(dst) = src;
  } else {
    const Eigen::Index n = src.size();
    dst.resize(n);
    if (n == 3)
      as_dim<3>(dst) = as_dim<3>(src);
    else if (n == 6)
      as_dim<6>(dst) = as_dim<6>(src);
    else
      dst = src;
  }
}

// dst = the n values at src, by fixed-size moves for n = 3, 6 and 7 (a vector-space pose or
// velocity, the (x, x_dot) of a 3-DOF machine, an R^3 x SO(3) pose).
template <class Dst>
EIGEN_ALWAYS_INLINE void assign_from(Dst& dst, const double* src, Eigen::Index n) {
  dst.resize(n);
  if (n == 3)
    Eigen::Map<Vec3>(dst.data()) = Eigen::Map<const Vec3>(src);
  else if (n == 6)
    Eigen::Map<Vec6>(dst.data()) = Eigen::Map<const Vec6>(src);
  else if (n == 7)
    Eigen::Map<Eigen::Matrix<double, 7, 1>>(dst.data()) =
        Eigen::Map<const Eigen::Matrix<double, 7, 1>>(src);
  else
    dst = Eigen::Map<const Eigen::VectorXd>(src, n);
}

inline void TaskSpace::pose_from(const double* y, TaskPose& x) const {
  assign_from(x, y, npose_);
  normalise(x);
}

// with_dimension for a matrix M: its size when it is square (a Jacobian of a machine with as many
// actuated joints as task coordinates), Eigen::Dynamic otherwise.
template <class Matrix, class F>
auto with_square_dimension(const Matrix& M, F&& f) {
  if (M.rows() != M.cols()) return f(std::integral_constant<int, Eigen::Dynamic>{});
  return with_dimension(M.rows(), std::forward<F>(f));
}

template <int N>
typename Dim<N>::Vector TaskSpace::difference_as(const TaskPose& to, const TaskPose& from) const {
  if (kind_ == Kind::Vector) return as_dim<N>(to) - as_dim<N>(from);
  const TaskVector e = so3_difference(to, from);
  return as_dim<N>(e);
}

// max_i |v_i| (fixed-size for 3 coordinates).
inline double max_abs(const TaskVector& v) {
  if (v.size() == 3) return as_dim<3>(v).cwiseAbs().maxCoeff();
  return v.cwiseAbs().maxCoeff();
}

// Whether every value of v is finite (fixed-size for 3 and 6 values).
template <class V>
EIGEN_ALWAYS_INLINE bool all_finite(const V& v) {
  if (v.size() == 3) return as_dim<3>(v).allFinite();
  if (v.size() == 6) return as_dim<6>(v).allFinite();
  return v.allFinite();
}

// A x and A B in Eigen's fixed-size arithmetic for the square dimensions 3 and 6: a machine of
// pkmlab's today gets the very floating-point operations of its fixed types (Eigen's dynamic-size
// product sums in another order), so that its results did not move with the types. The
// fixed-size products of vectors are inline (the right-hand side's); the other sizes and the
// matrix products are out of line (core/task_space.cpp): Eigen's general products, instantiated in
// every file that includes this header, cost each file seconds of compile time.
TaskVector mul_general(const TaskMatrix& A, const TaskVector& x);  // A x, any sizes
inline TaskVector mul(const TaskMatrix& A, const TaskVector& x) {
  if (A.rows() == 3 && A.cols() == 3) return as_dim<3>(A) * as_dim<3>(x);
  if (A.rows() == 6 && A.cols() == 6) return as_dim<6>(A) * as_dim<6>(x);
  return mul_general(A, x);
}
// out = A x as mul(A, x) computes it, written in place (no temporary vector).
inline void mul_to(TaskVector& out, const TaskMatrix& A, const TaskVector& x) {
  if (A.rows() == 3 && A.cols() == 3) {
    out.resize(3);
    as_dim<3>(out).noalias() = as_dim<3>(A) * as_dim<3>(x);
  } else if (A.rows() == 6 && A.cols() == 6) {
    out.resize(6);
    as_dim<6>(out).noalias() = as_dim<6>(A) * as_dim<6>(x);
  } else {
    out = mul_general(A, x);
  }
}
TaskVector mul(const TaskMatrix& A, const Vec3& x);
// (A B evaluated into a fixed-size matrix first: Eigen's product into a destination of dynamic
// size may take its vectorised path, which sums each coefficient in another order.)
TaskMatrix mul(const TaskMatrix& A, const TaskMatrix& B);
// M^-1 (3 x 3: by cofactors, as Eigen's fixed-size inverse). Out of line, as solve_spd: Eigen's
// fixed 6 x 6 inverse and Cholesky, instantiated in every file that includes this header, took
// about 12 s of each file's compile time under the sanitizers.
TaskMatrix inverse_of(const TaskMatrix& M);
// x = M^-1 b for a symmetric positive-definite M (Cholesky; in fixed size for 3 and 6).
TaskVector solve_spd(const TaskMatrix& M, const TaskVector& b);

}  // namespace pkmlab
