// Robust inverse dynamics control in task space (paper Eqs. 32-44, after Sciavicco-Siciliano;
// MODEL.md section 5):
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

#include <string>

#include "core/control.hpp"
#include "core/controllers/idc.hpp"
#include "core/rigid_body_model.hpp"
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
  // Throws ParameterError ("<prefix>.X_M", ...) unless finite, >= 0, and alpha < 1.
  void validate(const std::string& prefix = "ridc.bounds") const;
};

struct RidcParams {
  IdcGains pd;  // K_P, K_D as for IDC
  RidcBounds bounds = RidcBounds::paper(1);
  double eps = 0.2;       // boundary layer on ||mu||, > 0
  double P_scale = 10.0;  // P = P_scale I_6, > 0
  // Throws ParameterError naming the field ("ridc.eps", "ridc.bounds.alpha", "ridc.pd.zeta", ...).
  void validate() const;
};

class RobustInverseDynamicsController final : public Controller {
 public:
  // Solves the Lyapunov equation once here. cm.geom must outlive the controller.
  RobustInverseDynamicsController(const ControllerModel& cm, const RidcParams& params = {});
  Vec3 joint_forces(const ControlInput& in) override;
  std::string name() const override { return "ridc"; }
  // robust_term = r, robust_norm_arg = ||mu||, saturated = (||mu|| > eps).
  ControlDiagnostics diagnostics() const override { return diag_; }
  std::vector<std::pair<std::string, double>> parameters() const override {
    const RidcBounds& b = params_.bounds;
    return {{"omega_n", params_.pd.omega_n},
            {"zeta", params_.pd.zeta},
            {"X_M", b.X_M},
            {"alpha", b.alpha},
            {"M_M", b.M_M},
            {"Phi", b.Phi},
            {"eps", params_.eps},
            {"P_scale", params_.P_scale}};
  }

  const RidcParams& params() const { return params_; }
  const Mat6& Q() const { return Q_; }
  double K_norm() const { return K_norm_; }  // ||[K_P I, K_D I]||_2
  double rho(const Vec6& E) const;           // Eq. 42 at the error state E = [e; e_dot]
  Vec3 robust_term(const Vec6& E) const;     // Eq. 43 (no side effects)

 private:
  ControllerModel cm_;
  RidcParams params_;
  double kp_, kd_;
  Mat6 Q_;
  Eigen::Matrix<double, 3, 6> BtQ_;  // B^T Q: the lower three rows of Q
  double K_norm_;
  double rho0_, rho1_;  // rho = rho0_ + rho1_ ||E||
  ControlDiagnostics diag_;
};

// The bounds of Eq. 42 evaluated along the desired trajectory, at `samples` equally spaced
// times in [t0, t1] (both ends included), with the state on the trajectory (x = x_d,
// x_dot = x_dot_d):
//   X_M   = max ||x_ddot_d||
//   alpha = max ||I - M^-1 M^_x||   M: plant_true's mass matrix (rigid_body_dynamics)
//   M_M   = max ||M^-1||
//   Phi   = max ||H^ - H||          H^ = C^_x x_dot_d + G^_x (controller), H = h(x_d, x_dot_d)
// (spectral norms). They are maxima over the grid, not guaranteed bounds off the trajectory: the
// closed loop runs near it. Throws ParameterError for samples < 2 or t1 <= t0, KinematicsError if
// the trajectory leaves the workspace, and Error if alpha >= 1: then the controller's model is too
// far from the plant for Eq. 42 to give any bound and the robust design is impossible for that
// uncertainty.
RidcBounds compute_ridc_bounds(const Geometry& geom, const RigidBodyModel& plant_true,
                               const ControllerModel& ctrl, const Trajectory& traj, double t0,
                               double t1, int samples);

}  // namespace pkmlab
