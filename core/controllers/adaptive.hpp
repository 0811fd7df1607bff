// Slotine-Li adaptive control in task space on the simplified model's regressor (J.-J. E.
// Slotine and W. Li, "On the adaptive control of robot manipulators", IJRR 6(3), 1987;
// docs/MODEL.md section 8.1), the adaptive rival of PBRC on the same Y and theta:
//   v = x_dot_d + Lambda e,  a = x_ddot_d + Lambda e_dot,  r = e_dot + Lambda e,  e = x_d - x
//   f_x = Y(x, x_dot, a, v) theta^ + K r,     f = J^-T f_x
//   theta^' = Gamma Y^T r  [- sigma (theta^ - theta_0)  |  - nu ||r|| (theta^ - theta_0)]
// with theta^ the controller's states (state_size() = the length of theta, theta^(0) = theta_0,
// the controller model's theta), Gamma = gamma diag(theta_0,j^2) (gamma in 1/J: theta^_j /
// theta_0,j then moves at gamma theta_0,j Y_j^T r, the same for parameters of any unit) or gamma I,
// and a projection onto the box [box_lower, box_upper] x theta_0 (component by component: a rate
// that would leave the box at its face is set to zero; Gamma is diagonal, so the projection keeps
// V' <= -r^T K r), which keeps every lumped mass positive. With gamma = 0 the law is PBRC with
// d = 0 (Eq. 47). The forced response holds theta^ at theta_0 during its lead
// (hold_states_in_forced_lead) and adapts from t = 0 as the run does.
#pragma once

#include <optional>
#include <string>

#include "core/control.hpp"
#include "core/controllers/context.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/types.hpp"

namespace pkmlab {

struct AdaptiveParams {
  double K = 150;       // gain on r (N s/m), > 0 (PBRC's)
  double Lambda = 200;  // 1/s, > 0
  double gamma = 0.02;  // adaptation gain, >= 0 (0: no adaptation, PBRC with d = 0)
  // "theta0": Gamma = gamma diag(theta_0,j^2), gamma in 1/J; "identity": Gamma = gamma I;
  // "regressor": Gamma = gamma K diag(R)^-1 with R_jj the mean of ||Y_j||^2 along the desired
  // motion (Y at x_d, a = x_ddot_d, v = x_dot_d; 201 points of [0, t_end]), gamma in 1/s: each
  // parameter then converges at about gamma where it is excited alone (docs/MODEL.md 8.1).
  std::string gamma_scaling = "theta0";
  // The projection's box, in multiples of theta_0 ("box"), or none ("none").
  std::string projection = "box";
  double box_lower = 0.2;  // x theta_0, > 0
  double box_upper = 5.0;  // x theta_0, > box_lower
  // Robustness modifications, a leak towards theta_0: "none", "sigma" (- sigma (theta^ - theta_0),
  // sigma in 1/s) or "e" (- nu ||r|| (theta^ - theta_0), nu in 1/m, r in m/s).
  std::string modification = "none";
  double sigma = 0.0;  // 1/s
  double nu = 0.0;     // 1/m
  // A machine with orientation: the gain on r's rotations (N m s/rad), PBRC's rule when unset
  // (unused without rotations).
  std::optional<double> K_rotation;
  // Throws ParameterError naming the field ("adaptive.K", ...).
  void validate() const;
  template <class V>
  void visit(V&& v) {
    v.number("K", K, Bound::positive(1e7), "N s/m");
    v.number("Lambda", Lambda, Bound::positive(1e5), "1/s");
    v.number("gamma", gamma, Bound::non_negative(1e6), "");
    v.choice("gamma_scaling", gamma_scaling, {"theta0", "identity", "regressor"});
    v.choice("projection", projection, {"box", "none"});
    v.number("box_lower", box_lower, Bound::positive(1.0), "");
    v.number("box_upper", box_upper, Bound{1.0, 1e3, false}, "");
    v.choice("modification", modification, {"none", "sigma", "e"});
    v.number("sigma", sigma, Bound::non_negative(1e4), "1/s");
    v.number("nu", nu, Bound::non_negative(1e6), "1/m");
    v.optional_number("K_rotation", K_rotation, Bound::positive(1e7), "N m s/rad");
  }
};

class AdaptiveController final : public Controller {
 public:
  using Params = AdaptiveParams;
  // Throws on bad parameters (and a zero component of theta_0 with the box projection). The
  // "regressor" scaling needs the desired motion: the context's constructor.
  AdaptiveController(MachinePtr model, const AdaptiveParams& params = {})
      : AdaptiveController(std::move(model), params, nullptr, 0.0) {}
  AdaptiveController(const ControllerContext& ctx, const AdaptiveParams& p)
      : AdaptiveController(ctx.model, p, ctx.trajectory, ctx.t_end) {}
  // in.z: theta^ (theta_0 when null); in.zdot (when not null): theta^'. diagnostics:
  // robust_term = theta^ - theta_0 (first three), robust_norm_arg = ||Y^T r||.
  JointVector joint_forces(const ControlInput& in, ControllerData& data) const override;
  std::string name() const override { return "adaptive"; }
  std::vector<std::pair<std::string, double>> parameters() const override;
  // The declared fields' units (Gamma_j's depends on gamma_scaling: none listed).
  std::vector<std::pair<std::string, std::string>> parameter_units() const override {
    return declared_units(params_);
  }
  // The loop with theta^ frozen: PBRC's with d = 0 (poles -Lambda and those of M^-1 (C + K)).
  std::optional<double> bandwidth_hz(const BandwidthContext& ctx) const override {
    return frozen_.bandwidth_hz(ctx);
  }
  std::string bandwidth_rule() const override;
  std::optional<double> slowest_decay_rate(const BandwidthContext& ctx) const override {
    return frozen_.slowest_decay_rate(ctx);
  }
  int state_size() const override { return static_cast<int>(theta0_.size()); }
  void initial_state(double* z) const override;
  bool hold_states_in_forced_lead() const override { return true; }

  const AdaptiveParams& params() const { return params_; }
  // The parameters in use: with rotations, K_rotation as the law uses it.
  AdaptiveParams effective_params() const;
  const ParamVector& theta0() const { return theta0_; }
  const ParamVector& gamma_diagonal() const { return gamma_; }  // Gamma = diag(this)
  const ParamVector& lower() const { return lo_; }              // the projection's box
  const ParamVector& upper() const { return hi_; }
  bool projects() const { return params_.projection == "box"; }

 private:
  AdaptiveController(MachinePtr model, const AdaptiveParams& params, const Trajectory* trajectory,
                     double t_end);
  AdaptiveParams params_;
  ParamVector theta0_, gamma_, lo_, hi_;
  PassivityBasedRobustController frozen_;  // the same gains, d = 0: the bandwidth rules
};

}  // namespace pkmlab
