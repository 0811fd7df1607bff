#include "core/effects/plant_effects.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace pkmlab::effects {

namespace {

double clamp_abs(double v, double limit) { return std::clamp(v, -limit, limit); }

}  // namespace

EffectsPlant::EffectsPlant(std::unique_ptr<Plant> base, std::unique_ptr<Plant> loaded,
                           const PlantEffects& e)
    : base_(std::move(base)), loaded_(std::move(loaded)), e_(e) {
  if (!base_) throw Error("EffectsPlant: no base plant");
  nq_ = base_->machine().nq();
  // Sizes: the motor side's weight per joint (none given: zero), a pulse per task coordinate.
  if (e_.mode.motor_gravity.size() == 0) e_.mode.motor_gravity = JointVector::Zero(nq_);
  if (e_.mode.motor_gravity.size() != nq_)
    throw Error("EffectsPlant: the motor side's weight has " +
                std::to_string(e_.mode.motor_gravity.size()) + " values for " +
                std::to_string(nq_) + " joints");
  if (e_.disturbances.pulse() && e_.disturbances.pulse_force_N.size() != base_->machine().nv())
    throw Error("EffectsPlant: the force pulse has " +
                std::to_string(e_.disturbances.pulse_force_N.size()) +
                " values for a task space of dimension " + std::to_string(base_->machine().nv()));
  if (e_.disturbances.payload()) {
    if (!loaded_) throw Error("EffectsPlant: a payload step needs the loaded plant");
    require_same_type(base_->machine(), loaded_->machine(), "EffectsPlant: the loaded plant");
    if (loaded_->state_size() != base_->state_size())
      throw Error("EffectsPlant: the loaded plant has another number of states");
  }
  if (e_.mode.enabled() && !(e_.mode.motor_mass > 0.0))
    throw Error("EffectsPlant: a structural mode needs a positive motor-side mass");
  if (e_.actuated.lugre() && !(e_.actuated.sigma0 > 0.0))
    throw Error("EffectsPlant: LuGre friction needs sigma_0 > 0");
  int n = 0;
  if (e_.actuated.lugre()) layout_.lugre = n, n += nq_;
  if (e_.actuator.rate_limit > 0.0) layout_.rate = n, n += nq_;
  if (e_.actuator.bandwidth_hz > 0.0) layout_.lag = n, n += nq_;
  if (e_.mode.enabled()) layout_.mode = n, n += 2 * nq_;
  // The passive joints: consecutive rate rows of one joint and one unit form a group (a turn of
  // one to three components, or a slide), with the law of its unit.
  const auto& rates = machine().passive_rates();
  passive_ = e_.passive_rotation.enabled() || e_.passive_slide.enabled();
  int np = 0;
  if (passive_) {
    for (std::size_t r = 0; r < rates.size();) {
      std::size_t end = r + 1;
      while (end < rates.size() && end - r < 3 && rates[end].joint == rates[r].joint &&
             rates[end].unit == rates[r].unit)
        ++end;
      Group g;
      g.row = static_cast<int>(r);
      g.size = static_cast<int>(end - r);
      g.law = rates[r].unit == "m/s" ? &e_.passive_slide : &e_.passive_rotation;
      if (g.law->enabled()) {
        if (g.law->lugre()) {
          if (!(g.law->sigma0 > 0.0)) throw Error("EffectsPlant: LuGre friction needs sigma_0 > 0");
          g.state = np;
          np += g.size;
        }
        groups_[static_cast<std::size_t>(n_groups_++)] = g;
      }
      r = end;
    }
  }
  if (np > 0) layout_.passive = n, layout_.passive_size = np, n += np;
  layout_.size = n;
  // The lightest joint-space inertia at home, diag(J^-T M J^-1), for the integrator's choice.
  auto s = machine().create_state();
  machine().kinematics(machine().home(), *s);
  RigidBodyDynamics rb;
  machine().prototype_dynamics(*s, TaskVector::Zero(machine().nv()), rb);
  const TaskMatrix Mq = mul(mul(TaskMatrix(s->J_inv.transpose()), rb.M), s->J_inv);
  double lightest = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < Mq.rows(); ++i) lightest = std::min(lightest, Mq(i, i));
  joint_mass_ = std::max(1e-12, lightest);
}

TaskVector EffectsPlant::acceleration(const KinematicState& s, const TaskVector& xdot,
                                      const JointVector& f) const {
  if (layout_.size > 0 || base_->state_size() > 0)
    throw Error("EffectsPlant: acceleration() without states; call dynamics()");
  return dynamics(0.0, s, xdot, f, nullptr, nullptr);
}

JointVector EffectsPlant::actuator_force(const JointVector& f_command, const double* z) const {
  const double* ze = z + base_states();
  const ActuatorDynamics& a = e_.actuator;
  JointVector f = f_command;
  if (layout_.lag >= 0) {
    for (int i = 0; i < nq_; ++i) f(i) = ze[layout_.lag + i];
  } else if (layout_.rate >= 0) {
    for (int i = 0; i < nq_; ++i) f(i) = ze[layout_.rate + i];
  }
  if (a.force_limit > 0.0)
    for (int i = 0; i < nq_; ++i) f(i) = clamp_abs(f(i), a.force_limit);
  return f;
}

bool EffectsPlant::saturated(const JointVector& f_command, const double* z) const {
  if (!(e_.actuator.force_limit > 0.0)) return false;
  const double* ze = z + base_states();
  for (int i = 0; i < nq_; ++i) {
    const double fr = layout_.rate >= 0 ? ze[layout_.rate + i] : f_command(i);
    if (std::abs(fr) > e_.actuator.force_limit) return true;
  }
  return false;
}

TaskVector EffectsPlant::passive_force(const KinematicState& s, const TaskVector& xdot,
                                       const double* zp, double* zpdot, double* power) const {
  PassiveJacobian Jp;
  machine().passive_jacobian(s, Jp);
  TaskVector Q = TaskVector::Zero(machine().nv());
  double P = 0.0;
  for (int k = 0; k < n_groups_; ++k) {
    const Group& g = groups_[static_cast<std::size_t>(k)];
    double w[3], F[3], zd[3];
    for (int j = 0; j < g.size; ++j) w[j] = Jp.row(g.row + j).dot(xdot);
    if (g.state >= 0) {
      lugre_friction(*g.law, w, zp + g.state, g.size, F, zd);
      if (zpdot)
        for (int j = 0; j < g.size; ++j) zpdot[g.state + j] = zd[j];
    } else {
      stribeck_friction(*g.law, w, g.size, F);
    }
    // The joint's friction torque opposes its rate: the generalised force on x is -Jp^T F.
    for (int j = 0; j < g.size; ++j) {
      Q -= Jp.row(g.row + j).transpose() * F[j];
      P += F[j] * w[j];
    }
  }
  if (power) *power = P;
  return Q;
}

TaskVector EffectsPlant::dynamics(double t, const KinematicState& s, const TaskVector& xdot,
                                  const JointVector& f, const double* z, double* zdot) const {
  const int nb = base_states();
  const double* ze = z ? z + nb : nullptr;
  double* zed = zdot ? zdot + nb : nullptr;
  const ActuatorDynamics& a = e_.actuator;
  // The actuator chain: rate limit, saturation, lag.
  JointVector fr = f;
  if (layout_.rate >= 0)
    for (int i = 0; i < nq_; ++i) {
      fr(i) = ze[layout_.rate + i];
      zed[layout_.rate + i] = clamp_abs((f(i) - fr(i)) / a.rate_time_constant_s, a.rate_limit);
    }
  JointVector fs = fr;
  if (a.force_limit > 0.0)
    for (int i = 0; i < nq_; ++i) fs(i) = clamp_abs(fr(i), a.force_limit);
  JointVector fa = fs;
  if (layout_.lag >= 0) {
    const double w = 2.0 * kPi * a.bandwidth_hz;
    for (int i = 0; i < nq_; ++i) {
      fa(i) = ze[layout_.lag + i];
      zed[layout_.lag + i] = w * (fs(i) - fa(i));
      // The lag's output stays within the limit; the clamp only removes the integrator's
      // round-off beyond it.
      if (a.force_limit > 0.0) fa(i) = clamp_abs(fa(i), a.force_limit);
    }
  }
  const JointVector qdot = mul(s.J, xdot);
  // The transmission: the joint receives the spring-damper's force.
  JointVector f_joint = fa;
  if (layout_.mode >= 0) {
    const double k = e_.mode.stiffness(), c = e_.mode.damping(), mm = e_.mode.motor_mass;
    for (int i = 0; i < nq_; ++i) {
      const double qm = ze[layout_.mode + i], qmd = ze[layout_.mode + nq_ + i];
      f_joint(i) = k * (qm - s.q(i)) + c * (qmd - qdot(i));
      zed[layout_.mode + i] = qmd;
      zed[layout_.mode + nq_ + i] = (fa(i) + e_.mode.motor_gravity(i) - f_joint(i)) / mm;
    }
  }
  // Friction in the actuated joints, at the joint's rate.
  if (e_.actuated.enabled()) {
    for (int i = 0; i < nq_; ++i) {
      double F = 0.0;
      const double v = qdot(i);
      if (layout_.lugre >= 0) {
        lugre_friction(e_.actuated, &v, ze + layout_.lugre + i, 1, &F, zed + layout_.lugre + i);
      } else {
        stribeck_friction(e_.actuated, &v, 1, &F);
      }
      f_joint(i) -= F;
    }
  }
  // Generalised forces on x: the passive joints' friction and the force pulse.
  TaskVector Q = TaskVector::Zero(machine().nv());
  if (passive_)
    Q += passive_force(s, xdot, layout_.passive >= 0 ? ze + layout_.passive : nullptr,
                       layout_.passive >= 0 ? zed + layout_.passive : nullptr, nullptr);
  const Disturbances& d = e_.disturbances;
  if (d.pulse() && t >= d.pulse_start_s && t < d.pulse_start_s + d.pulse_duration_s)
    Q += d.pulse_force_N;
  if (passive_ || d.pulse()) f_joint += s.J_inv.transpose() * Q;  // J^-T Q: the same power
  const Plant& p = d.payload() && t >= d.payload_time_s ? *loaded_ : *base_;
  return p.dynamics(t, s, xdot, f_joint, z, zdot);
}

void EffectsPlant::initial_state(const KinematicState& s, const TaskVector& xdot,
                                 const JointVector& f0, double* z) const {
  base_->initial_state(s, xdot, f0, z);
  double* ze = z + base_states();
  const JointVector qdot = mul(s.J, xdot);
  // The force the joints need at the start: the rigid machine's plus the friction in steady
  // sliding (LuGre's bristles at their steady state).
  JointVector need = f0;
  if (e_.actuated.enabled())
    for (int i = 0; i < nq_; ++i) {
      const double v = qdot(i);
      double F = 0.0;
      if (layout_.lugre >= 0) {
        lugre_steady_state(e_.actuated, &v, 1, ze + layout_.lugre + i);
        double zd = 0.0;
        lugre_friction(e_.actuated, &v, ze + layout_.lugre + i, 1, &F, &zd);
      } else {
        stribeck_friction(e_.actuated, &v, 1, &F);
      }
      need(i) += F;
    }
  if (passive_) {
    if (layout_.passive >= 0) {
      PassiveJacobian Jp;
      machine().passive_jacobian(s, Jp);
      for (int k = 0; k < n_groups_; ++k) {
        const Group& g = groups_[static_cast<std::size_t>(k)];
        if (g.state < 0) continue;
        double w[3];
        for (int j = 0; j < g.size; ++j) w[j] = Jp.row(g.row + j).dot(xdot);
        lugre_steady_state(*g.law, w, g.size, ze + layout_.passive + g.state);
      }
    }
    need -= s.J_inv.transpose() *
            passive_force(s, xdot, layout_.passive >= 0 ? ze + layout_.passive : nullptr, nullptr,
                          nullptr);
  }
  const double lim = e_.actuator.force_limit;
  for (int i = 0; i < nq_; ++i) {
    // With a mode, the spring carries what the joint needs and the actuator also holds the motor
    // side's weight: f_a = need - m_m g_q, the motor side at rest under both.
    const double fa = layout_.mode >= 0 ? need(i) - e_.mode.motor_gravity(i) : need(i);
    const double fi = lim > 0.0 ? clamp_abs(fa, lim) : fa;
    if (layout_.rate >= 0) ze[layout_.rate + i] = fi;
    if (layout_.lag >= 0) ze[layout_.lag + i] = fi;
    if (layout_.mode >= 0) {
      ze[layout_.mode + i] = s.q(i) + (fi + e_.mode.motor_gravity(i)) / e_.mode.stiffness();
      ze[layout_.mode + nq_ + i] = qdot(i);
    }
  }
}

double EffectsPlant::fastest_rate_rad_s() const {
  double r = base_->fastest_rate_rad_s();
  const double m = joint_mass_;
  const auto law_rate = [&](const FrictionLaw& f) {
    if (!f.enabled()) return 0.0;
    double v = f.viscous / m;
    if (f.lugre())
      v = std::max({v, std::sqrt(f.sigma0 / m), f.sigma1 / m});
    else if (f.smoothing_velocity > 0.0)
      v = std::max(v, std::max(f.coulomb, f.stiction) / (f.smoothing_velocity * m));
    return v;
  };
  r = std::max(
      {r, law_rate(e_.actuated), law_rate(e_.passive_rotation), law_rate(e_.passive_slide)});
  if (e_.actuator.rate_limit > 0.0) r = std::max(r, 1.0 / e_.actuator.rate_time_constant_s);
  if (e_.actuator.bandwidth_hz > 0.0) r = std::max(r, 2.0 * kPi * e_.actuator.bandwidth_hz);
  if (e_.mode.enabled())
    r = std::max(r, 2.0 * kPi * e_.mode.frequency_hz * std::sqrt(1.0 + e_.mode.motor_mass / m));
  return r;
}

void EffectsPlant::joint_readings(const KinematicState& s, const TaskVector& xdot, const double* z,
                                  JointVector& q, JointVector& qdot) const {
  if (layout_.mode >= 0 && e_.mode.encoder_on_motor) {
    const double* ze = z + base_states();
    q.resize(nq_);
    qdot.resize(nq_);
    for (int i = 0; i < nq_; ++i) {
      q(i) = ze[layout_.mode + i];
      qdot(i) = ze[layout_.mode + nq_ + i];
    }
    return;
  }
  base_->joint_readings(s, xdot, z, q, qdot);
}

Plant::HeldRange EffectsPlant::held_states() const {
  // The rate state and the lag are consecutive in the layout (rate, then lag).
  const int first = layout_.rate >= 0 ? layout_.rate : layout_.lag;
  if (first < 0) return {};
  return {base_states() + first, (layout_.rate >= 0 ? nq_ : 0) + (layout_.lag >= 0 ? nq_ : 0)};
}

namespace {

struct ChainHold final : Plant::Hold {
  double t0 = 0;
  std::array<HeldChain, kMaxDof> axis;
};

}  // namespace

std::unique_ptr<Plant::Hold> EffectsPlant::create_hold() const {
  if (held_states().count == 0) return nullptr;
  return std::make_unique<ChainHold>();
}

void EffectsPlant::hold(double t0, const JointVector& f, const double* z, Hold& h) const {
  auto& c = static_cast<ChainHold&>(h);
  const ActuatorDynamics& a = e_.actuator;
  const ChainParameters p{a.rate_limit, a.rate_time_constant_s, a.force_limit,
                          layout_.lag >= 0 ? 2.0 * kPi * a.bandwidth_hz : 0.0};
  const double* ze = z + base_states();
  c.t0 = t0;
  for (int i = 0; i < nq_; ++i) {
    const double r0 = layout_.rate >= 0 ? ze[layout_.rate + i] : f(i);
    const double a0 = layout_.lag >= 0 ? ze[layout_.lag + i] : 0.0;
    c.axis[static_cast<std::size_t>(i)] = HeldChain(p, f(i), r0, a0);
  }
}

void EffectsPlant::held_at(const Hold& h, double t, double* z) const {
  const auto& c = static_cast<const ChainHold&>(h);
  double* ze = z + base_states();
  for (int i = 0; i < nq_; ++i) {
    double r = 0, fa = 0;
    c.axis[static_cast<std::size_t>(i)].at(t - c.t0, r, fa);
    if (layout_.rate >= 0) ze[layout_.rate + i] = r;
    if (layout_.lag >= 0) ze[layout_.lag + i] = fa;
  }
}

double EffectsPlant::next_event(double t) const {
  double e = base_->next_event(t);
  const Disturbances& d = e_.disturbances;
  const auto consider = [&](double te) {
    if (te > t) e = std::min(e, te);
  };
  if (d.payload()) consider(d.payload_time_s);
  if (d.pulse()) {
    consider(d.pulse_start_s);
    consider(d.pulse_start_s + d.pulse_duration_s);
  }
  return e;
}

FrictionPower EffectsPlant::friction_power(const KinematicState& s, const TaskVector& xdot,
                                           const double* z) const {
  FrictionPower p;
  const double* ze = z + base_states();
  const JointVector qdot = mul(s.J, xdot);
  if (e_.actuated.enabled())
    for (int i = 0; i < nq_; ++i) {
      const double v = qdot(i);
      double F = 0.0, zd = 0.0;
      if (layout_.lugre >= 0) {
        const double zi = ze[layout_.lugre + i];
        lugre_friction(e_.actuated, &v, &zi, 1, &F, &zd);
        p.bristle_rate += e_.actuated.sigma0 * zi * zd;
      } else {
        stribeck_friction(e_.actuated, &v, 1, &F);
      }
      p.actuated += F * v;
    }
  if (passive_) {
    double zpd[kMaxPassiveRates] = {};
    const double* zp = layout_.passive >= 0 ? ze + layout_.passive : nullptr;
    passive_force(s, xdot, zp, zp ? zpd : nullptr, &p.passive);
    for (int k = 0; k < n_groups_; ++k) {
      const Group& g = groups_[static_cast<std::size_t>(k)];
      if (g.state < 0) continue;
      for (int j = 0; j < g.size; ++j)
        p.bristle_rate += g.law->sigma0 * zp[g.state + j] * zpd[g.state + j];
    }
  }
  return p;
}

}  // namespace pkmlab::effects
