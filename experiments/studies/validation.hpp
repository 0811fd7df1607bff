// Model validation as the paper's Section 3.3 (Figs. 4-6): the prototype is driven along Eq. 21
// by inverse dynamics, the simplified model's forces are computed for the same motion, and the
// deviation 100 (f_model - f_prototype) / f_prototype (percent, per leg) measures the model.
// Then the mass distribution factor w that fits best, by NLopt, for a common w and for one w per
// leg (the paper's future work), and the leg centre-of-mass fraction that would give a target w.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/machine.hpp"
#include "core/trajectory.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

// What a force deviation is measured against, per leg: the prototype's force at the same instant
// (the paper's percent deviation, for forces that never cross zero) or the largest |force| of
// that leg along the motion (for torques that cross zero, such as the Delta's).
enum class DeviationScale { Instantaneous, LegPeak };

// The prototype's motion along a trajectory and its actuator forces, sampled once at `rate_hz`
// on [0, duration] (both ends included); the simplified model's forces for the same motion.
class ValidationMotion {
 public:
  // `prototype` is the machine whose rigid-body prototype is driven. Throws ParameterError for a
  // bad rate, KinematicsError if the trajectory leaves the workspace, and Error if a prototype
  // force is zero where the scale is Instantaneous (the percent deviation would not exist).
  ValidationMotion(MachinePtr prototype, const Trajectory& traj, double rate_hz,
                   DeviationScale scale = DeviationScale::Instantaneous);

  std::size_t size() const { return t_.size(); }
  double t(std::size_t k) const { return t_[k]; }
  const std::vector<double>& times() const { return t_; }
  const JointVector& prototype_force(std::size_t k) const { return f_proto_[k]; }  // nq values
  const Machine& prototype() const { return *prototype_; }
  DeviationScale scale() const { return scale_; }
  const JointVector& leg_peak_force() const { return leg_peak_; }

  // f_model at sample k: the simplified model of `model` (a machine of the prototype's type).
  JointVector model_force(const Machine& model, std::size_t k) const;
  // The model with one mass factor per leg, w_i (nq values; Machine::per_leg_inverse_dynamics).
  JointVector model_force_per_leg(const Machine& model, const JointVector& w, std::size_t k) const;

  // 100 (f_model - f_prototype) / scale at every sample (scale: f_prototype at the sample, or
  // max_t |f_prototype,i| of the leg), one value per leg.
  std::vector<JointVector> deviation(const Machine& model) const;
  std::vector<JointVector> deviation_per_leg(const Machine& model, const JointVector& w) const;

 private:
  MachinePtr prototype_;
  DeviationScale scale_;
  JointVector leg_peak_;  // max_t |f_prototype,i|
  std::vector<double> t_;
  std::vector<std::unique_ptr<KinematicState>> s_;
  std::vector<TaskVector> v_, a_;
  std::vector<JointVector> f_proto_;
};

struct DeviationStats {
  double min = 0, max = 0;  // percent, over legs and samples
  double max_abs = 0;       // max |deviation|
  double rms = 0;           // sqrt(mean over legs and samples of deviation^2)
};
DeviationStats deviation_stats(const std::vector<JointVector>& deviation);

// The two criteria for w: the largest |deviation| (a minimax, non-smooth) and the RMS deviation.
enum class WCriterion { MaxAbs, Rms };
const char* criterion_name(WCriterion c);  // "minimax", "rms"
double criterion_value(const DeviationStats& s, WCriterion c);

struct WSearch {
  double lower = 0.0, upper = 1.0;  // box for w (each w_i for the per-leg model)
  std::vector<OptStage> stages;     // e.g. GN_DIRECT_L then a local refinement
  std::uint64_t seed = 0;
};

// NLopt over w (the model's "model.mass_factor_w" is replaced) or over (w_1, ..., w_nq).
OptResult optimise_common_w(const ValidationMotion& motion, const Machine& model,
                            WCriterion criterion, const WSearch& search);
OptResult optimise_per_leg_w(const ValidationMotion& motion, const Machine& model,
                             WCriterion criterion, const WSearch& search);
// The per-leg problem's parameters w1 .. w_nq in [lower, upper] (for its files), and the w_i of
// a point x of it as the per-leg model takes them.
std::vector<OptParameter> per_leg_w_parameters(int nq, double lower, double upper);
JointVector per_leg_w(const std::vector<double>& x);

// Whether the forces along the motion determine one w per leg: the per-leg model's forces are
// affine in (w_1, ..., w_nq), so their sensitivity S (one column per w_i: the stacked forces at
// w = e_i minus those at w = 0, over samples and legs) has a null direction when a change of the
// w_i leaves every force unchanged, and the per-leg optimum is then one point of a line.
struct PerLegIdentifiability {
  std::vector<double> relative_singular_values;  // S's, over the largest, descending
  int null_directions = 0;                       // those below kNullSingularValue
  std::vector<double> null_direction;  // the last right singular vector (unit, its largest
                                       // component positive), when null_directions > 0
  static constexpr double kNullSingularValue = 1e-9;
};
PerLegIdentifiability per_leg_identifiability(const ValidationMotion& motion, const Machine& model);

// Which value c in [0, 1] of the prototype's parameter `fraction_parameter` (the 3-PRC's
// "prototype.leg_com_fraction"; centroidal inertia kept) makes the common-w optimum equal
// `target_w`: bisection on c to `tolerance`, each step a full optimise_common_w. c is absent
// when w*(0) and w*(1) lie on the same side of the target.
struct ComFractionResult {
  std::optional<double> c;
  double w_star_at_c = 0;  // w* of the prototype with that c (when found)
  double w_star_at_0 = 0, w_star_at_1 = 0;
  int bisections = 0;
  long evaluations = 0;  // of the criterion, over every inner optimisation
};
ComFractionResult com_fraction_for_w(const MachinePtr& prototype,
                                     const std::string& fraction_parameter, const Trajectory& traj,
                                     double rate_hz, const Machine& model, WCriterion criterion,
                                     const WSearch& search, double target_w, double tolerance,
                                     DeviationScale scale = DeviationScale::Instantaneous);

}  // namespace pkmlab
