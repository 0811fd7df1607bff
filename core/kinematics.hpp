// Kinematics of the 3-PRC machine (MODEL.md section 2; paper Eqs. 1-5, 15).
#pragma once

#include <array>

#include "core/machine.hpp"
#include "core/types.hpp"

namespace pkmlab {

// Thresholds below which a configuration is treated as singular.
struct SingularityLimits {
  double min_abs_lambda =
      1e-3;  // |l_i0^T d_i0|: the leg along the rail's normal (actuator singularity)
  double min_abs_det_jx = 1e-6;  // |det J_x|: the legs' directions degenerate
};

// Everything the dynamics needs at one platform position p. Filled by compute_kinematics().
struct KinematicState {
  Vec3 p = Vec3::Zero();         // platform centre
  Vec3 q = Vec3::Zero();         // slider displacements d_i
  std::array<Vec3, 3> B, C, l0;  // leg lower end, slider, unit leg vector
  std::array<Vec3, 3> n;         // s_i0 x l_i0: direction of the leg's rotation
  Vec3 lambda = Vec3::Zero();    // l_i0^T d_i0
  Mat3 Jx = Mat3::Zero();        // rows l_i0^T
  Mat3 J = Mat3::Zero();         // J_q^-1 J_x, q_dot = J x_dot (Eq. 4)
  Mat3 J_inv = Mat3::Zero();     // J^-1
};

// Inverse kinematics in closed form at p; fills `s` completely.
// Throws KinematicsError (Unreachable) where a leg cannot reach, (Singular) at a singularity.
void compute_kinematics(const Geometry& geom, const Vec3& p, KinematicState& s,
                        const SingularityLimits& limits = {});

// Slider displacements q = IK(p) (closed form, + branch, d = 0 at home).
Vec3 inverse_kinematics(const Geometry& geom, const Vec3& p);

// J_dot x_dot (exact, MODEL.md section 2) and the full J_dot.
Vec3 jdot_times_xdot(const Geometry& geom, const KinematicState& s, const Vec3& xdot);
Mat3 jdot(const Geometry& geom, const KinematicState& s, const Vec3& xdot);

struct SingularityMeasures {
  double min_abs_lambda = 0;  // min_i |l_i0^T d_i0|
  double det_jx = 0;          // det J_x
  double cond_j = 0;          // 2-norm condition number of J
};
SingularityMeasures singularity_measures(const KinematicState& s);

struct FkOptions {
  double tol = 1e-14;  // Newton step norm (m) at which the iteration stops
  int max_iter = 50;
  SingularityLimits limits{};
};
struct FkResult {
  Vec3 p = Vec3::Zero();
  int iterations = 0;
};

// Forward kinematics by Newton-Raphson on ||B_i(p) - C_i(d_i)||^2 = l^2, started at `guess`.
// Throws KinematicsError (NotConverged, Singular) saying what, the joint values and the guess.
FkResult forward_kinematics(const Geometry& geom, const Vec3& q, const Vec3& guess,
                            const FkOptions& options = {});

}  // namespace pkmlab
