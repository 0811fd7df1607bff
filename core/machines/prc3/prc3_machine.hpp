// The 3-PRC translational PKM of Li & Xu (2009) behind the machine interface (core/machine.hpp):
// geometry and Table 1 (geometry.hpp), closed-form IK and Newton FK (kinematics.hpp), the
// simplified model with the mass-distribution factor w (simplified_model.hpp) and the
// rigid-body virtual prototype (rigid_body_model.hpp). docs/MODEL.md sections 1-5.
#pragma once

#include <memory>

#include "core/machine.hpp"
#include "core/machines/kinematic_machine.hpp"
#include "core/machines/prc3/geometry.hpp"
#include "core/machines/prc3/kinematics.hpp"
#include "core/machines/prc3/rigid_body_model.hpp"
#include "core/machines/prc3/simplified_model.hpp"

namespace pkmlab::prc3 {

// The parameters of a configuration file, in reading order: [machine] a, b, l, alpha_deg,
// d_max, s_max, g; [masses] m_p, m_s, m_l; [prototype] leg_com_fraction, leg_inertia ("rod" =
// m_l l^2 / 12); [model] mass_factor_w, ml_reading ("consistent" | "printed").
std::shared_ptr<const ParameterSpecs> parameter_specs();
// The registry's factory. Throws ParameterError naming the parameter.
MachinePtr make(const ParameterSet& values);

class Prc3Machine final : public KinematicMachine<Prc3Machine, State> {
 public:
  // From typed parts (the prototype's and the model's masses and g are the machine's).
  static std::shared_ptr<const Prc3Machine> make(const MachineParams& machine,
                                                 const RigidBodyModel& prototype,
                                                 const SimplifiedModel& model);
  // From a parameter set of parameter_specs(); validates.
  explicit Prc3Machine(const ParameterSet& values);

  const Geometry& geometry() const { return geom_; }
  const RigidBodyModel& prototype() const { return proto_; }
  const SimplifiedModel& model() const { return model_; }

  std::string type() const override { return "prc3"; }
  MachinePtr with_parameters(const ParameterSet& p) const override;
  MachinePtr with_lumped_prototype() const override;
  std::string platform_mass_parameter() const override { return "masses.m_p"; }
  // The slider (forcer, carriage, scale) moves along its joint: all of m_s is the drive's.
  DriveInertia drive_inertia() const override {
    const Vec3 g = gravity();
    return {{"masses.m_s"},
            1.0,
            parameters()["masses.m_s"],
            Vec3(g.dot(geom_.d0(0)), g.dot(geom_.d0(1)), g.dot(geom_.d0(2)))};
  }
  double moving_mass(const ParameterSet& p, double payload_kg) const override;

  TaskPose home() const override { return geom_.home(); }
  Vec3 gravity() const override { return Vec3(0.0, -geom_.params().g, 0.0); }
  const JointInfos& joints() const override { return joints_; }
  void check_joint_limits(const KinematicState& s) const override;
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
  struct Parts {
    MachineParams machine;
    RigidBodyModel prototype;
    SimplifiedModel model;
  };
  static Parts parts_of(const ParameterSet& values);
  Prc3Machine(const Parts& parts, const ParameterSet& values);
  Prc3Machine(const MachineParams& machine, const RigidBodyModel& prototype,
              const SimplifiedModel& model, const ParameterSet& values);

  Geometry geom_;
  RigidBodyModel proto_;
  SimplifiedModel model_;
  JointInfos joints_ = JointInfos(3);
  double c_lower_ = 0, c_upper_ = 0;  // the C joints' stroke range (m)
};

}  // namespace pkmlab::prc3
