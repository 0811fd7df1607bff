// Passivity-based robust control in task space (paper Eqs. 45-57, after Spong 1992; MODEL.md
// section 5):
//   v = x_dot_d + Lambda e,  a = x_ddot_d + Lambda e_dot,  r = e_dot + Lambda e   (Eqs. 48-50)
//   f_x = Y(x, x_dot, a, v) theta^ + K r                                          (Eq. 51)
//   theta^ = theta_0 + dtheta                                                     (Eq. 52)
//   xi = Y^T r,  dtheta = d xi / ||xi|| if ||xi|| > eps, else d xi / eps          (Eqs. 55-57)
// theta_0 = [m_s, m_p, m_l] of the controller's model (Eq. 46), Y its regressor, so that
// Y theta = M^_x a + C^_x v + G^_x: with dtheta = 0, f_x = M^_x a + C^_x v + G^_x + K r (Eq. 47).
// d bounds ||theta_0 - theta|| (Eqs. 55-57). f = J^-T f_x.
#pragma once

#include <string>

#include "core/control.hpp"
#include "core/types.hpp"

namespace pkmlab {

// The extraction lost which of the paper's 150 and 200 is K and which is Lambda: K = 150 I,
// Lambda = 200 I here (MODEL.md section 5). d = 1.17 is ||0.2 theta|| at w = 0.58 (Eq. 58).
struct PbrcParams {
  double K = 150;       // gain on r (N s/m), > 0
  double Lambda = 200;  // 1/s, > 0
  double d = 1.17;      // uncertainty bound on theta (kg), >= 0 (0: no robust term)
  double eps = 0.5;     // boundary layer on ||xi||, > 0
  // Throws ParameterError naming the field ("pbrc.K", "pbrc.Lambda", "pbrc.d", "pbrc.eps").
  void validate() const;
};

class PassivityBasedRobustController final : public Controller {
 public:
  // cm.geom must outlive the controller. Throws on bad parameters.
  PassivityBasedRobustController(const ControllerModel& cm, const PbrcParams& params = {});
  Vec3 joint_forces(const ControlInput& in) override;
  std::string name() const override { return "pbrc"; }
  // robust_term = dtheta, robust_norm_arg = ||xi||, saturated = (||xi|| > eps).
  ControlDiagnostics diagnostics() const override { return diag_; }
  std::vector<std::pair<std::string, double>> parameters() const override {
    return {{"K", params_.K}, {"Lambda", params_.Lambda}, {"d", params_.d}, {"eps", params_.eps}};
  }

  const PbrcParams& params() const { return params_; }
  const Vec3& theta0() const { return theta0_; }

 private:
  ControllerModel cm_;
  PbrcParams params_;
  Vec3 theta0_;
  ControlDiagnostics diag_;
};

}  // namespace pkmlab
