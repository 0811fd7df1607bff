// The Delta robot (Clavel's three-arm translational PKM with parallelogram forearms) behind the
// machine interface (core/machine.hpp): geometry and parameters (geometry.hpp; the 3-DOF Autonox
// RL5-1450 of CIIRC by default), closed-form IK, Newton and three-sphere FK (kinematics.hpp), the
// simplified model with the forearm mass factor w (simplified_model.hpp) and the rigid-body
// virtual prototype (rigid_body_model.hpp). docs/MODEL.md section 6.
#pragma once

#include <memory>

#include "core/machine.hpp"
#include "core/machines/delta/geometry.hpp"
#include "core/machines/delta/kinematics.hpp"
#include "core/machines/delta/rigid_body_model.hpp"
#include "core/machines/delta/simplified_model.hpp"
#include "core/machines/kinematic_machine.hpp"

namespace pkmlab::delta {

// The parameters of a configuration file, in reading order: [machine] r0, r3, l1, l2, q_min_deg,
// q_max_deg, g; [masses] m_platform, m_arm, m_elbow, m_bar; [arm] com_distance, inertia; [drive]
// gear_ratio, gearbox_inertia, motor_inertia; [prototype] forearm_com_fraction, bar_inertia,
// bar_axial_inertia; [model] mass_factor_w.
std::shared_ptr<const ParameterSpecs> parameter_specs();
// The registry's factory. Throws ParameterError naming the parameter.
MachinePtr make(const ParameterSet& values);

class DeltaMachine final : public KinematicMachine<DeltaMachine, State> {
 public:
  // From a parameter set of parameter_specs(); validates.
  explicit DeltaMachine(const ParameterSet& values);

  const Geometry& geometry() const { return geom_; }
  const RigidBodyModel& prototype() const { return proto_; }
  const SimplifiedModel& model() const { return model_; }

  std::string type() const override { return "delta"; }
  MachinePtr with_parameters(const ParameterSet& p) const override;
  MachinePtr with_lumped_prototype() const override;
  std::string platform_mass_parameter() const override { return "masses.m_platform"; }
  // The gearbox and the motor, reflected to the arm: ratio^2 (J_gearbox + J_motor).
  DriveInertia drive_inertia() const override {
    return {{"drive.gearbox_inertia", "drive.motor_inertia"},
            geom_.params().arm.gear_ratio * geom_.params().arm.gear_ratio,
            geom_.params().arm.reflected_inertia(),
            Vec3::Zero()};
  }
  double moving_mass(const ParameterSet& p, double payload_kg) const override;

  TaskPose home() const override { return Geometry::home(); }
  Vec3 gravity() const override { return Vec3(0.0, 0.0, -geom_.params().g); }
  const JointInfos& joints() const override { return joints_; }
  const std::vector<PassiveRateInfo>& passive_rates() const override;
  void passive_jacobian(const KinematicState& s, PassiveJacobian& Jp) const override;
  std::unique_ptr<Trajectory> default_trajectory() const override;
  MassDistributionInfo mass_distribution() const override;
  MechanismDrawing drawing(const KinematicState& s) const override;  // drawing.cpp

  void task_space_dynamics(const KinematicState& s, const TaskVector& xdot,
                           TaskSpaceDynamics& out) const override;
  void regressor(const KinematicState& s, const TaskVector& xdot, const TaskVector& a,
                 const TaskVector& v, Regressor& Y) const override;
  ParamVector theta() const override;
  std::vector<std::string> theta_names() const override;
  JointVector per_leg_inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                       const TaskVector& xddot,
                                       const JointVector& w) const override;

  void prototype_dynamics(const KinematicState& s, const TaskVector& xdot,
                          RigidBodyDynamics& out) const override;
  double kinetic_energy(const KinematicState& s, const TaskVector& xdot) const override;
  double potential_energy(const KinematicState& s) const override;

  std::vector<std::string> prototype_base_names() const override;
  ParamVector prototype_base_theta() const override;
  void prototype_regressor(const KinematicState& s, const TaskVector& xdot, const TaskVector& xddot,
                           Regressor& Y) const override;
  ParamVector lumped_in_base(const ParamVector& theta) const override;
  BaseParameterBounds prototype_base_bounds() const override;

 private:
  Geometry geom_;
  RigidBodyModel proto_;
  SimplifiedModel model_;
  JointInfos joints_ = JointInfos(3);
};

}  // namespace pkmlab::delta
