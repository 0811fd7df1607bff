// A controller that exists only in the tests, added through the public registration call alone
// (register_controller), as a user's own controller is: computed torque without feedforward,
//   f_x = M^_x (k_p e + k_d e_dot) + G^_x,   e = x_d (-) x,   f = J^-T f_x,
// whose loop, with a perfect model at rest, is e'' + k_d e' + k_p e = 0 per axis (e = x_d (-) x
// the task space's difference: x_d - x for a vector space, the rotation's log for R^3 x SO(3)). It
// declares no bandwidth rule (the rule is optional) and keeps a scratch buffer in its per-loop
// data.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/control.hpp"
#include "core/controllers/context.hpp"

namespace pkmlab::testing {

struct TestPdParams {
  double kp = 400.0;  // 1/s^2
  double kd = 40.0;   // 1/s
  template <class V>
  void visit(V&& v) {
    v.number("kp", kp, Bound::positive(1e6), "N/m");
    v.number("kd", kd, Bound::positive(1e4), "N s/m");
  }
};

class TestPdController final : public Controller {
 public:
  using Params = TestPdParams;
  static constexpr const char* kType = "test_pd";
  TestPdController(const ControllerContext& ctx, const Params& p)
      : Controller(ctx.model, kType), p_(p) {}
  struct Data final : ControllerData {
    TaskSpaceDynamics d;  // the model's dynamics at the last input
  };
  std::unique_ptr<ControllerData> create_data() const override { return std::make_unique<Data>(); }
  JointVector joint_forces(const ControlInput& in, ControllerData& data) const override {
    auto& d = static_cast<Data&>(data).d;
    model().task_space_dynamics(*in.kin, in.xdot, d);
    const TaskVector u =
        p_.kp * task_space().difference(in.desired.p, in.x) + p_.kd * (in.desired.v - in.xdot);
    return pkmlab::joint_forces(*in.kin, TaskVector(mul(d.M, u) + d.G));
  }
  std::string name() const override { return kType; }
  std::vector<std::pair<std::string, double>> parameters() const override {
    return declared_values(p_);
  }
  std::vector<std::pair<std::string, std::string>> parameter_units() const override {
    return declared_units(p_);
  }

 private:
  Params p_;
};

}  // namespace pkmlab::testing
