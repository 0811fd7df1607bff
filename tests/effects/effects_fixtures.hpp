// Shared by the plant-side effects tests (issue 13): each registered machine's scales (the joint
// force that holds the platform at home, a joint speed), friction laws sized from them, an
// open-loop integration of an EffectsPlant with the friction work as a quadrature state, and a
// controller that applies the true machine's feedforward force along the desired motion whatever
// it measures (so that the motion does not depend on the sensing) and logs what it is given.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/control.hpp"
#include "core/effects/plant_effects.hpp"
#include "core/machine.hpp"
#include "core/machines/registry.hpp"
#include "core/plant.hpp"
#include "solvers/cvode_integrator.hpp"

namespace pkmlab::testing {

// The machine's scales: the joint forces that hold the platform at rest at home (gravity), a
// joint speed (of x_dot = 0.2 m/s along the first task coordinate, a translation), and the
// passive rates' speeds.
struct MachineScales {
  double force = 0;        // max_i |f_hold_i| (N or N m)
  double speed = 0;        // max_i |J x_dot|_i (m/s or rad/s)
  double turn_speed = 0;   // max |Jp x_dot| over the passive rotation rows (rad/s)
  double slide_speed = 0;  // the same over the passive slide rows (m/s); 0 if none
  bool revolute = false;   // the actuated joints turn
};

inline MachineScales scales_of(const Machine& m) {
  MachineScales sc;
  auto s = m.create_state();
  m.kinematics(m.home(), *s);
  const TaskVector zero = TaskVector::Zero(m.nv());
  sc.force = m.prototype_inverse_dynamics(*s, zero, zero).cwiseAbs().maxCoeff();
  TaskVector xdot = zero;
  xdot(0) = 0.2;
  sc.speed = mul(s->J, xdot).cwiseAbs().maxCoeff();
  PassiveJacobian Jp;
  m.passive_jacobian(*s, Jp);
  const auto& rates = m.passive_rates();
  for (std::size_t r = 0; r < rates.size(); ++r) {
    const double w = std::abs(Jp.row(static_cast<int>(r)).dot(xdot));
    if (rates[r].unit == "m/s")
      sc.slide_speed = std::max(sc.slide_speed, w);
    else
      sc.turn_speed = std::max(sc.turn_speed, w);
  }
  sc.revolute = m.joints()[0].unit == "rad";
  return sc;
}

// A Stribeck law of force scale F and speed scale v: F_c = 0.05 F, F_s = 0.08 F, b = 0.2 F / v,
// v_S = 0.1 v, v_eps = 0.01 v.
inline effects::FrictionLaw stribeck_law(double F, double v) {
  effects::FrictionLaw f;
  f.model = effects::FrictionLaw::Model::Stribeck;
  f.coulomb = 0.05 * F;
  f.stiction = 0.08 * F;
  f.viscous = 0.2 * F / v;
  f.stribeck_velocity = 0.1 * v;
  f.smoothing_velocity = 0.01 * v;
  return f;
}

// The same as LuGre: bristles deflecting 2e-4 v (x 1 s) at F_c, sigma_1 at half the largest
// passive damping (sigma_1 v_d / sqrt(2 e) = 2 min(F_c, F_s)), v_d = v_S.
inline effects::FrictionLaw lugre_law(double F, double v) {
  effects::FrictionLaw f = stribeck_law(F, v);
  f.model = effects::FrictionLaw::Model::LuGre;
  f.smoothing_velocity = 0.0;
  f.sigma0 = f.coulomb / (2e-4 * v);
  f.damping_velocity = f.stribeck_velocity;
  f.sigma1 = 2.0 * f.coulomb * std::sqrt(2.0 * std::exp(1.0)) / f.damping_velocity;
  return f;
}

// Friction everywhere: the actuated joints at the joint scales, the passive joints sized so that
// their power at the speed scale is comparable with the actuated joints'.
inline effects::PlantEffects friction_everywhere(const MachineScales& sc, bool lugre) {
  effects::PlantEffects e;
  const auto law = [&](double F, double v) { return lugre ? lugre_law(F, v) : stribeck_law(F, v); };
  e.actuated = law(sc.force, sc.speed);
  if (sc.turn_speed > 0)
    e.passive_rotation = law(sc.force * sc.speed / sc.turn_speed, sc.turn_speed);
  if (sc.slide_speed > 0)
    e.passive_slide = law(sc.force * sc.speed / sc.slide_speed, sc.slide_speed);
  return e;
}

inline std::unique_ptr<effects::EffectsPlant> effects_plant(const MachinePtr& m,
                                                            const effects::PlantEffects& e) {
  return std::make_unique<effects::EffectsPlant>(std::make_unique<RigidBodyPlant>(m), nullptr, e);
}

// The open loop of an EffectsPlant under a constant joint-force command f: y = (x, x_dot, the
// plant's states, W, B) with x the pose (npose values, advanced at TaskSpace::pose_rate and made a
// pose by pose_from before use), x_dot the velocity (nv), W' = the friction power (actuated +
// passive) and B' = the bristles' energy rate, both from EffectsPlant::friction_power (not used
// by the right-hand side).
struct OpenLoop {
  OpenLoop(const effects::EffectsPlant& p, const JointVector& f_command)
      : plant(&p),
        s(p.machine().create_state()),
        f(f_command),
        npose(p.machine().npose()),
        nv(p.machine().nv()),
        np(p.state_size()) {}
  const effects::EffectsPlant* plant;
  std::unique_ptr<KinematicState> s;
  JointVector f;
  int npose, nv, np;
  int states() const { return npose + nv; }  // the plant's states start here
  int size() const { return npose + nv + np + 2; }

  static void rhs(void* ctx, double t, const double* y, double* ydot) {
    auto& L = *static_cast<OpenLoop*>(ctx);
    const TaskSpace& space = L.plant->machine().task_space();
    TaskPose x;
    space.pose_from(y, x);
    TaskVector xdot;
    assign_from(xdot, y + L.npose, L.nv);
    L.plant->kinematics(x, *L.s);
    const int z = L.states();
    const TaskVector a = L.plant->dynamics(t, *L.s, xdot, L.f, y + z, ydot + z);
    const effects::FrictionPower P = L.plant->friction_power(*L.s, xdot, y + z);
    space.pose_rate(y, xdot, ydot);
    for (int k = 0; k < L.nv; ++k) ydot[L.npose + k] = a(k);
    ydot[z + L.np] = P.actuated + P.passive;
    ydot[z + L.np + 1] = P.bristle_rate;
  }
  // The pose and the velocity at y, into y's storage of a loop state.
  void set(double* y, const TaskPose& x, const TaskVector& xdot) const {
    for (int k = 0; k < npose; ++k) y[k] = x(k);
    for (int k = 0; k < nv; ++k) y[npose + k] = xdot(k);
  }
  // T + V of the rigid machine at y (kinematics at the pose x(y), into s).
  double energy(const double* y) {
    TaskPose x;
    plant->machine().task_space().pose_from(y, x);
    TaskVector xdot;
    assign_from(xdot, y + npose, nv);
    plant->machine().kinematics(x, *s);
    return plant->machine().kinetic_energy(*s, xdot) + plant->machine().potential_energy(*s);
  }
};

// A controller that applies the true machine's inverse dynamics along the desired motion
// (feedforward only: its forces do not depend on what it measures) and appends every input it is
// given to `log` (a test's; not for the right-hand side of a real run).
struct LoggedInput {
  double t = 0;
  TaskPose x;
  TaskVector xdot;
};
class FeedforwardLogger final : public Controller {
 public:
  FeedforwardLogger(MachinePtr truth, std::vector<LoggedInput>* log)
      : Controller(truth, "feedforward_logger"), truth_(std::move(truth)), log_(log) {}
  struct Data : ControllerData {
    std::unique_ptr<KinematicState> s;
  };
  std::unique_ptr<ControllerData> create_data() const override {
    auto d = std::make_unique<Data>();
    d->s = truth_->create_state();
    return d;
  }
  JointVector joint_forces(const ControlInput& in, ControllerData& data) const override {
    if (log_) log_->push_back({in.t, in.x, in.xdot});
    auto& d = static_cast<Data&>(data);
    truth_->kinematics(in.desired.p, *d.s);
    return truth_->prototype_inverse_dynamics(*d.s, in.desired.v, in.desired.a);
  }
  std::string name() const override { return "feedforward_logger"; }

 private:
  MachinePtr truth_;
  std::vector<LoggedInput>* log_;
};

}  // namespace pkmlab::testing
