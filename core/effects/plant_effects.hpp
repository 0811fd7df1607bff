// What the paper left out, on the plant side (docs/MODEL.md section 7): friction in the actuated
// and the passive joints, actuator dynamics and limits, a structural mode per axis, payload steps
// and force pulses on the platform. EffectsPlant decorates any Plant through the Plant interface
// (its internal states after the base plant's); the controllers keep their models. Every effect
// is off by default, and a PlantEffects with nothing on is never wrapped (experiments/config/
// effects.cpp), so the ideal loop's results stay what they are.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "core/effects/actuator_chain.hpp"
#include "core/effects/friction.hpp"
#include "core/plant.hpp"

namespace pkmlab::effects {

// Per actuator, in this order: a rate limit on the command, force saturation, a first-order lag
// (the force loop's bandwidth). The plant receives the lag's output.
struct ActuatorDynamics {
  double rate_limit = 0.0;             // |df/dt| of the command (N/s or N m/s); 0: none
  double rate_time_constant_s = 1e-4;  // the limiter tracks the command at 1/tau within the limit
  double force_limit = 0.0;            // |f| (N or N m); 0: none
  double bandwidth_hz = 0.0;           // first-order lag 1 / (1 + s / (2 pi f_bw)); 0: none
  bool enabled() const { return rate_limit > 0.0 || force_limit > 0.0 || bandwidth_hz > 0.0; }
};

// A two-mass model per axis: a motor-side mass m_m (kg, or kg m^2 for a revolute joint) drives
// the joint through a spring k and damper c; f = sqrt(k / m_m) / (2 pi) with the joint locked,
// zeta = c / (2 sqrt(k m_m)). The motor side is part of the drive's own inertia, moved out of
// the rigid body (docs/MODEL.md section 7.3): a configuration gives motor_fraction, and the
// plant factory (experiments/config/effects.hpp make_effects_plant) sets motor_mass =
// motor_fraction x Machine::drive_inertia() and builds the base plant on
// Machine::without_drive_inertia(motor_fraction). EffectsPlant itself adds motor_mass to
// whatever base plant it is given.
struct StructuralMode {
  double frequency_hz = 0.0;  // 0: none (the drive is rigid)
  double damping_ratio = 0.0;
  double motor_fraction = 0.0;  // of the machine's drive inertia, on the motor side
  double motor_mass = 0.0;
  // Gravity's force on the motor side at each joint (N or N m: m_m g . axis on a slide, the
  // weight the rigid body no longer carries; DriveInertia::gravity x motor_mass).
  JointVector motor_gravity;      // nq values (set with motor_mass)
  bool encoder_on_motor = false;  // the encoder reads the motor side (else the joint side)
  bool enabled() const { return frequency_hz > 0.0; }
  double stiffness() const {
    const double w = 2.0 * 3.14159265358979323846 * frequency_hz;
    return motor_mass * w * w;
  }
  double damping() const { return 2.0 * damping_ratio * std::sqrt(stiffness() * motor_mass); }
};

// A payload added to the platform at a time, and one force pulse on the platform.
struct Disturbances {
  double payload_kg = 0.0;  // 0: none
  double payload_time_s = 0.0;
  TaskVector pulse_force_N;  // a task-space force (N); empty or zero: none
  double pulse_start_s = 0.0, pulse_duration_s = 0.0;
  bool payload() const { return payload_kg != 0.0; }
  bool pulse() const {
    return pulse_force_N.size() > 0 && pulse_force_N.squaredNorm() > 0.0 && pulse_duration_s > 0.0;
  }
};

struct PlantEffects {
  FrictionLaw actuated;          // in the actuated joints (at the joint's rate)
  FrictionLaw passive_rotation;  // the passive joints' turning rates (R, C rotation; ball joints)
  FrictionLaw passive_slide;     // the passive joints' sliding rates (C slide)
  ActuatorDynamics actuator;
  StructuralMode mode;
  Disturbances disturbances;
  bool any() const {
    return actuated.enabled() || passive_rotation.enabled() || passive_slide.enabled() ||
           actuator.enabled() || mode.enabled() || disturbances.payload() || disturbances.pulse();
  }
};

// Where each effect's states lie in the decorator's part of z (-1: absent).
struct EffectsLayout {
  int lugre = -1;    // 3: the actuated joints' bristles
  int rate = -1;     // 3: the rate-limited command
  int lag = -1;      // 3: the lag's output (the actuator force)
  int mode = -1;     // 6: motor-side positions, then velocities
  int passive = -1;  // the passive LuGre bristles (one per passive rate row that has LuGre)
  int passive_size = 0;
  int size = 0;
};

// Friction power and what it needs, for tests and diagnostics (not used by the right-hand side).
struct FrictionPower {
  double actuated = 0.0;      // F_a . q_dot (W)
  double passive = 0.0;       // sum over passive joints F_p . w (W)
  double bristle_rate = 0.0;  // d/dt sum sigma_0 |z|^2 / 2 (W), LuGre only
};

class EffectsPlant final : public Plant {
 public:
  // `base` is the ideal plant; `loaded` the same plant of the machine with the payload (required
  // when effects.disturbances.payload(), else null). Throws Error for inconsistent arguments.
  EffectsPlant(std::unique_ptr<Plant> base, std::unique_ptr<Plant> loaded, const PlantEffects& e);

  const Machine& machine() const override { return base_->machine(); }
  void kinematics(const TaskPose& x, KinematicState& s) const override { base_->kinematics(x, s); }
  TaskVector acceleration(const KinematicState& s, const TaskVector& xdot,
                          const JointVector& f) const override;
  std::string name() const override { return base_->name() + "+effects"; }
  int state_size() const override { return base_->state_size() + layout_.size; }
  void initial_state(const KinematicState& s, const TaskVector& xdot, const JointVector& f0,
                     double* z) const override;
  TaskVector dynamics(double t, const KinematicState& s, const TaskVector& xdot,
                      const JointVector& f, const double* z, double* zdot) const override;
  double fastest_rate_rad_s() const override;
  void joint_readings(const KinematicState& s, const TaskVector& xdot, const double* z,
                      JointVector& q, JointVector& qdot) const override;
  bool reads_joints() const override {
    return !(layout_.mode >= 0 && e_.mode.encoder_on_motor) && base_->reads_joints();
  }
  // The actuator chain's states (rate limit, lag) in closed form under a held command.
  HeldRange held_states() const override;
  std::unique_ptr<Hold> create_hold() const override;
  void hold(double t0, const JointVector& f, const double* z, Hold& h) const override;
  void held_at(const Hold& h, double t, double* z) const override;
  double next_event(double t) const override;

  const PlantEffects& effects() const { return e_; }
  const Plant& base() const { return *base_; }
  // The decorator's states start at z + base_states().
  int base_states() const { return base_->state_size(); }
  const EffectsLayout& layout() const { return layout_; }
  // Whether any actuator's command, after the rate limit, exceeds the force limit, given the
  // commanded force and the plant's states (false without a force limit).
  bool saturated(const JointVector& f_command, const double* z) const;
  // The force the actuators apply (after rate limit, saturation, lag) at the states z.
  JointVector actuator_force(const JointVector& f_command, const double* z) const;
  // The friction power at a state (s, x_dot, z), for the energy balance.
  FrictionPower friction_power(const KinematicState& s, const TaskVector& xdot,
                               const double* z) const;

 private:
  struct Group {
    int row = 0, size = 1;  // rows of the passive Jacobian
    const FrictionLaw* law = nullptr;
    int state = -1;  // its LuGre states in the passive block (-1: Stribeck model)
  };
  // The passive joints' generalised force on x (N) and, for LuGre, the bristles' rates.
  TaskVector passive_force(const KinematicState& s, const TaskVector& xdot, const double* zp,
                           double* zpdot, double* power) const;

  std::unique_ptr<Plant> base_, loaded_;
  PlantEffects e_;
  EffectsLayout layout_;
  int nq_ = 3;  // the machine's actuated joints
  std::array<Group, kMaxPassiveRates> groups_{};
  int n_groups_ = 0;
  bool passive_ = false;
  double joint_mass_ = 1.0;  // the lightest joint-space inertia at home (for fastest_rate)
};

}  // namespace pkmlab::effects
