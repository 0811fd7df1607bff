// Robust inverse dynamics control in task space (paper Eqs. 32-44, after Sciavicco-Siciliano;
// docs/MODEL.md section 5):
//   f_x = M^_x u + H^_x,  H^_x = C^_x x_dot + G^_x                          (Eq. 32)
//   u = x_ddot_d + K_D e_dot + K_P e + r,  e = x_d - x                      (Eq. 38)
//   E = [e; e_dot],  A = [[0, I], [-K_P I, -K_D I]],  B = [0; I]            (Eqs. 39-40)
//   A^T Q + Q A = -P,  P = P_scale I_6                                      (Eq. 41)
//   mu = B^T Q E,  r = rho mu / ||mu|| if ||mu|| > eps, else rho mu / eps   (Eq. 43)
//   rho = (alpha X_M + alpha ||K|| ||E|| + M_M Phi) / (1 - alpha)          (Eqs. 42, 44)
// with ||K|| the spectral norm of K = [K_P I, K_D I] (3 x 6), i.e. sqrt(K_P^2 + K_D^2), and
//   X_M >= ||x_ddot_d||,  alpha >= ||I - M_x^-1 M^_x|| (< 1),  M_M >= ||M_x^-1||,
//   Phi >= ||H^_x - H_x||   (2-norms; M_x, H_x the true plant's). f = J^-T f_x.
#pragma once

#include <optional>
#include <string>

#include "core/analysis/lyapunov.hpp"
#include "core/control.hpp"
#include "core/controllers/context.hpp"
#include "core/controllers/idc.hpp"
#include "core/trajectory.hpp"
#include "core/types.hpp"

namespace pkmlab {

// Uncertainty bounds of Eq. 42. Defaults: the paper's RIDC(1).
struct RidcBounds {
  double X_M = 1.24;    // >= ||x_ddot_d||                    (m/s^2)
  double alpha = 0.85;  // >= ||I - M_x^-1 M^_x||, < 1         (printed "g" in the extraction)
  double M_M = 0.23;    // >= ||M_x^-1||                       (1/kg)
  double Phi = 30.06;   // >= ||H^_x - H_x||                   (N; printed "k")
  // The paper's constants (Section 5.2): variant 1 is RIDC(1); variant 2 (RIDC(2)) raises M_M to
  // 1.38, the rest unchanged. Throws ParameterError ("ridc.variant") for any other variant.
  static RidcBounds paper(int variant);
  // Throws ParameterError ("<prefix>.X_M", ..., "<prefix>.Phi") unless each lies in RidcConfig's
  // declared range (>= 0; alpha < 1).
  void validate(const std::string& prefix = "ridc") const;
};

struct RidcParams {
  IdcGains pd;  // K_P, K_D as for IDC
  RidcBounds bounds = RidcBounds::paper(1);
  double eps = 0.2;       // boundary layer on ||mu||, > 0
  double P_scale = 10.0;  // P = P_scale I_6, > 0
  // Throws ParameterError unless every field lies in RidcConfig's declared range, naming it by its
  // key there ("ridc.omega_n_hz", with the value in Hz; "ridc.zeta", "ridc.alpha", "ridc.eps",
  // ...).
  void validate() const;
};

// The parameters of an [controllers.X] section with type = "ridc": the PD gains, where the
// bounds come from ("paper1", "paper2": the paper's constants; "computed": along the trajectory
// for the actual uncertainty, compute_ridc_bounds), and any bound set by hand.
struct RidcConfig {
  double omega_n_hz = 3.0;
  double zeta = 1.0;
  std::string bounds = "paper1";
  int bound_samples = 2001;
  std::optional<double> X_M, alpha, M_M, Phi;  // override the bounds' values
  double eps = 0.2;
  double P_scale = 10.0;
  template <class V>
  void visit(V&& v) {
    declare_pd_loop(v, omega_n_hz, zeta);
    v.choice("bounds", bounds, {"paper1", "paper2", "computed"});
    v.integer("bound_samples", bound_samples, 2, 1000000);
    v.optional_number("X_M", X_M, Bound::non_negative(1e6).because("X_M >= ||x_ddot_d||"), "m/s^2");
    v.optional_number("alpha", alpha,
                      Bound::non_negative(1.0).upper_open().because(
                          "alpha >= ||I - M_x^-1 M^_x||; at alpha >= 1 rho = (...) / (1 - alpha) "
                          "has no finite value, the robust design is impossible for this "
                          "uncertainty"),
                      "");
    v.optional_number("M_M", M_M, Bound::non_negative(1e6).because("M_M >= ||M_x^-1||"), "1/kg");
    v.optional_number("Phi", Phi, Bound::non_negative(1e9).because("Phi >= ||H^_x - H_x||"), "N");
    // eps: on ||mu||, mu = B^T Q E (m and m/s), so no unit
    v.number("eps", eps, Bound::positive(1e6).because("the boundary layer's width on ||mu||"), "");
    v.number("P_scale", P_scale,
             Bound::positive(1e6).because("P = P_scale I must be positive definite"), "");
  }
  // The controller's parameters: bounds resolved (computed ones from ctx.truth, ctx.model and
  // ctx.trajectory over [0, ctx.t_end]), then the overrides.
  RidcParams resolve(const ControllerContext& ctx) const;
  // The section that builds a controller of `p`: every bound given by value.
  static RidcConfig of(const RidcParams& p);
};

class RobustInverseDynamicsController final : public Controller {
 public:
  using Params = RidcConfig;
  // Solves the Lyapunov equation once here. Throws on bad parameters.
  RobustInverseDynamicsController(MachinePtr model, const RidcParams& params = {});
  RobustInverseDynamicsController(const ControllerContext& ctx, const RidcConfig& c)
      : RobustInverseDynamicsController(ctx.model, c.resolve(ctx)) {}
  // diagnostics: robust_term = r, robust_norm_arg = ||mu||, saturated = (||mu|| > eps).
  JointVector joint_forces(const ControlInput& in, ControllerData& data) const override;
  std::string name() const override { return "ridc"; }
  // The declared fields with the bounds as resolved (effective_params()).
  std::vector<std::pair<std::string, double>> parameters() const override {
    return declared_values(effective_params());
  }
  std::vector<std::pair<std::string, std::string>> parameter_units() const override {
    return declared_units(RidcConfig{});
  }

  // In the boundary layer r = (rho_0 / eps) B^T Q E = g (Q_21 e + Q_22 e'): the fastest pole of
  // e'' + (K_D + g Q_22) e' + (K_P + g Q_21) e = 0.
  std::optional<double> bandwidth_hz(const BandwidthContext& ctx) const override;
  std::string bandwidth_rule() const override;
  std::optional<double> slowest_decay_rate(const BandwidthContext& ctx) const override;

  const RidcParams& params() const { return params_; }
  // The section that builds this controller with every bound resolved.
  RidcConfig effective_params() const;
  // The error state E = [e; e_dot] (2 nv values) and Q (2 nv x 2 nv).
  using ErrorState = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 2 * kMaxDof, 1>;
  const LyapunovMatrix& Q() const { return Q_; }
  double K_norm() const { return K_norm_; }           // ||[K_P I, K_D I]||_2
  double rho(const ErrorState& E) const;              // Eq. 42 at the error state E
  TaskVector robust_term(const ErrorState& E) const;  // Eq. 43 (no side effects)

 private:
  RidcParams params_;
  double kp_, kd_;
  int nv_ = 3;
  LyapunovMatrix Q_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDof, 2 * kMaxDof>
      BtQ_;  // B^T Q: the lower nv rows of Q
  double K_norm_;
  double rho0_, rho1_;  // rho = rho0_ + rho1_ ||E||
};

// The bounds of Eq. 42 evaluated along the desired trajectory, at `samples` equally spaced
// times in [t0, t1] (both ends included), with the state on the trajectory (x = x_d,
// x_dot = x_dot_d):
//   X_M   = max ||x_ddot_d||
//   alpha = max ||I - M^-1 M^_x||   M: the true machine's prototype mass matrix
//   M_M   = max ||M^-1||
//   Phi   = max ||H^ - H||          H^ = C^_x x_dot_d + G^_x (controller), H = h(x_d, x_dot_d)
// (spectral norms). They are maxima over the grid, not guaranteed bounds off the trajectory: the
// closed loop runs near it. Throws ParameterError for samples < 2 or t1 <= t0, KinematicsError if
// the trajectory leaves the workspace, and Error if alpha >= 1: then the controller's model is too
// far from the plant for Eq. 42 to give any bound and the robust design is impossible for that
// uncertainty.
// `truth` and `model` must be machines of one type (the model's simplified model is evaluated at
// the true machine's kinematic state).
RidcBounds compute_ridc_bounds(const Machine& truth, const Machine& model, const Trajectory& traj,
                               double t0, double t1, int samples);

}  // namespace pkmlab
