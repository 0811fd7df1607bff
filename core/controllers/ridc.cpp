#include "core/controllers/ridc.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/analysis/lyapunov.hpp"
#include "core/analysis/poles.hpp"
#include "core/errors.hpp"

namespace pkmlab {

RidcBounds RidcBounds::paper(int variant) {
  if (variant == 1) return {1.24, 0.85, 0.23, 30.06};
  if (variant == 2) return {1.24, 0.85, 1.38, 30.06};
  throw ParameterError("ridc.variant", variant, "the paper's RIDC variants are 1 and 2");
}

void RidcBounds::validate(const std::string& prefix) const {
  RidcConfig c;  // the other fields at their defaults: only the bounds are this struct's
  c.X_M = X_M;
  c.alpha = alpha;
  c.M_M = M_M;
  c.Phi = Phi;
  check_declared(c, prefix);
}

// In declaration order: the PD gains (in Hz), the bounds, eps, P_scale. No rule between fields
// remains beyond their ranges (alpha < 1 is alpha's own, an open end).
void RidcParams::validate() const { check_declared(RidcConfig::of(*this), "ridc"); }

RidcConfig RidcConfig::of(const RidcParams& p) {
  RidcConfig c;
  c.omega_n_hz = p.pd.omega_n / (2 * kPi);
  c.zeta = p.pd.zeta;
  c.X_M = p.bounds.X_M;
  c.alpha = p.bounds.alpha;
  c.M_M = p.bounds.M_M;
  c.Phi = p.bounds.Phi;
  c.eps = p.eps;
  c.P_scale = p.P_scale;
  return c;
}

RidcParams RidcConfig::resolve(const ControllerContext& ctx) const {
  RidcParams p;
  p.pd = IdcGains{2 * kPi * omega_n_hz, zeta};
  if (bounds == "computed") {
    if (!ctx.truth || !ctx.model || ctx.trajectory == nullptr)
      throw Error(
          "ridc: bounds = \"computed\" needs the true machine, the model and the trajectory");
    p.bounds =
        compute_ridc_bounds(*ctx.truth, *ctx.model, *ctx.trajectory, 0.0, ctx.t_end, bound_samples);
  } else if (bounds == "paper1" || bounds == "paper2") {
    p.bounds = RidcBounds::paper(bounds == "paper1" ? 1 : 2);
  } else {
    throw Error("ridc: bounds \"" + bounds + "\" is not paper1, paper2 or computed");
  }
  // Any bound may be overridden by hand.
  if (X_M) p.bounds.X_M = *X_M;
  if (alpha) p.bounds.alpha = *alpha;
  if (M_M) p.bounds.M_M = *M_M;
  if (Phi) p.bounds.Phi = *Phi;
  p.eps = eps;
  p.P_scale = P_scale;
  return p;
}

RobustInverseDynamicsController::RobustInverseDynamicsController(MachinePtr model,
                                                                 const RidcParams& params)
    : Controller(std::move(model), "ridc"),
      params_(params),
      kp_(0),
      kd_(0),
      nv_(Controller::model().nv()),
      Q_(),
      BtQ_(),
      K_norm_(0),
      rho0_(0),
      rho1_(0) {
  params_.validate();
  kp_ = params_.pd.kp();
  kd_ = params_.pd.kd();
  // Eq. 40
  const int n = nv_;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  LyapunovMatrix A = LyapunovMatrix::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n) = I;
  A.bottomLeftCorner(n, n) = -kp_ * I;
  A.bottomRightCorner(n, n) = -kd_ * I;
  // Eq. 41
  Q_ = solve_lyapunov(A, params_.P_scale * LyapunovMatrix::Identity(2 * n, 2 * n));
  BtQ_ = Q_.bottomRows(n);
  // ||K||_2 = sqrt(lambda_max(K K^T)), K = [K_P I, K_D I].
  Eigen::MatrixXd K(n, 2 * n);
  K << kp_ * I, kd_ * I;
  const Eigen::MatrixXd KKt = K * K.transpose();
  K_norm_ = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(KKt).eigenvalues().maxCoeff());
  // Eq. 42: rho = rho0 + rho1 ||E||.
  const RidcBounds& b = params_.bounds;
  rho0_ = (b.alpha * b.X_M + b.M_M * b.Phi) / (1.0 - b.alpha);
  rho1_ = b.alpha * K_norm_ / (1.0 - b.alpha);
}

namespace {

// Eq. 43 on the error state E = (e, e_dot): r = rho(E) / max(||mu||, eps) mu, mu = B^T Q E,
// rho(E) = rho_0 + rho_1 ||E||; ||mu|| into `norm`. In the types of BtQ and E (fixed size for
// 3 and 6 coordinates: for 3, the floating-point operations of the fixed types before the core
// took the machine's size).
template <class BtQType, class EType>
auto robust_law(const BtQType& BtQ, const EType& E, double rho0, double rho1, double eps,
                double& norm) {
  using V = Eigen::Matrix<double, BtQType::RowsAtCompileTime, 1, Eigen::ColMajor,
                          BtQType::MaxRowsAtCompileTime, 1>;
  const V mu = BtQ * E;
  norm = mu.norm();
  return V(((rho0 + rho1 * E.norm()) / (norm > eps ? norm : eps)) * mu);
}

template <int N>
struct ErrorTypes {  // E = (e, e_dot) and B^T Q in Dim<N>
  static constexpr int kN2 = N == Eigen::Dynamic ? Eigen::Dynamic : 2 * N;
  static constexpr int kN2Max = N == Eigen::Dynamic ? 2 * kMaxDof : kN2;
  using State = Eigen::Matrix<double, kN2, 1, Eigen::ColMajor, kN2Max, 1>;
  using Weight = Eigen::Matrix<double, N, kN2, Eigen::ColMajor, Dim<N>::kMax, kN2Max>;
};

}  // namespace

double RobustInverseDynamicsController::rho(const ErrorState& E) const {
  if (E.size() == 6) return rho0_ + rho1_ * Vec6(E).norm();  // fixed-size, as before
  return rho0_ + rho1_ * E.norm();
}

TaskVector RobustInverseDynamicsController::robust_term(const ErrorState& E) const {
  return with_dimension(nv_, [&](auto dim) -> TaskVector {
    using T = ErrorTypes<dim()>;
    const Eigen::Map<const typename T::Weight> BtQ(BtQ_.data(), nv_, 2 * nv_);
    double norm = 0;
    return robust_law(BtQ, typename T::State(E), rho0_, rho1_, params_.eps, norm);
  });
}

JointVector RobustInverseDynamicsController::joint_forces(const ControlInput& in,
                                                          ControllerData& data) const {
  if (in.kin == nullptr) throw Error("ridc: ControlInput::kin is null");
  TaskSpaceDynamics d;
  model().task_space_dynamics(*in.kin, in.xdot, d);
  return with_square_dimension(in.kin->J_inv, [&](auto dim) -> JointVector {
    constexpr int N = dim();
    using T = ErrorTypes<N>;
    using V = typename Dim<N>::Vector;
    const V e = task_space().template difference_as<N>(in.desired.p, in.x);
    const auto xdot = as_dim<N>(in.xdot);
    const V e_dot = as_dim<N>(in.desired.v) - xdot;
    typename T::State E(2 * nv_);
    E << e, e_dot;
    const Eigen::Map<const typename T::Weight> BtQ(BtQ_.data(), nv_, 2 * nv_);  // n x 2n, dense
    double norm = 0;
    const V r = robust_law(BtQ, E, rho0_, rho1_, params_.eps, norm);
    const V u = as_dim<N>(in.desired.a) + kd_ * e_dot + kp_ * e + r;            // Eq. 38
    const V f_x = as_dim<N>(d.M) * u + as_dim<N>(d.C) * xdot + as_dim<N>(d.G);  // Eq. 32
    assign(data.diagnostics.robust_term, r);
    data.diagnostics.robust_norm_arg = norm;
    data.diagnostics.saturated = norm > params_.eps;
    return as_dim<N>(in.kin->J_inv).transpose() * f_x;
  });
}

std::optional<double> RobustInverseDynamicsController::bandwidth_hz(const BandwidthContext&) const {
  // With scalar gains the blocks of Q are q_21 I and q_22 I.
  const RidcParams& p = params_;
  const double g = rho(ErrorState::Zero(2 * nv_)) / p.eps;
  return max_pole(p.pd.kp() + g * Q_(nv_, 0), p.pd.kd() + g * Q_(nv_, nv_)) / (2.0 * kPi);
}

std::optional<double> RobustInverseDynamicsController::slowest_decay_rate(
    const BandwidthContext&) const {
  const RidcParams& p = params_;
  const double g = rho(ErrorState::Zero(2 * nv_)) / p.eps;
  return slowest_decay(p.pd.kp() + g * Q_(nv_, 0), p.pd.kd() + g * Q_(nv_, nv_));
}

std::string RobustInverseDynamicsController::bandwidth_rule() const {
  return "the fastest pole of e'' + (K_D + g Q_22) e' + (K_P + g Q_21) e = 0, g = rho_0 / eps: "
         "the PD loop with the robust term r = g B^T Q E of its boundary layer";
}

RidcConfig RobustInverseDynamicsController::effective_params() const {
  return RidcConfig::of(params_);
}

RidcBounds compute_ridc_bounds(const Machine& truth, const Machine& model, const Trajectory& traj,
                               double t0, double t1, int samples) {
  require_same_type(truth, model, "compute_ridc_bounds");
  if (samples < 2) throw ParameterError("ridc.bounds.samples", samples, "need at least 2");
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(t1 > t0))
    throw ParameterError("ridc.bounds.t1", t1, "the time span [t0, t1] must be non-empty");
  RidcBounds b{0.0, 0.0, 0.0, 0.0};
  double t_alpha = t0;
  const auto s = truth.create_state();
  for (int k = 0; k < samples; ++k) {
    const double t = t0 + (t1 - t0) * static_cast<double>(k) / static_cast<double>(samples - 1);
    const TrajectoryPoint pt = traj.sample(t);
    truth.kinematics(pt.p, *s);
    RigidBodyDynamics rb;
    truth.prototype_dynamics(*s, pt.v, rb);
    TaskSpaceDynamics hat;
    model.task_space_dynamics(*s, pt.v, hat);
    // In Dim<N> (Eigen's fixed-size arithmetic for 3 coordinates, the digits of the 3-DOF
    // machines' bounds; off the hot path, so of fixed capacity for 6).
    with_dimension_3(rb.M.rows(), [&](auto n) {
      constexpr int N = n();
      using Matrix = typename Dim<N>::Matrix;
      // (Square: a dynamic-size SVD needs no QR preconditioner, whose code is most of its own.)
      using Svd = std::conditional_t<N == Eigen::Dynamic,
                                     Eigen::JacobiSVD<Matrix, Eigen::NoQRPreconditioner>,
                                     Eigen::JacobiSVD<Matrix>>;
      const Matrix M_inv = inverse_of(rb.M);  // (for 3: Mat3's inverse, as before)
      const double alpha =
          Svd(Matrix::Identity(M_inv.rows(), M_inv.cols()) - M_inv * as_dim<N>(hat.M))
              .singularValues()(0);
      b.X_M = std::max(b.X_M, as_dim<N>(pt.a).norm());
      if (alpha > b.alpha) {
        b.alpha = alpha;
        t_alpha = t;
      }
      b.M_M = std::max(b.M_M, Svd(M_inv).singularValues()(0));
      b.Phi = std::max(
          b.Phi, (as_dim<N>(hat.C) * as_dim<N>(pt.v) + as_dim<N>(hat.G) - as_dim<N>(rb.h)).norm());
    });
  }
  if (!(b.alpha < 1.0))
    throw Error("compute_ridc_bounds: alpha = max ||I - M^-1 M^_x|| = " +
                ParameterError::format_value(b.alpha) +
                " >= 1 (at t = " + ParameterError::format_value(t_alpha) +
                " s): the controller's model is too far from the plant, the robust design of "
                "Eq. 42 is impossible for this uncertainty");
  return b;
}

}  // namespace pkmlab
