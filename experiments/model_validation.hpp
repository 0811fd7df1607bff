// Model validation as the paper's Section 3.3 (Figs. 4-6): the prototype is driven along Eq. 21
// by inverse dynamics, the simplified model's forces are computed for the same motion, and the
// deviation 100 (f_model - f_prototype) / f_prototype (percent, per leg) measures the model.
// Then the mass distribution factor w that fits best, by NLopt, for a common w and for one w per
// leg (the paper's future work), and the leg centre-of-mass fraction that would give a target w.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/kinematics.hpp"
#include "core/rigid_body_model.hpp"
#include "core/simplified_model.hpp"
#include "core/trajectory.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

// The prototype's motion along a trajectory and its actuator forces, sampled once at `rate_hz`
// on [0, duration] (both ends included); the simplified model's forces for the same motion.
class ValidationMotion {
 public:
  // Throws ParameterError for a bad rate, KinematicsError if the trajectory leaves the workspace,
  // and Error if a prototype force is zero (the percent deviation would not exist).
  ValidationMotion(const Geometry& geom, const RigidBodyModel& prototype, const Trajectory& traj,
                   double rate_hz);

  std::size_t size() const { return t_.size(); }
  double t(std::size_t k) const { return t_[k]; }
  const std::vector<double>& times() const { return t_; }
  const Vec3& prototype_force(std::size_t k) const { return f_proto_[k]; }
  const Geometry& geometry() const { return geom_; }
  const RigidBodyModel& prototype() const { return prototype_; }

  // f_model at sample k (Eq. 19, core's simplified_inverse_dynamics).
  Vec3 model_force(const SimplifiedModel& model, std::size_t k) const;
  // The model with one mass factor per leg, w_i (see per_leg_inverse_dynamics).
  Vec3 model_force_per_leg(const SimplifiedModel& model, const Vec3& w, std::size_t k) const;

  // 100 (f_model - f_prototype) / f_prototype at every sample.
  std::vector<Vec3> deviation(const SimplifiedModel& model) const;
  std::vector<Vec3> deviation_per_leg(const SimplifiedModel& model, const Vec3& w) const;

 private:
  Geometry geom_;
  RigidBodyModel prototype_;
  std::vector<double> t_;
  std::vector<KinematicState> s_;
  std::vector<Vec3> v_, a_, jdot_v_, f_proto_;
};

// The simplified model with a mass factor w_i for leg i: w_i m_l at B_i, (1 - w_i) m_l at slider
// i. From the kinetic energy of these point masses (B_i moves with P_i x_dot):
//   M = (m_p + m_l sum w_i) I + sum_i m_s,i J_i^T J_i - m_l sum_i kappa_i s_i0 s_i0^T
//   C x_dot = sum_i m_s,i J_i^T (J_dot x_dot)_i
//   G = -g sin(alpha) sum_i m_s,i J_i^T + (m_p + m_l sum w_i) g y_hat
// with m_s,i = m_s + (1 - w_i) m_l, J_i the i-th row of J, and kappa_i = w_i (consistent reading)
// or 1/2 (printed). With w_i = w for every leg it is Eqs. 6-7 and 20 (tested).
Vec3 per_leg_inverse_dynamics(const Geometry& geom, const SimplifiedModel& model, const Vec3& w,
                              const KinematicState& s, const Vec3& xdot, const Vec3& xddot);

struct DeviationStats {
  double min = 0, max = 0;  // percent, over legs and samples
  double max_abs = 0;       // max |deviation|
  double rms = 0;           // sqrt(mean over legs and samples of deviation^2)
};
DeviationStats deviation_stats(const std::vector<Vec3>& deviation);

// The two criteria for w: the largest |deviation| (a minimax, non-smooth) and the RMS deviation.
enum class WCriterion { MaxAbs, Rms };
const char* criterion_name(WCriterion c);  // "minimax", "rms"
double criterion_value(const DeviationStats& s, WCriterion c);

struct WSearch {
  double lower = 0.0, upper = 1.0;  // box for w (each w_i for the per-leg model)
  std::vector<OptStage> stages;     // e.g. GN_DIRECT_L then a local refinement
  std::uint64_t seed = 0;
};

// NLopt over w (model.mass_factor_w is replaced) or over (w_1, w_2, w_3).
OptResult optimise_common_w(const ValidationMotion& motion, const SimplifiedModel& model,
                            WCriterion criterion, const WSearch& search);
OptResult optimise_per_leg_w(const ValidationMotion& motion, const SimplifiedModel& model,
                             WCriterion criterion, const WSearch& search);

// Which prototype leg centre-of-mass fraction c (centroidal inertia kept) makes the common-w
// optimum equal `target_w`: bisection on c in [0, 1] to `tolerance`, each step a full
// optimise_common_w. c is absent when w*(0) and w*(1) lie on the same side of the target.
struct ComFractionResult {
  std::optional<double> c;
  double w_star_at_c = 0;  // w* of the prototype with that c (when found)
  double w_star_at_0 = 0, w_star_at_1 = 0;
  int bisections = 0;
  long evaluations = 0;  // of the criterion, over every inner optimisation
};
ComFractionResult com_fraction_for_w(const Geometry& geom, const RigidBodyModel& prototype,
                                     const Trajectory& traj, double rate_hz,
                                     const SimplifiedModel& model, WCriterion criterion,
                                     const WSearch& search, double target_w, double tolerance);

}  // namespace pkmlab
