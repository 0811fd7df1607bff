// Kinematics of the Delta robot (docs/MODEL.md section 6.2): closed-form inverse kinematics
// (elbows out), Newton-Raphson forward kinematics and, as a check, the classical closed form
// (the intersection of three spheres); J, J_dot x_dot, J_dot.
#pragma once

#include <array>

#include "core/machine.hpp"
#include "core/machines/delta/geometry.hpp"
#include "core/machines/fixed_state.hpp"
#include "core/types.hpp"

namespace pkmlab::delta {

// Everything the Delta's dynamics needs at one platform position p. Filled by
// compute_kinematics(); the generic part (p, q, J, J^-1) is KinematicState's.
class State final : public FixedKinematicState<3> {
 public:
  State() = default;
  State(const State&) = default;
  State& operator=(const State&) = default;
  std::array<Vec3, 3> B, C;  // elbow, platform joint
  std::array<Vec3, 3> u;     // unit forearm vector (C_i - B_i) / l2
  std::array<Vec3, 3> r;     // unit upper-arm vector (B_i - A_i) / l1 = cos q e_i - sin q e_z
  std::array<Vec3, 3> t;     // the elbow's direction of motion a_i x r_i = -sin q e_i - cos q e_z
  Vec3 cos_q = Vec3::Zero(), sin_q = Vec3::Zero();
  Vec3 lambda = Vec3::Zero();  // u_i^T t_i
  Mat3 Jx = Mat3::Zero();      // rows u_i^T
};

// Inverse kinematics in closed form at p; fills `s` completely. Of the two roots of each arm the
// one with the larger cos q_i (elbows out). Throws KinematicsError (Unreachable) where an arm
// cannot reach, (Singular) at a singularity.
void compute_kinematics(const Geometry& geom, const Vec3& p, State& s,
                        const SingularityLimits& limits = {});

// q = IK(p) (closed form, elbows out), without the singularity checks.
Vec3 inverse_kinematics(const Geometry& geom, const Vec3& p);

// J_dot x_dot (exact, docs/MODEL.md section 6.2) and the full J_dot.
Vec3 jdot_times_xdot(const Geometry& geom, const State& s, const Vec3& xdot);
Mat3 jdot(const Geometry& geom, const State& s, const Vec3& xdot);

SingularityMeasures singularity_measures(const State& s);

// The elbows B_i(q) and the centres D_i = B_i - r3 e_i of the spheres of radius l2 on which the
// platform centre lies.
std::array<Vec3, 3> elbows(const Geometry& geom, const Vec3& q);

// Forward kinematics by Newton-Raphson on ||C_i(p) - B_i(q_i)||^2 = l2^2, started at `guess`;
// accepts only the working assembly mode (the platform below the plane of the spheres' centres).
// Throws KinematicsError (NotConverged, Singular).
FkResult forward_kinematics(const Geometry& geom, const Vec3& q, const Vec3& guess,
                            const FkOptions& options = {});

// The classical closed form: the lower intersection point of the three spheres of radius l2
// about D_i. Throws KinematicsError (Unreachable) when they do not meet, (Singular) when the
// centres are collinear.
Vec3 forward_kinematics_three_spheres(const Geometry& geom, const Vec3& q);

}  // namespace pkmlab::delta
