// Kinematics of the hexapod (docs/MODEL.md section 10.2): closed-form inverse kinematics with
// J = dL/dx in the twist's coordinates, its derivative, forward kinematics by Newton on SE(3) and
// the singularity measures of a machine whose legs change length.
//
// With r_i = R P_i (the platform joint about O, world frame), l_i = p + r_i - B_i, L_i = |l_i|
// and n_i = l_i / L_i, the platform joint moves at u_i = p_dot + omega x r_i and
//   L_i_dot = n_i . u_i:  J's row i = [n_i^T, (r_i x n_i)^T];
//   L_i_ddot = J_i x_ddot + n_i . (omega x (omega x r_i)) + (|u_i|^2 - (n_i . u_i)^2) / L_i.
#pragma once

#include <array>

#include "core/machine.hpp"
#include "core/machines/hexapod/geometry.hpp"
#include "core/types.hpp"

namespace pkmlab::hexapod {

// Everything the hexapod's dynamics needs at one pose. Filled by compute_kinematics(); the
// generic part (p: 7 pose coordinates, q = L, J, J^-1) is KinematicState's, Jf, Jf_inv and qf
// fixed-size views of it.
class State final : public KinematicState {
 public:
  State() : qf(q.data()), Jf(J.data()), Jf_inv(J_inv.data()) { resize(7, 6, 6); }
  State(const State& o)
      : KinematicState(o),
        pos(o.pos),
        R(o.R),
        r(o.r),
        n(o.n),
        det_j(o.det_j),
        qf(q.data()),
        Jf(J.data()),
        Jf_inv(J_inv.data()) {}
  State& operator=(const State& o) {
    KinematicState::operator=(o);
    pos = o.pos, R = o.R, r = o.r, n = o.n, det_j = o.det_j;
    return *this;
  }
  Vec3 pos = Vec3::Zero();    // O (world)
  Mat3 R = Mat3::Identity();  // the platform's rotation
  std::array<Vec3, 6> r;      // R P_i
  std::array<Vec3, 6> n;      // the legs' unit vectors (B_i to the platform joint)
  double det_j = 0;           // det J, from the LU that gives J^-1 (its sign: the assembly mode)
  Eigen::Map<Vec6> qf;        // L
  Eigen::Map<Mat6> Jf;        // J
  Eigen::Map<Mat6> Jf_inv;    // J^-1
};

// The pose (7 coordinates: p, then the unit quaternion (w, x, y, z) of R) from p and R.
TaskPose pose_of(const Vec3& p, const Mat3& R);

// Inverse kinematics in closed form at the pose x; fills `s` completely. Throws KinematicsError
// (Singular) where det J~ (singularity_measures) is below limits' min_abs_det_jx, or
// min_abs_lambda exceeds 1; (Unreachable) for a leg longer than 2 L_min (two tubes nested within
// L_min) or a platform joint at or below the base plane.
void compute_kinematics(const Geometry& geom, const TaskPose& x, State& s,
                        const SingularityLimits& limits = {});

// L = IK(x) without the singularity checks.
Vec6 inverse_kinematics(const Geometry& geom, const TaskPose& x);

// J_dot x_dot (exact) and the full J_dot, for the twist x_dot = (p_dot, omega).
Vec6 jdot_times_xdot(const Geometry& geom, const State& s, const Vec6& xdot);
Mat6 jdot(const Geometry& geom, const State& s, const Vec6& xdot);

// min |lambda| = 1 (a prismatic leg in line with its link has no actuator singularity);
// det_jx = det J~, J~ = J diag(1, 1, 1, 1/r_p, 1/r_p, 1/r_p) (dimensionless: the rotational
// columns in metres of the platform joints' motion); cond_j = cond(J), the interface's measure
// (J's columns in m/m and m/rad: its value depends on the units).
SingularityMeasures singularity_measures(const Geometry& geom, const State& s);

// Forward kinematics by Newton on SE(3): from `guess`, dx = -J^-1 (L(x) - q), x <- x (+) dx (the
// world-frame exponential of TaskSpace::step), until |dx| <= options.tol. Accepts only the
// assembly mode of the guess (the sign of det J the same at the solution as at the guess; the
// platform above the base). Throws KinematicsError (NotConverged, Singular).
FkResult forward_kinematics(const Geometry& geom, const Vec6& q, const TaskPose& guess,
                            const FkOptions& options = {});

}  // namespace pkmlab::hexapod
