// Identification of the simplified model's parameters theta on its regressor (docs/MODEL.md
// section 8.2): joint forces f = J^-T Y(x, x_dot, x_ddot, x_dot) theta stacked over samples,
// (weighted) least squares, the stacked regressor's condition number, the estimates' standard
// deviations, and the base parameters by QR with column pivoting (W. Khalil, E. Dombre,
// "Modeling, identification and control of robots", 2002, ch. 12; M. Gautier, "Numerical
// calculation of the base inertial parameters of robots", ICRA 1990). The velocities and
// accelerations come from sampled positions through a zero-phase Savitzky-Golay filter
// (A. Savitzky, M. J. E. Golay, Analytical Chemistry 36(8), 1964): a least-squares polynomial
// over a centred window, differentiated at its centre.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/machine.hpp"
#include "core/random_streams.hpp"
#include "core/trajectory.hpp"
#include "core/types.hpp"

namespace pkmlab {

// One sample of identification data: the platform's motion (the pose, npose values; the
// velocity and acceleration, nv: the twist and its rate with orientation) and the joint forces
// (nq), sized by the machine that measured it.
struct IdentificationSample {
  double t = 0;
  TaskPose x;
  TaskVector xdot, xddot;
  JointVector f;  // joint forces (N or N m)
};

// Which regressor: the simplified (lumped) model's Y (Machine::regressor, theta) or the rigid-body
// prototype's base-parameter regressor Y_b (Machine::prototype_regressor, prototype_base_theta).
enum class RegressorKind { Lumped, Prototype };

// The stacked joint-space regressor (nq rows per sample: J^-T Y at the sample) and the stacked
// forces, of `model` (its geometry and w; the regressor does not depend on the masses). Throws
// KinematicsError where a sample is unreachable or singular.
void stacked_regressor(const Machine& model, const std::vector<IdentificationSample>& data,
                       Eigen::MatrixXd& Phi, Eigen::VectorXd& y,
                       RegressorKind kind = RegressorKind::Lumped);

// 2-norm condition number sigma_max / sigma_min (infinity for a rank-deficient matrix).
double condition_number(const Eigen::MatrixXd& A);

// The base parameters: the numerical rank of Phi (QR with column pivoting, |R_kk| >
// tol |R_11|), the independent columns (in pivot order) and the combinations
// theta_base = theta_indep + beta theta_dep that alone are identifiable.
struct BaseParameters {
  int rank = 0;
  std::vector<int> independent, dependent;  // column indices
  Eigen::MatrixXd beta;                     // rank x (p - rank)
  std::vector<double> abs_r_diagonal;       // |R_kk| in pivot order
};
BaseParameters base_parameters(const Eigen::MatrixXd& Phi, double tol = 1e-8);

struct LeastSquaresResult {
  Eigen::VectorXd theta;        // length p; the base estimate, the dependent parameters 0
  Eigen::VectorXd std_dev;      // standard deviations (independent parameters; dependent: 0)
  Eigen::MatrixXd covariance;   // p x p (zero rows/columns for the dependent)
  double sigma2 = 0;            // residual variance of the weighted rows, RSS / (m - rank)
  double residual_rms = 0;      // RMS of the unweighted residual y - Phi theta
  double condition = 0;         // cond of the weighted Phi
  double condition_scaled = 0;  // cond of the weighted Phi with unit-norm columns
  BaseParameters base;
};
// min sum_k w_k (y_k - Phi_k theta)^2 (w empty: all 1; else w_k > 0, one per row): QR of
// diag(sqrt w) Phi on the independent columns. Throws Error for mismatched sizes, a non-positive
// weight, fewer rows than parameters, or a zero rank.
LeastSquaresResult weighted_least_squares(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& y,
                                          const Eigen::VectorXd& w = {}, double rank_tol = 1e-8);

// The covariance of the (weighted) least-squares estimate theta = (A^T A)^-1 A^T b (A = diag(sqrt
// w) Phi, b = diag(sqrt w) y, w empty: all 1) when the residuals are correlated across samples (a
// zero-phase filter of 2 h + 1 taps correlates them up to 2 h apart): the sandwich
// (A^T A)^-1 S (A^T A)^-1 with S = sum over sample pairs of k(|i - j| / (max_lag + 1)) g_i g_j^T,
// g_i = A_i^T e_i the sample's (`rows_per_sample` rows: the machine's nq) score from the weighted
// residuals e, and k the Parzen kernel (a long-run covariance that is positive semi-definite; Andrews 1991).
// max_lag = 0 is the heteroscedasticity-robust (White) covariance. Needs full column rank.
Eigen::MatrixXd correlated_covariance(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& residual,
                                      const Eigen::VectorXd& w, int max_lag,
                                      int rows_per_sample = 3);

// The physical-consistency checks of identified base parameters (docs/MODEL.md section 8.2): each
// value, its bound, the margin (value - bound, positive when it holds) and the margin in standard
// deviations of the estimate (linearised through the covariance; infinite for a zero one). In
// order: bounds.positive, the single distal link's four checks (when the machine has them,
// BaseParameterBounds::has_link), then bounds.bounds (value g^T theta + g0 + sum_j q_j theta_j^2,
// bound 0, its gradient at the estimate for the standard deviation).
struct ConsistencyCheck {
  std::string name;  // "theta_b[0] > 0", "c >= 0", "c <= 1", "Delta I <= 0", ...
  double value = 0, bound = 0, margin = 0, margin_sd = 0;
  bool pass = false;
};
std::vector<ConsistencyCheck> base_consistency(const BaseParameterBounds& bounds,
                                               const std::vector<std::string>& names,
                                               const Eigen::VectorXd& theta,
                                               const Eigen::MatrixXd& covariance);

// Savitzky-Golay coefficients of the derivative `deriv` (0, 1, 2) at the centre of a window of
// 2 half + 1 samples, polynomial order `order` (deriv <= order < 2 half + 1), unit spacing:
// y^(deriv)(t_k) ~ sum_j c_j y_{k+j-half} / dt^deriv. Throws Error for bad sizes.
Eigen::VectorXd savitzky_golay_coefficients(int half, int order, int deriv);

// The zero-phase filter applied to a sampled signal (spacing dt): value, first and second
// derivative at the samples half .. n - half - 1 (the ends, where the window does not fit, are
// dropped: the outputs have n - 2 half samples). Throws Error when n < 2 half + 1.
struct FilteredSignal {
  std::vector<double> y, dy, ddy;
};
FilteredSignal savitzky_golay(const std::vector<double>& y, double dt, int half, int order);

// ---- data: a machine driven along a trajectory, measured as a joint controller would be
enum class ForceSource { Prototype, Simplified };  // the rigid-body prototype, or the model

struct MeasurementOptions {
  double rate_hz = 1000.0;  // samples t_k = t_from + k / rate on [t_from, t_to]
  double t_from = 0.0, t_to = 2.0;
  ForceSource forces = ForceSource::Prototype;
  bool exact_derivatives = false;  // true: x, x_dot, x_ddot from the trajectory itself
  // Joint encoders: white noise (standard deviation, joint units) then rounding to the quantum
  // (0: none); forces: white noise (N or N m). Counter-based streams keyed by (seed, purpose,
  // sample): purposes kStreamJointNoise, kStreamForceNoise.
  double q_noise = 0.0, q_quantum = 0.0, f_noise = 0.0;
  std::uint64_t seed = 0;
  // The zero-phase Savitzky-Golay filter (window 2 half + 1, polynomial order): q -> q, q_dot,
  // q_ddot; x = FK(q), x_dot = J^-1 q_dot, x_ddot = J^-1 (q_ddot - J_dot x_dot); the forces are
  // smoothed by the same filter (deriv 0), so both keep one (zero) phase. The ends (half samples
  // each) are dropped.
  int sg_half = 12, sg_order = 4;
};
inline constexpr std::uint64_t kStreamJointNoise = random_stream("identification.joint_noise");
inline constexpr std::uint64_t kStreamForceNoise = random_stream("identification.force_noise");

// The samples. Throws KinematicsError where the trajectory leaves the workspace, Error for bad
// options.
std::vector<IdentificationSample> measure_motion(const Machine& truth, const Trajectory& traj,
                                                 const MeasurementOptions& o);

// ---- what the estimate says about w (the lumped model's mass distribution factor)
// The model's "model.mass_factor_w" family: theta_eff(w), the parameters that the regressor of
// `model` (at its own w0) gives for the simplified model of `truth` at w, by least squares on
// the data's motion; exact when the regressor's dependence on w is a column scaling (the
// 3-PRC's kappa = w) or none (the Delta's). Its forces are affine in w.
struct WFamily {
  Eigen::VectorXd theta_at_0, theta_at_1;  // theta_eff(0), theta_eff(1)
  double affinity_error = 0;  // max |f(1/2) - (f(0) + f(1)) / 2| / max |f|, over the data
};
WFamily w_family(const Machine& model, const Machine& truth,
                 const std::vector<IdentificationSample>& data);
// The w whose simplified model (true masses) fits the data's forces best in weighted least
// squares (weights as in weighted_least_squares, one per joint force: nq per sample), in closed
// form since the forces are affine in w.
double best_fit_w(const Machine& truth, const std::vector<IdentificationSample>& data,
                  const Eigen::VectorXd& w = {});

}  // namespace pkmlab
