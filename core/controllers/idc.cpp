#include "core/controllers/idc.hpp"

#include "core/analysis/poles.hpp"
#include "core/errors.hpp"

namespace pkmlab {

void IdcGains::validate(const std::string& prefix) const {
  check_declared(IdcParams::of(*this), prefix);  // in its declared unit, Hz
}

InverseDynamicsController::InverseDynamicsController(MachinePtr model, const IdcGains& gains)
    : Controller(std::move(model), "idc"), gains_(gains), kp_(0), kd_(0) {
  gains_.validate("idc");
  params_ = IdcParams::of(gains_);
  kp_ = gains_.kp();
  kd_ = gains_.kd();
}

JointVector InverseDynamicsController::joint_forces(const ControlInput& in, ControllerData&) const {
  if (in.kin == nullptr) throw Error("idc: ControlInput::kin is null");
  TaskSpaceDynamics d;
  model().task_space_dynamics(*in.kin, in.xdot, d);
  return with_square_dimension(in.kin->J_inv, [&](auto n) -> JointVector {
    constexpr int N = n();
    const typename Dim<N>::Vector e = task_space().template difference_as<N>(in.desired.p, in.x);
    const auto xdot = as_dim<N>(in.xdot);
    const typename Dim<N>::Vector e_dot = as_dim<N>(in.desired.v) - xdot;
    const typename Dim<N>::Vector u = as_dim<N>(in.desired.a) + kd_ * e_dot + kp_ * e;  // Eq. 28
    const typename Dim<N>::Vector f_x =
        as_dim<N>(d.M) * u + as_dim<N>(d.C) * xdot + as_dim<N>(d.G);  // Eq. 23
    return as_dim<N>(in.kin->J_inv).transpose() * f_x;
  });
}

std::optional<double> InverseDynamicsController::bandwidth_hz(const BandwidthContext&) const {
  return max_pole(gains_.kp(), gains_.kd()) / (2.0 * kPi);
}

std::optional<double> InverseDynamicsController::slowest_decay_rate(const BandwidthContext&) const {
  return slowest_decay(gains_.kp(), gains_.kd());
}

std::string InverseDynamicsController::bandwidth_rule() const {
  return "the fastest pole of e'' + K_D e' + K_P e = 0: omega_n for zeta <= 1 (the paper's "
         "rule), omega_n (zeta + sqrt(zeta^2 - 1)) above";
}

}  // namespace pkmlab
