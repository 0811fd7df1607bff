// Kinematics of the 3-PRC machine (docs/MODEL.md section 2; paper Eqs. 1-5, 15).
#pragma once

#include <array>

#include "core/machine.hpp"
#include "core/machines/fixed_state.hpp"
#include "core/machines/prc3/geometry.hpp"
#include "core/types.hpp"

namespace pkmlab::prc3 {

// Everything the 3-PRC's dynamics needs at one platform position p. Filled by
// compute_kinematics(); the generic part (p, q, J, J^-1) is KinematicState's.
class State final : public FixedKinematicState<3> {
 public:
  State() = default;
  State(const State&) = default;
  State& operator=(const State&) = default;
  std::array<Vec3, 3> B, C, l0;  // leg lower end, slider, unit leg vector
  std::array<Vec3, 3> n;         // s_i0 x l_i0: direction of the leg's rotation
  Vec3 lambda = Vec3::Zero();    // l_i0^T d_i0
  Mat3 Jx = Mat3::Zero();        // rows l_i0^T
};

// Inverse kinematics in closed form at p; fills `s` completely.
// Throws KinematicsError (Unreachable) where a leg cannot reach, (Singular) at a singularity.
void compute_kinematics(const Geometry& geom, const Vec3& p, State& s,
                        const SingularityLimits& limits = {});

// Slider displacements q = IK(p) (closed form, + branch, d = 0 at home).
Vec3 inverse_kinematics(const Geometry& geom, const Vec3& p);

// J_dot x_dot (exact, docs/MODEL.md section 2) and the full J_dot.
Vec3 jdot_times_xdot(const Geometry& geom, const State& s, const Vec3& xdot);
Mat3 jdot(const Geometry& geom, const State& s, const Vec3& xdot);

SingularityMeasures singularity_measures(const State& s);

// Forward kinematics by Newton-Raphson on ||B_i(p) - C_i(d_i)||^2 = l^2, started at `guess`.
// Throws KinematicsError (NotConverged, Singular) saying what, the joint values and the guess.
FkResult forward_kinematics(const Geometry& geom, const Vec3& q, const Vec3& guess,
                            const FkOptions& options = {});

}  // namespace pkmlab::prc3
