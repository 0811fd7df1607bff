// Passivity-based robust control in task space (paper Eqs. 45-57, after Spong 1992;
// docs/MODEL.md section 5):
//   v = x_dot_d + Lambda e,  a = x_ddot_d + Lambda e_dot,  r = e_dot + Lambda e   (Eqs. 48-50)
//   f_x = Y(x, x_dot, a, v) theta^ + K r                                          (Eq. 51)
//   theta^ = theta_0 + dtheta                                                     (Eq. 52)
//   xi = Y^T r,  dtheta = d xi / ||xi|| if ||xi|| > eps, else d xi / eps          (Eqs. 55-57)
// theta_0 = the controller's model's parameter vector (Eq. 45; any length the machine needs), Y
// its regressor, so that Y theta = M^_x a + C^_x v + G^_x: with dtheta = 0,
// f_x = M^_x a + C^_x v + G^_x + K r (Eq. 47). d bounds ||theta_0 - theta|| (Eqs. 55-57).
// f = J^-T f_x.
#pragma once

#include <string>

#include <optional>
#include <string>

#include "core/control.hpp"
#include "core/controllers/context.hpp"
#include "core/types.hpp"

namespace pkmlab {

// The extraction lost which of the paper's 150 and 200 is K and which is Lambda: K = 150 I,
// Lambda = 200 I here (docs/MODEL.md section 5). d = 1.17 is ||0.2 theta|| at w = 0.58 (Eq. 58).
struct PbrcParams {
  double K = 150;       // gain on r (N s/m), > 0
  double Lambda = 200;  // 1/s, > 0
  double d = 1.17;      // uncertainty bound on theta (kg), >= 0 (0: no robust term)
  double eps = 0.5;     // boundary layer on ||xi||, > 0
  // A machine with orientation: the gain on r's rotations (N m s/rad); unset, the same bandwidth
  // as K gives the translations (rotational_gain()). Unused on a machine without rotations.
  std::optional<double> K_rotation;
  // Throws ParameterError naming the field ("pbrc.K", "pbrc.Lambda", "pbrc.d", "pbrc.eps").
  void validate() const;
  template <class V>
  void visit(V&& v) {
    v.number("K", K, Bound::positive(1e7), "N s/m");
    v.number("Lambda", Lambda, Bound::positive(1e5), "1/s");
    v.number("d", d, Bound::non_negative(1e4), "kg");
    v.number("eps", eps, Bound::positive(1e6), "m^2/s^3");  // ||Y^T r||, theta in kg
    v.optional_number("K_rotation", K_rotation, Bound::positive(1e7), "N m s/rad");
  }
};

// The gain on the rotations of a law whose K (N s/m) is set for the translations: K_rotation as
// given, else K m_r / m_t, so that K / m is one bandwidth for every direction (m_t, m_r: the mean
// diagonal of the model's M_x(home) over its translational and its rotational block). 0 for a
// machine without rotations (a K_rotation given is then unused).
double rotational_gain(const Machine& model, double K, const std::optional<double>& K_rotation);

class PassivityBasedRobustController final : public Controller {
 public:
  using Params = PbrcParams;
  // Throws on bad parameters.
  PassivityBasedRobustController(MachinePtr model, const PbrcParams& params = {});
  PassivityBasedRobustController(const ControllerContext& ctx, const PbrcParams& p)
      : PassivityBasedRobustController(ctx.model, p) {}
  // diagnostics: robust_term = dtheta (first three), robust_norm_arg = ||xi||,
  // saturated = (||xi|| > eps).
  JointVector joint_forces(const ControlInput& in, ControllerData& data) const override;
  std::string name() const override { return "pbrc"; }
  // With rotations, K_rotation as the law uses it.
  std::vector<std::pair<std::string, double>> parameters() const override {
    return declared_values(effective_params());
  }
  std::vector<std::pair<std::string, std::string>> parameter_units() const override {
    return declared_units(effective_params());
  }
  // M r' + (C + K_eff) r = 0 with r = e' + Lambda e: the poles are -Lambda and those of
  // M^-1 (C + K_eff), K_eff = K I + (d / eps) Y Y^T (the robust term in its boundary layer);
  // the maximum along the trajectory (M, C, Y of the model at the desired state).
  std::optional<double> bandwidth_hz(const BandwidthContext& ctx) const override;
  std::string bandwidth_rule() const override;
  std::optional<double> slowest_decay_rate(const BandwidthContext& ctx) const override;

  const PbrcParams& params() const { return params_; }
  const ParamVector& theta0() const { return theta0_; }
  double K_rotation() const { return K_rotation_; }  // 0 without rotations
  // The parameters in use: with rotations, K_rotation as the law uses it.
  PbrcParams effective_params() const {
    PbrcParams p = params_;
    if (rotations_from_ >= 0) p.K_rotation = K_rotation_;
    return p;
  }

 private:
  PbrcParams params_;
  int rotations_from_ = -1;
  double K_rotation_ = 0;
  ParamVector theta0_;
};

}  // namespace pkmlab
