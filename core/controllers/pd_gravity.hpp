// PD plus gravity compensation in task space: the baseline a user tries first (not in the paper).
//   f_x = K_p e + K_d e_dot + G^_x(x),   e = x_d - x,   f = J^-T f_x,
// with G^_x the controller model's gravity term (Eq. 20c). No feedforward of x_ddot_d and no
// velocity-product compensation, so it tracks a moving target with a lag.
#pragma once

#include <string>

#include "core/control.hpp"
#include "core/controllers/idc.hpp"
#include "core/types.hpp"

namespace pkmlab {

// Scalar task-space gains (N/m and N s/m): K_p I, K_d I.
struct PdGravityGains {
  double kp = 0;
  double kd = 0;
  // Defaults from the IDC design: a mass m_eff on the gains of IdcGains,
  //   K_p = omega_n^2 m_eff,  K_d = 2 zeta omega_n m_eff,  m_eff = trace(M^_x(home)) / 3,
  // i.e. IDC's loop with the inertia frozen at its average diagonal at home. Throws on bad
  // parameters.
  static PdGravityGains from_idc(const ControllerModel& cm, const IdcGains& gains = {});
  // Throws ParameterError ("<prefix>.kp", "<prefix>.kd") unless both are finite and >= 0.
  void validate(const std::string& prefix = "pd_gravity") const;
};

class PdGravityController final : public Controller {
 public:
  // Gains from PdGravityGains::from_idc(cm, gains). cm.geom must outlive the controller.
  explicit PdGravityController(const ControllerModel& cm, const IdcGains& gains = IdcGains{});
  PdGravityController(const ControllerModel& cm, const PdGravityGains& gains);
  Vec3 joint_forces(const ControlInput& in) override;
  std::string name() const override { return "pd_gravity"; }
  ControlDiagnostics diagnostics() const override { return {}; }  // no robust term
  std::vector<std::pair<std::string, double>> parameters() const override {
    return {{"kp", gains_.kp}, {"kd", gains_.kd}};
  }

  const PdGravityGains& gains() const { return gains_; }

 private:
  ControllerModel cm_;
  PdGravityGains gains_;
};

}  // namespace pkmlab
