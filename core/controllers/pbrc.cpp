#include "core/controllers/pbrc.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/analysis/poles.hpp"
#include "core/controllers/sliding_reference.hpp"
#include "core/errors.hpp"

namespace pkmlab {

void PbrcParams::validate() const { check_declared(*this, "pbrc"); }

double rotational_gain(const Machine& model, double K, const std::optional<double>& K_rotation) {
  const int r = model.task_space().rotations_from();
  if (r < 0) return 0.0;
  if (K_rotation) return *K_rotation;
  const auto s = model.create_state();
  model.kinematics(model.home(), *s);
  TaskSpaceDynamics d;
  model.task_space_dynamics(*s, TaskVector::Zero(model.nv()), d);
  const double m_t = d.M.topLeftCorner(r, r).trace(), m_r = d.M.block(r, r, 3, 3).trace();
  return K * (m_r / 3.0) / (m_t / r);
}

PassivityBasedRobustController::PassivityBasedRobustController(MachinePtr model,
                                                               const PbrcParams& params)
    : Controller(std::move(model), "pbrc"), params_(params) {
  params_.validate();
  theta0_ = this->model().theta();
  rotations_from_ = this->model().task_space().rotations_from();
  K_rotation_ = rotational_gain(this->model(), params_.K, params_.K_rotation);
}

namespace {

// Eqs. 50-57 on a regressor Y and theta_0 (fixed 3 columns for the machines here, else of fixed
// capacity: no allocation either way).
template <class YType, class ThetaType, class RType>
auto pbrc_law(const YType& Y, const ThetaType& theta0, const RType& r, const PbrcParams& p,
              double K_rotation, int rotations_from, ControlDiagnostics& diag) {
  using Result = Eigen::Matrix<double, YType::RowsAtCompileTime, 1, Eigen::ColMajor,
                               YType::MaxRowsAtCompileTime, 1>;  // Y's rows: Vec3 for a Mat3
  ThetaType xi;
  double n = 0;
  if constexpr (ThetaType::SizeAtCompileTime != Eigen::Dynamic) {
    xi = Y.transpose() * r;
    n = xi.norm();
  } else {  // element by element: no packet reads past the size
    xi = ThetaType::Zero(Y.cols());
    double n2 = 0;
    for (Eigen::Index j = 0; j < Y.cols(); ++j) {
      xi(j) = Y.col(j).dot(r);
      n2 += xi(j) * xi(j);
    }
    n = std::sqrt(n2);
  }
  const bool saturated = n > p.eps;
  const ThetaType dtheta = (p.d / (saturated ? n : p.eps)) * xi;  // Eqs. 55-57
  diag.robust_term.setZero(r.size());
  for (int i = 0; i < std::min<int>(static_cast<int>(r.size()), static_cast<int>(dtheta.size()));
       ++i)
    diag.robust_term(i) = dtheta(i);
  diag.robust_norm_arg = n;
  diag.saturated = saturated;
  const RType Kr = gain_times(r, p.K, K_rotation, rotations_from);
  return Result(Y * (theta0 + dtheta) + Kr);  // Eqs. 51-52
}

// K_eff = K I + (d / eps) Y Y^T (with rotations, K_rotation on their diagonal).
// Evaluated in Y's own row type (fixed 3 x 3 for a Mat3: the floating-point operations of the
// fixed types).
template <class YType>
TaskMatrix k_eff(const YType& Y, const PbrcParams& p, double K_rotation, int rotations_from) {
  constexpr int R = YType::RowsAtCompileTime, RMax = YType::MaxRowsAtCompileTime;
  using Square = Eigen::Matrix<double, R, R, Eigen::ColMajor, RMax, RMax>;
  const auto n = Y.rows();
  Square K = p.K * Square::Identity(n, n) + (p.d / p.eps) * Y * Y.transpose();
  if (rotations_from >= 0)
    for (Eigen::Index i = rotations_from; i < rotations_from + 3; ++i) K(i, i) += K_rotation - p.K;
  return K;
}
// The fixed 3 x 3 regressor of the machines here, else Y as it is.
TaskMatrix k_eff_of(const Regressor& Y, const PbrcParams& p, double K_rotation,
                    int rotations_from) {
  return Y.rows() == 3 && Y.cols() == 3 ? k_eff(Mat3(Y), p, K_rotation, rotations_from)
                                        : k_eff(Y, p, K_rotation, rotations_from);
}

}  // namespace

JointVector PassivityBasedRobustController::joint_forces(const ControlInput& in,
                                                         ControllerData& data) const {
  if (in.kin == nullptr) throw Error("pbrc: ControlInput::kin is null");
  // In Dim<N> (fixed size for 3 and 6 coordinates; the law on a fixed 3 x 3 regressor).
  return with_sliding_reference(*this, in, params_.Lambda, [&](const auto& ref) -> JointVector {
    constexpr int N = std::decay_t<decltype(ref)>::kN;
    typename Dim<N>::Vector f_x;
    if constexpr (N == 3) {
      if (ref.Y.cols() == 3) {
        f_x = pbrc_law(Mat3(ref.Y), Vec3(theta0_), ref.r, params_, K_rotation_, rotations_from_,
                       data.diagnostics);
        return as_dim<N>(in.kin->J_inv).transpose() * f_x;
      }
    }
    f_x = pbrc_law(ref.Y, theta0_, ref.r, params_, K_rotation_, rotations_from_,
                   data.diagnostics);
    return as_dim<N>(in.kin->J_inv).transpose() * f_x;
  });
}

std::optional<double> PassivityBasedRobustController::bandwidth_hz(
    const BandwidthContext& ctx) const {
  const PbrcParams& p = params_;
  const Machine& m = model();
  const double fastest = max_along(m, ctx, [&](const KinematicState& s, const TrajectoryPoint& pt) {
    TaskSpaceDynamics d;
    m.task_space_dynamics(s, pt.v, d);
    Regressor Y;
    m.regressor(s, pt.v, pt.a, pt.v, Y);
    const TaskMatrix G = mul(inverse_of(d.M), TaskMatrix(d.C + k_eff_of(Y, p, K_rotation_, rotations_from_)));
    return max_pole(p.Lambda * G, p.Lambda * TaskMatrix::Identity(G.rows(), G.cols()) + G);
  });
  return fastest / (2.0 * kPi);
}

std::optional<double> PassivityBasedRobustController::slowest_decay_rate(
    const BandwidthContext& ctx) const {
  // The poles -Lambda and those of -M^-1 (C + K_eff): the slowest along the trajectory.
  const PbrcParams& p = params_;
  const Machine& m = model();
  return min_along(m, ctx, [&](const KinematicState& s, const TrajectoryPoint& pt) {
    TaskSpaceDynamics d;
    m.task_space_dynamics(s, pt.v, d);
    Regressor Y;
    m.regressor(s, pt.v, pt.a, pt.v, Y);
    const TaskMatrix G = mul(inverse_of(d.M), TaskMatrix(d.C + k_eff_of(Y, p, K_rotation_, rotations_from_)));
    const double r_decay = with_fixed_3x3(G, [](const auto& g) {
      return Eigen::EigenSolver<std::decay_t<decltype(g)>>(g, false)
          .eigenvalues()
          .real()
          .minCoeff();
    });
    return std::min(p.Lambda, r_decay);
  });
}

std::string PassivityBasedRobustController::bandwidth_rule() const {
  return "the fastest pole of M r' + (C + K_eff) r = 0, r = e' + Lambda e, along the trajectory: "
         "max(Lambda, max_t |eig(M^-1 (C + K_eff))|), K_eff = K I + (d / eps) Y Y^T with the "
         "robust term in its boundary layer";
}

}  // namespace pkmlab
