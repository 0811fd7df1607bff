// Inverse dynamics control in task space (paper Eqs. 23-31; MODEL.md section 5):
//   f_x = M^_x u + C^_x x_dot + G^_x,   u = x_ddot_d + K_D e_dot + K_P e,   e = x_d - x,
//   f = J^-T f_x,
// with M^_x, C^_x, G^_x the controller's own (nominal, perturbed) simplified model. With a perfect
// model the closed loop is e_ddot + K_D e_dot + K_P e = 0 per axis.
#pragma once

#include <string>

#include "core/control.hpp"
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
  // Throws ParameterError ("<prefix>.omega_n", "<prefix>.zeta") unless both are positive, finite.
  void validate(const std::string& prefix = "idc") const;
};

// Throws Error if cm.geom is null and ParameterError ("<prefix>.model...") for a bad model.
// Shared by every controller's constructor.
void validate_controller_model(const ControllerModel& cm, const std::string& prefix);

class InverseDynamicsController final : public Controller {
 public:
  // The model is copied; cm.geom must outlive the controller. Throws on bad parameters.
  InverseDynamicsController(const ControllerModel& cm, const IdcGains& gains = {});
  Vec3 joint_forces(const ControlInput& in) override;
  std::string name() const override { return "idc"; }
  ControlDiagnostics diagnostics() const override { return {}; }  // no robust term
  std::vector<std::pair<std::string, double>> parameters() const override {
    return {{"omega_n", gains_.omega_n},
            {"zeta", gains_.zeta},
            {"K_P", gains_.kp()},
            {"K_D", gains_.kd()}};
  }

  const IdcGains& gains() const { return gains_; }

 private:
  ControllerModel cm_;
  IdcGains gains_;
  double kp_, kd_;
};

}  // namespace pkmlab
