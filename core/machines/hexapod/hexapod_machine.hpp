// The Gough-Stewart platform (hexapod; six SPS legs, orientation in the task space) behind the
// machine interface (core/machine.hpp): geometry and parameters (geometry.hpp; Harib &
// Srinivasan's machine-tool hexapod by default), closed-form IK and Newton FK on SE(3)
// (kinematics.hpp), the simplified model with the leg mass factor w (simplified_model.hpp), the
// rigid-body virtual prototype (rigid_body_model.hpp) and its base parameters
// (base_parameters.hpp). docs/MODEL.md section 10.
#pragma once

#include <memory>

#include "core/machine.hpp"
#include "core/machines/hexapod/geometry.hpp"
#include "core/machines/hexapod/kinematics.hpp"
#include "core/machines/hexapod/rigid_body_model.hpp"
#include "core/machines/hexapod/simplified_model.hpp"

namespace pkmlab::hexapod {

// The parameters of a configuration file, in reading order: [machine] r_b, r_p, beta_b_deg,
// beta_p_deg, home_z, L_min, L_max, cone_max_deg, min_clearance, g; [masses] m_platform,
// m_cylinder, m_rod; [inertia] platform_ixx, platform_iyy, platform_izz; [prototype]
// cylinder_com, cylinder_inertia, cylinder_axial_inertia, rod_com, rod_inertia,
// rod_axial_inertia; [model] mass_factor_w.
std::shared_ptr<const ParameterSpecs> parameter_specs();
// The registry's factory. Throws ParameterError naming the parameter.
MachinePtr make(const ParameterSet& values);

class HexapodMachine final : public Machine {
 public:
  // From a parameter set of parameter_specs(); validates.
  explicit HexapodMachine(const ParameterSet& values);

  const Geometry& geometry() const { return geom_; }
  const RigidBodyModel& prototype() const { return proto_; }
  const SimplifiedModel& model() const { return model_; }
  static const State& state(const KinematicState& s) { return static_cast<const State&>(s); }
  static State& state(KinematicState& s) { return static_cast<State&>(s); }

  std::string type() const override { return "hexapod"; }
  MachinePtr with_parameters(const ParameterSet& p) const override;
  MachinePtr with_lumped_prototype() const override;
  std::string platform_mass_parameter() const override { return "masses.m_platform"; }
  std::vector<std::string> platform_inertia_parameters() const override {
    return {"inertia.platform_ixx", "inertia.platform_iyy", "inertia.platform_izz"};
  }
  double moving_mass(const ParameterSet& p, double payload_kg) const override;

  TaskPose home() const override;
  const TaskSpace& task_space() const override;
  Vec3 gravity() const override { return Vec3(0.0, 0.0, -geom_.params().g); }
  const JointInfos& joints() const override { return joints_; }
  std::unique_ptr<KinematicState> create_state() const override {
    return std::make_unique<State>();
  }
  void kinematics(const TaskPose& p, KinematicState& s,
                  const SingularityLimits& limits) const override;
  JointVector inverse_kinematics(const TaskPose& p) const override;
  FkResult forward_kinematics(const JointVector& q, const TaskPose& guess,
                              const FkOptions& options) const override;
  // The legs' lengths, then each spherical joint's angle off its axis (the base's normal at B_i,
  // the platform's at P_i) against cone_max, then every two legs' axes at least min_clearance
  // apart.
  void check_joint_limits(const KinematicState& s) const override;
  JointVector jdot_times_xdot(const KinematicState& s, const TaskVector& xdot) const override;
  Jacobian jdot(const KinematicState& s, const TaskVector& xdot) const override;
  SingularityMeasures singularity_measures(const KinematicState& s) const override;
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
  // No single distal link (each leg is two bodies): its bounds are BaseParameterBounds::bounds,
  // with the catalogue masses and L_min (hexapod_machine.cpp says which).
  BaseParameterBounds prototype_base_bounds() const override;

 private:
  Geometry geom_;
  RigidBodyModel proto_;
  SimplifiedModel model_;
  JointInfos joints_ = JointInfos(6);
};

}  // namespace pkmlab::hexapod
