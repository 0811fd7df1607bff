// PD plus gravity compensation in task space: the baseline a user tries first (not in the paper).
//   f_x = K_p e + K_d e_dot + G^_x(x),   e = x_d - x,   f = J^-T f_x,
// with G^_x the controller model's gravity term (Eq. 20c). No feedforward of x_ddot_d and no
// velocity-product compensation, so it tracks a moving target with a lag.
#pragma once

#include <optional>
#include <string>

#include "core/control.hpp"
#include "core/controllers/context.hpp"
#include "core/controllers/idc.hpp"
#include "core/types.hpp"

namespace pkmlab {

// Scalar task-space gains (N/m and N s/m): K_p I, K_d I.
struct PdGravityGains {
  double kp = 0;
  double kd = 0;
  // A machine with orientation: the gains on the rotations (N m/rad, N m s/rad), 0 without.
  double kp_rotation = 0;
  double kd_rotation = 0;
  // Defaults from the IDC design: a mass m_eff on the gains of IdcGains,
  //   K_p = omega_n^2 m_eff,  K_d = 2 zeta omega_n m_eff,  m_eff = trace(M^_x(home)) / 3,
  // i.e. IDC's loop with the inertia frozen at its average diagonal at home; with orientation
  // the same per block, m_eff of the translations' and of the rotations' (one bandwidth for
  // every direction). Throws on bad parameters.
  static PdGravityGains from_idc(const Machine& model, const IdcGains& gains = {});
  // Throws ParameterError ("<prefix>.kp", "<prefix>.kd") unless both lie in PdGravityConfig's
  // declared ranges.
  void validate(const std::string& prefix = "pd_gravity") const;
};

// The parameters of an [controllers.X] section with type = "pd_gravity": the IDC design the
// gains derive from, and either gain set by hand.
struct PdGravityConfig {
  double omega_n_hz = 3.0;
  double zeta = 1.0;
  std::optional<double> kp, kd;
  std::optional<double> kp_rotation, kd_rotation;  // with orientation (unused without)
  template <class V>
  void visit(V&& v) {
    declare_pd_loop(v, omega_n_hz, zeta);
    v.optional_number("kp", kp, Bound::non_negative(1e9).because("the stiffness gain K_p"), "N/m");
    v.optional_number("kd", kd, Bound::non_negative(1e7).because("the damping gain K_d"), "N s/m");
    v.optional_number("kp_rotation", kp_rotation,
                      Bound::non_negative(1e9).because("the rotations' stiffness gain"), "N m/rad");
    v.optional_number("kd_rotation", kd_rotation,
                      Bound::non_negative(1e7).because("the rotations' damping gain"),
                      "N m s/rad");
  }
  PdGravityGains resolve(const Machine& model) const;
};

class PdGravityController final : public Controller {
 public:
  using Params = PdGravityConfig;
  // Gains from PdGravityGains::from_idc(*model, gains). Throws on bad parameters.
  explicit PdGravityController(MachinePtr model, const IdcGains& gains = IdcGains{});
  PdGravityController(MachinePtr model, const PdGravityGains& gains);
  PdGravityController(const ControllerContext& ctx, const PdGravityConfig& c)
      : PdGravityController(ctx.model, c.resolve(*ctx.model)) {
    design_ = c;
  }
  JointVector joint_forces(const ControlInput& in, ControllerData& data) const override;
  std::string name() const override { return "pd_gravity"; }
  // The declared fields: the IDC design and the gains in effect (effective_params()).
  std::vector<std::pair<std::string, double>> parameters() const override {
    return declared_values(effective_params());
  }
  std::vector<std::pair<std::string, std::string>> parameter_units() const override {
    return declared_units(design_);
  }
  // The fastest pole of M e'' + K_d e' + K_p e = 0 along the trajectory.
  std::optional<double> bandwidth_hz(const BandwidthContext& ctx) const override;
  std::string bandwidth_rule() const override;
  std::optional<double> slowest_decay_rate(const BandwidthContext& ctx) const override;

  const PdGravityGains& gains() const { return gains_; }
  PdGravityConfig effective_params() const;

 private:
  PdGravityGains gains_;
  PdGravityConfig design_;  // the IDC design the gains came from (kp, kd as given, if given)
};

}  // namespace pkmlab
