#include "core/machines/hexapod/kinematics.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/machines/leg_kinematics.hpp"
#include "core/task_space.hpp"

namespace pkmlab::hexapod {

namespace {

Mat3 rotation_of(const TaskPose& x) {
  return Eigen::Quaterniond(x(3), x(4), x(5), x(6)).normalized().toRotationMatrix();
}

// J~ = J diag(1, 1, 1, 1/r_p, ...): the rotational columns in metres of the platform joints'
// motion, so that J~'s determinant and condition number are dimensionless.
Mat6 scaled_jacobian(const Geometry& geom, const Mat6& J) {
  Mat6 Js = J;
  Js.rightCols<3>() /= geom.params().r_p;
  return Js;
}

std::string pose_text(const TaskPose& x) {
  return "p = " + vec_text(Vec3(x.head<3>())) + " m, q = (" + std::to_string(x(3)) + ", " +
         std::to_string(x(4)) + ", " + std::to_string(x(5)) + ", " + std::to_string(x(6)) + ")";
}

}  // namespace

TaskPose pose_of(const Vec3& p, const Mat3& R) {
  TaskPose x(7);
  x.head<3>() = p;
  const Eigen::Quaterniond q(R);
  x(3) = q.w(), x(4) = q.x(), x(5) = q.y(), x(6) = q.z();
  return x;
}

void compute_kinematics(const Geometry& geom, const TaskPose& x, State& s,
                        const SingularityLimits& limits) {
  s.p = x;
  s.pos = x.head<3>();
  s.R = rotation_of(x);
  for (int i = 0; i < 6; ++i) {
    s.r[i] = s.R * geom.P(i);
    const Vec3 l = s.pos + s.r[i] - geom.B(i);
    const double L = l.norm();
    // A leg is a telescope of two tubes that nest within L_min: it cannot be longer than
    // 2 L_min (its stroke, [L_min, L_max], is a joint range checked apart). A platform joint at
    // or below the base plane is the mirrored assembly mode's, not a pose of this machine.
    if (!(L <= 2.0 * geom.params().L_min) || !(s.pos.z() + s.r[i].z() > 0.0))
      throw KinematicsError(KinematicsError::Kind::Unreachable,
                            "pose " + pose_text(x) + " is unreachable: leg " +
                                std::to_string(i + 1) +
                                (L > 2.0 * geom.params().L_min
                                     ? " would be " + std::to_string(L) +
                                           " m long, beyond the 2 L_min its two nested tubes reach"
                                     : "'s platform joint lies at or below the base plane"));
    s.qf(i) = L;
    s.n[i] = l / L;
    s.Jf.block<1, 3>(i, 0) = s.n[i].transpose();
    s.Jf.block<1, 3>(i, 3) = s.r[i].cross(s.n[i]).transpose();
  }
  // The closed-form inverse of the fixed 6 x 6 (LU with partial pivoting) also gives det J.
  const Eigen::PartialPivLU<Mat6> lu(s.Jf);
  // A prismatic leg in line with its link has no actuator singularity: |lambda| = 1, so a limit
  // above 1 refuses every pose.
  if (limits.min_abs_lambda > 1.0) throw_singular_lambda(s.pos, 1.0, limits.min_abs_lambda, "1");
  s.det_j = lu.determinant();
  const double det = s.det_j / std::pow(geom.params().r_p, 3);
  if (!(std::abs(det) >= limits.min_abs_det_jx))
    throw_singular_jx(s.pos, det, limits.min_abs_det_jx);
  s.Jf_inv = lu.inverse();
}

Vec6 inverse_kinematics(const Geometry& geom, const TaskPose& x) {
  State s;
  compute_kinematics(geom, x, s, SingularityLimits{0.0, 0.0});
  return s.qf;
}

Vec6 jdot_times_xdot(const Geometry& geom, const State& s, const Vec6& xdot) {
  (void)geom;
  const Vec3 v = xdot.head<3>(), w = xdot.tail<3>();
  Vec6 out;
  for (int i = 0; i < 6; ++i) {
    const Vec3 u = v + w.cross(s.r[i]);
    const double nu = s.n[i].dot(u);
    out(i) = s.n[i].dot(w.cross(w.cross(s.r[i]))) + (u.squaredNorm() - nu * nu) / s.qf(i);
  }
  return out;
}

// Row i's rate: [n_dot^T, (r_dot x n + r x n_dot)^T] with r_dot = omega x r and
// n_dot = (u - n (n . u)) / L.
Mat6 jdot(const Geometry& geom, const State& s, const Vec6& xdot) {
  (void)geom;
  const Vec3 v = xdot.head<3>(), w = xdot.tail<3>();
  Mat6 Jd;
  for (int i = 0; i < 6; ++i) {
    const Vec3 u = v + w.cross(s.r[i]);
    const Vec3 ndot = (u - s.n[i] * s.n[i].dot(u)) / s.qf(i);
    Jd.block<1, 3>(i, 0) = ndot.transpose();
    Jd.block<1, 3>(i, 3) = (w.cross(s.r[i]).cross(s.n[i]) + s.r[i].cross(ndot)).transpose();
  }
  return Jd;
}

SingularityMeasures singularity_measures(const Geometry& geom, const State& s) {
  const auto sv = Eigen::JacobiSVD<Mat6>(s.Jf).singularValues();
  SingularityMeasures m;
  m.min_abs_lambda = 1.0;
  m.det_jx = scaled_jacobian(geom, s.Jf).determinant();
  m.cond_j = sv(0) / sv(5);
  return m;
}

FkResult forward_kinematics(const Geometry& geom, const Vec6& q, const TaskPose& guess,
                            const FkOptions& options) {
  static const TaskSpace space = TaskSpace::r3_so3();
  State s;
  TaskPose x = guess;
  double det_guess = 0;
  for (int it = 1; it <= options.max_iter; ++it) {
    compute_kinematics(geom, x, s, options.limits);
    if (it == 1) det_guess = s.det_j;  // (the LU of compute_kinematics: J is not factorised again)
    const Vec6 dx = -(s.Jf_inv * (s.qf - q));
    x = space.step(x, dx);
    if (!x.allFinite()) break;
    if (dx.norm() <= options.tol ||
        (dx.norm() <= 1e3 * options.tol && (s.qf - q).norm() <= 1e-15)) {
      compute_kinematics(geom, x, s, options.limits);
      if (s.det_j * det_guess <= 0.0 || !(x(2) > 0.0))
        throw KinematicsError(KinematicsError::Kind::NotConverged,
                              "forward kinematics left the assembly mode of its guess (" +
                                  pose_text(guess) + ") for " + pose_text(x));
      return {x, it};
    }
  }
  throw KinematicsError(KinematicsError::Kind::NotConverged,
                        "forward kinematics did not converge in " +
                            std::to_string(options.max_iter) + " iterations from " +
                            pose_text(guess));
}

}  // namespace pkmlab::hexapod
