// Tuning a controller's gains by NLopt: every evaluation is a full closed-loop tracking run of
// Eq. 21 (with its forced response, for t_s), under the constraints a machine imposes:
//
// 1. Loop bandwidth at most bandwidth_fraction x the structural resonance (0.5 x 6 Hz). The
//    bandwidth is the fastest pole (largest |eigenvalue|) of the controller's error loop,
//    linearised with the model exact and the robust terms in their boundary layers, where they
//    are linear gains (an eps -> 0 would otherwise hide an unbounded gain):
//    - IDC:  e'' + K_D e' + K_P e = 0: omega_n for zeta <= 1, the paper's rule (Section 4.2);
//            omega_n (zeta + sqrt(zeta^2 - 1)) for an overdamped loop;
//    - RIDC: r = g B^T Q E, g = rho_0 / eps (rho_0 = rho at E = 0), adds g Q_21 to K_P and g Q_22
//            to K_D;
//    - PBRC: M r' + (C + K_eff) r = 0 and r = e' + Lambda e, with the robust term
//            Y dtheta = (d / eps) Y Y^T r in the boundary layer: K_eff = K I + (d / eps) Y Y^T.
//            The poles are -Lambda and those of -M^-1 (C + K_eff): the bandwidth is
//            max(Lambda, max_t |eig(M^-1 (C + K_eff))|) along Eq. 21 (M, C, Y of the
//            controller's model at the desired state). At Lambda = K/m = 2 pi 3 Hz (d = 0) PBRC's
//            loop is IDC's at the paper's gains (omega_n = 2 pi 3 Hz, zeta = 1).
//    - PD+G: M e'' + K_d e' + K_p e = 0 along Eq. 21.
//    (bandwidth_enforced = false records it without constraining it.)
// 2. Peak actuator force of the run, max_{t,i} |f_i|, at most force_limit_N.
// 3. The closed loop must not fail (a failed run is infeasible, with a penalty objective).
// Constraints are normalised: c = value / limit - 1 <= 0.
//
// Objective (minimised): J = m / m_ref + ts_weight t_s / t_s,ref, with m the chosen Table-2
// metric (default e_max, over t >= t_s) and the reference the paper's gains (so J_ref =
// 1 + ts_weight). A loop that does not settle within the run counts t_s = t_end. On a machine
// with orientation the rotations' metric enters beside the translations', each normalised by
// the reference's: J = m / m_ref + rotation_weight m_rot / m_rot,ref + ts_weight t_s / t_s,ref
// (J_ref = 1 + rotation_weight + ts_weight).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/analysis/metrics.hpp"
#include "core/control.hpp"
#include "core/plant.hpp"
#include "core/trajectory.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/scenario.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

struct MachineLimits {
  double structural_resonance_hz = 6.0;
  double bandwidth_fraction = 0.5;
  double force_limit_N = 60.0;
  int bandwidth_samples = 201;  // points of Eq. 21 over which PBRC's / PD's maxima are taken
  bool bandwidth_enforced = true;
  // The sampled-data margin as a constraint (solvers/sampled_margin.hpp): the spectral radius of
  // the loop's one-period map at most radius_limit (1 - margin_min) (sampled-data control only).
  bool margin_enforced = false;
  double margin_min = 0.0;
  double constraint_tol = 1e-9;  // c <= tol counts as met (a limit hit exactly, up to rounding)
  double bandwidth_limit_hz() const { return bandwidth_fraction * structural_resonance_hz; }
};

struct GainObjective {
  std::string metric = "e_max";  // "e_max" | "e_tol" | "edot_max" | "edot_tol"
  double ts_weight = 0.1;        // >= 0
  double rotation_weight = 1.0;  // >= 0; used on a machine with orientation only
  double failure_penalty = 1e3;  // J of a failed closed loop (J_ref = 1 + ts_weight)
};
double metric_value(const ErrorExtrema& m, const std::string& metric);  // SI

// One closed-loop evaluation of a controller.
struct GainEvaluation {
  std::vector<double> x;  // the parameters (physical units)
  bool ok = false;
  std::string failure_kind, failure_message;
  // The loop's stability verdict (analysis/stability.hpp): a limit cycle or a divergence is never
  // feasible (constraint closed_loop_failed), whatever its metrics.
  StabilityVerdict stability;
  SampledMargin margin;
  bool stable() const {
    return stability.verdict != Verdict::LimitCycle && stability.verdict != Verdict::Diverged;
  }
  std::optional<Table2Metrics> metrics;
  double peak_force_N = 0;
  // omega_b / (2 pi) as defined above, by the controller's own rule (Controller::bandwidth_hz);
  // none for a controller without a rule (then the bandwidth limit must be off).
  std::optional<double> bandwidth_hz;
  double t_s_used = 0;  // t_s, or t_end when not settled
  double objective = 0;
  std::vector<double> constraints;  // as constraint_names()
};

// A parameter that the controller's section does not know (a misspelt key).
class UnknownGainParameter : public Error {
 public:
  UnknownGainParameter(const std::string& what, std::string key)
      : Error(what), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

struct GainParameter {
  std::string key;  // a numeric key of the controller's TOML section, e.g. "K", "omega_n_hz"
  double lower = 0, upper = 1;
  bool log_scale = false;
};

// The study of one controller: its section (the paper's gains, the reference), the parameters
// searched, the objective and the limits.
class GainStudy {
 public:
  // `section` is the base controller section whose keys the parameters override. Builds the
  // reference controller and a controller at the lower bounds, so that bad keys are refused
  // here, and runs the reference closed loop. Throws ConfigError / ParameterError naming the
  // field, UnknownGainParameter for a key the controller does not have.
  GainStudy(const SimulationConfig& cfg, const TomlTable& section, double uncertainty_factor,
            std::vector<GainParameter> parameters, GainObjective objective, MachineLimits limits);

  const std::vector<GainParameter>& parameters() const { return params_; }
  // The paper's gains: the base section's values of the parameters, or, for an optional key the
  // section leaves unset, the value the controller derives (ControllerSpec::effective).
  const std::vector<std::optional<double>>& reference_values() const { return ref_values_; }
  const GainEvaluation& reference() const { return reference_; }
  const GainObjective& objective() const { return objective_; }
  const MachineLimits& limits() const { return limits_; }
  std::string controller_type() const { return type_; }
  // How the reference is named in words: "paper's gains" (the default), "rule's gains".
  void set_reference_label(std::string label) { ref_label_ = std::move(label); }
  const std::string& reference_label() const { return ref_label_; }
  std::string bandwidth_rule_text() const { return rule_; }

  // A controller with the parameters set to x (physical units).
  std::unique_ptr<Controller> make(const std::vector<double>& x) const;
  // A full closed-loop evaluation at x (reference: x = nullopt, the base section as is).
  GainEvaluation evaluate(const std::optional<std::vector<double>>& x);

  // Every constraint within limits().constraint_tol.
  bool feasible(const GainEvaluation& e) const;
  // Whether and why `best` improves on the paper's gains (reference()), in words with numbers:
  // names the violated limits when the paper's gains are infeasible.
  std::string verdict(const GainEvaluation& best) const;

  // The NLopt problem; its evaluations are appended to evaluations() in order.
  OptProblem problem();
  const std::vector<GainEvaluation>& evaluations() const { return evals_; }

  // "bandwidth" (when enforced), "peak_force", "closed_loop_failed".
  std::vector<std::string> constraint_names() const;

 private:
  std::unique_ptr<Controller> build(const std::optional<std::vector<double>>& x) const;
  // Where the bandwidth rule is evaluated: the scenario's trajectory and duration.
  BandwidthContext bandwidth_context() const {
    return {&scenario_.trajectory(), scenario_.options().t_end, limits_.bandwidth_samples};
  }
  Scenario scenario_;
  ControllerContext ctx_;
  TomlTable section_;
  ControllerSpec spec_;
  std::string name_, type_, rule_;
  std::string ref_label_ = "paper's gains";
  // "paper's" of "paper's gains": the possessive alone.
  std::string owner_label() const { return ref_label_.substr(0, ref_label_.rfind(' ')); }
  std::vector<GainParameter> params_;
  std::vector<std::optional<double>> ref_values_;
  GainObjective objective_;
  MachineLimits limits_;
  ClosedLoopSimulator sim_;
  GainEvaluation reference_;
  double ref_metric_ = 0, ref_ts_ = 0;
  std::optional<double> ref_rotation_;  // the reference's rotation metric (rad), with orientation
  std::vector<GainEvaluation> evals_;
};

}  // namespace pkmlab
