#include "core/controllers/pd_gravity.hpp"

#include "core/analysis/poles.hpp"
#include "core/errors.hpp"

namespace pkmlab {

PdGravityGains PdGravityGains::from_idc(const Machine& model, const IdcGains& gains) {
  gains.validate("pd_gravity");
  const auto s = model.create_state();
  model.kinematics(model.home(), *s);
  TaskSpaceDynamics d;
  model.task_space_dynamics(*s, TaskVector::Zero(model.nv()), d);
  const int r = model.task_space().rotations_from();
  if (r >= 0) {  // per block: the translations' and the rotations' mean diagonal
    const double m_t = d.M.topLeftCorner(r, r).trace() / r,
                 m_r = d.M.block(r, r, 3, 3).trace() / 3.0;
    return {gains.kp() * m_t, gains.kd() * m_t, gains.kp() * m_r, gains.kd() * m_r};
  }
  // (the trace in fixed-size arithmetic: Eigen sums a fixed-size diagonal in another order)
  const double m_eff =
      with_dimension(d.M.rows(), [&d](auto n) { return as_dim<n()>(d.M).trace(); }) /
      static_cast<double>(d.M.rows());
  return {gains.kp() * m_eff, gains.kd() * m_eff};
}

namespace {

// diag(K) A for the gain K per coordinate: k on the translations, k_rotation on the rotations
// (from row r; r < 0: none).
TaskMatrix gain_rows(double k, double k_rotation, int r, const TaskMatrix& A) {
  if (r < 0) return k * A;
  TaskMatrix out = k * A;
  out.middleRows(r, 3) = k_rotation * A.middleRows(r, 3);
  return out;
}

}  // namespace

void PdGravityGains::validate(const std::string& prefix) const {
  PdGravityConfig c;  // the IDC design at its defaults: only the gains are this struct's
  c.kp = kp;
  c.kd = kd;
  c.kp_rotation = kp_rotation;
  c.kd_rotation = kd_rotation;
  check_declared(c, prefix);
}

PdGravityGains PdGravityConfig::resolve(const Machine& model) const {
  PdGravityGains g = PdGravityGains::from_idc(model, IdcGains{2 * kPi * omega_n_hz, zeta});
  if (kp) g.kp = *kp;
  if (kd) g.kd = *kd;
  if (kp_rotation) g.kp_rotation = *kp_rotation;
  if (kd_rotation) g.kd_rotation = *kd_rotation;
  return g;
}

PdGravityController::PdGravityController(MachinePtr model, const IdcGains& gains)
    : Controller(std::move(model), "pd_gravity"),
      gains_(PdGravityGains::from_idc(this->model(), gains)) {
  gains_.validate("pd_gravity");
  design_.omega_n_hz = gains.omega_n / (2.0 * kPi);
  design_.zeta = gains.zeta;
}

PdGravityController::PdGravityController(MachinePtr model, const PdGravityGains& gains)
    : Controller(std::move(model), "pd_gravity"), gains_(gains) {
  gains_.validate("pd_gravity");
}

JointVector PdGravityController::joint_forces(const ControlInput& in, ControllerData&) const {
  if (in.kin == nullptr) throw Error("pd_gravity: ControlInput::kin is null");
  TaskSpaceDynamics d;
  model().task_space_dynamics(*in.kin, in.xdot, d);
  // In Dim<N> (fixed size for 3 and 6 coordinates).
  return with_square_dimension(in.kin->J_inv, [&](auto n) -> JointVector {
    constexpr int N = n();
    using V = typename Dim<N>::Vector;
    const V e = task_space().template difference_as<N>(in.desired.p, in.x);
    const V e_dot = as_dim<N>(in.desired.v) - as_dim<N>(in.xdot);
    V f_x = gains_.kp * e + gains_.kd * e_dot + as_dim<N>(d.G);
    if constexpr (N != 3) {  // (three coordinates have no rotations)
      if (const int r = task_space().rotations_from(); r >= 0)
        f_x.segment(r, 3) = gains_.kp_rotation * e.segment(r, 3) +
                            gains_.kd_rotation * e_dot.segment(r, 3) +
                            as_dim<N>(d.G).segment(r, 3);
    }
    return as_dim<N>(in.kin->J_inv).transpose() * f_x;
  });
}

std::optional<double> PdGravityController::bandwidth_hz(const BandwidthContext& ctx) const {
  const Machine& m = model();
  const double fastest = max_along(m, ctx, [&](const KinematicState& s, const TrajectoryPoint& pt) {
    TaskSpaceDynamics d;
    m.task_space_dynamics(s, pt.v, d);
    const TaskMatrix Minv = inverse_of(d.M);
    const int r = m.task_space().rotations_from();
    return max_pole(gain_rows(gains_.kp, gains_.kp_rotation, r, Minv),
                    gain_rows(gains_.kd, gains_.kd_rotation, r, Minv));
  });
  return fastest / (2.0 * kPi);
}

std::optional<double> PdGravityController::slowest_decay_rate(const BandwidthContext& ctx) const {
  const Machine& m = model();
  return min_along(m, ctx, [&](const KinematicState& s, const TrajectoryPoint& pt) {
    TaskSpaceDynamics d;
    m.task_space_dynamics(s, pt.v, d);
    const TaskMatrix Minv = inverse_of(d.M);
    const int r = m.task_space().rotations_from();
    return slowest_decay(gain_rows(gains_.kp, gains_.kp_rotation, r, Minv),
                         gain_rows(gains_.kd, gains_.kd_rotation, r, Minv));
  });
}

std::string PdGravityController::bandwidth_rule() const {
  return "the fastest pole of M e'' + K_d e' + K_p e = 0 along the trajectory";
}

PdGravityConfig PdGravityController::effective_params() const {
  PdGravityConfig c = design_;
  c.kp = gains_.kp;
  c.kd = gains_.kd;
  if (model().task_space().rotations_from() >= 0) {
    c.kp_rotation = gains_.kp_rotation;
    c.kd_rotation = gains_.kd_rotation;
  }
  return c;
}

}  // namespace pkmlab
