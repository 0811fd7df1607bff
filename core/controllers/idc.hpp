// Inverse dynamics control in task space (paper Eqs. 23-31; docs/MODEL.md section 5):
//   f_x = M^_x u + C^_x x_dot + G^_x,   u = x_ddot_d + K_D e_dot + K_P e,   e = x_d - x,
//   f = J^-T f_x,
// with M^_x, C^_x, G^_x the controller's own (nominal, perturbed) simplified model. With a perfect
// model the closed loop is e_ddot + K_D e_dot + K_P e = 0 per axis.
#pragma once

#include <string>

#include "core/control.hpp"
#include "core/controllers/context.hpp"
#include "core/types.hpp"

namespace pkmlab {

// PD gains of the linearised loop (Eqs. 26-27, 31): K_P = omega_n^2 = 355.3 s^-2,
// K_D = 2 zeta omega_n = 37.7 s^-1. omega_n = 2 pi 3 Hz is half the 6 Hz structural resonance
// (paper Section 4.2); zeta = 1 is critical damping.
struct IdcGains {
  double omega_n = 2 * kPi * 3.0;  // rad/s
  double zeta = 1.0;
  double kp() const { return omega_n * omega_n; }
  double kd() const { return 2.0 * zeta * omega_n; }
  // Throws ParameterError unless both lie in IdcParams' declared ranges, naming the field by its
  // key there ("<prefix>.omega_n_hz", with the value in Hz; "<prefix>.zeta").
  void validate(const std::string& prefix = "idc") const;
};

// The PD loop's two fields, declared once for every controller designed from them: IDC's
// IdcParams, RIDC's RidcConfig and PD + gravity's PdGravityConfig.
template <class V>
void declare_pd_loop(V& v, double& omega_n_hz, double& zeta) {
  v.number("omega_n_hz", omega_n_hz,
           Bound::positive(1e3).because("the natural frequency of the PD loop"), "Hz");
  v.number("zeta", zeta,
           Bound::positive(1e2).because("damping ratio: zeta <= 0 is not asymptotically stable"),
           "");
}

// The parameters of an [controllers.X] section with type = "idc".
struct IdcParams {
  double omega_n_hz = 3.0;  // Hz
  double zeta = 1.0;
  IdcGains gains() const { return {2 * kPi * omega_n_hz, zeta}; }
  static IdcParams of(const IdcGains& g) { return {g.omega_n / (2.0 * kPi), g.zeta}; }
  template <class V>
  void visit(V&& v) {
    declare_pd_loop(v, omega_n_hz, zeta);
  }
};

class InverseDynamicsController final : public Controller {
 public:
  using Params = IdcParams;
  // Throws on bad parameters.
  InverseDynamicsController(MachinePtr model, const IdcGains& gains = {});
  InverseDynamicsController(const ControllerContext& ctx, const IdcParams& p)
      : InverseDynamicsController(ctx.model, p.gains()) {
    params_ = p;
  }
  JointVector joint_forces(const ControlInput& in, ControllerData& data) const override;
  std::string name() const override { return "idc"; }
  // The declared fields (omega_n_hz, zeta), then the gains they give (K_P, K_D).
  std::vector<std::pair<std::string, double>> parameters() const override {
    std::vector<std::pair<std::string, double>> out = declared_values(params_);
    out.emplace_back("K_P", gains_.kp());
    out.emplace_back("K_D", gains_.kd());
    return out;
  }
  std::vector<std::pair<std::string, std::string>> parameter_units() const override {
    std::vector<std::pair<std::string, std::string>> out = declared_units(params_);
    out.emplace_back("K_P", "1/s^2");
    out.emplace_back("K_D", "1/s");
    return out;
  }
  const IdcParams& effective_params() const { return params_; }
  // The fastest pole of e'' + K_D e' + K_P e = 0: omega_n for zeta <= 1 (the paper's rule).
  std::optional<double> bandwidth_hz(const BandwidthContext& ctx) const override;
  std::string bandwidth_rule() const override;
  std::optional<double> slowest_decay_rate(const BandwidthContext& ctx) const override;

  const IdcGains& gains() const { return gains_; }

 private:
  IdcGains gains_;
  IdcParams params_;  // as declared (omega_n_hz in Hz)
  double kp_, kd_;
};

}  // namespace pkmlab
