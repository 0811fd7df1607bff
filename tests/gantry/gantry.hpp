// A machine that exists only in the tests: a Cartesian gantry, three stacked prismatic axes
// (carriage X of mass m_x moves along x; carriage Y of mass m_y rides on it along y; the quill
// with the platform, m_z, rides on Y along z against gravity -g z), added to pkmlab through the
// public registration call alone (register_machine), as a user's own machine is. Everything is
// trivially checkable: q = p - home, J = I, J_dot = 0, and
//   M = diag(m_x + m_y + m_z, m_y + m_z, m_z),  C = 0,  G = (0, 0, m_z g),
// for the prototype and the simplified model alike (theta = the three diagonal masses). It has
// no distal links, so the model's w (kept for the interface) enters nothing.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/machine.hpp"
#include "core/machines/fixed_state.hpp"
#include "core/machines/kinematic_machine.hpp"
#include "core/trajectory.hpp"

namespace pkmlab::testing::gantry {

struct Geometry {
  double stroke = 0.3;  // each axis moves in [-stroke, stroke] about home (m)
  double g = 9.81;
  double m_x = 6.0, m_y = 3.0, m_z = 1.5;  // kg
  Vec3 home() const { return Vec3(0.0, 0.0, 0.5); }
};

// Its kinematics in fixed-size types (pf, qf, Jf, Jf_inv); compute_kinematics publishes them.
struct State final : FixedKinematicState<3> {
  Vec3 lambda = Vec3::Ones();  // the legs' lambda of core/machines/leg_kinematics.hpp
};

// The machine's kinematics (found by KinematicMachine through argument-dependent lookup).
void compute_kinematics(const Geometry& g, const Vec3& p, State& s,
                        const SingularityLimits& limits);
Vec3 inverse_kinematics(const Geometry& g, const Vec3& p);
FkResult forward_kinematics(const Geometry& g, const Vec3& q, const Vec3& guess,
                            const FkOptions& options);
Vec3 jdot_times_xdot(const Geometry& g, const State& s, const TaskVector& xdot);
Mat3 jdot(const Geometry& g, const State& s, const TaskVector& xdot);
SingularityMeasures singularity_measures(const State& s);

// Its default trajectory G1: a circle of 40 mm in x-y and 20 mm up and down in z, 2 s.
class G1Trajectory final : public Trajectory {
 public:
  TrajectoryPoint sample(double t) const override;
  double duration() const override { return 2.0; }
  std::string name() const override { return "gantry_g1"; }
};

std::shared_ptr<const ParameterSpecs> parameter_specs();
MachinePtr make(const ParameterSet& values);

class GantryMachine final : public KinematicMachine<GantryMachine, State> {
 public:
  explicit GantryMachine(const ParameterSet& values);
  const Geometry& geometry() const { return geom_; }

  std::string type() const override { return "gantry"; }
  MachinePtr with_parameters(const ParameterSet& p) const override { return make(p); }
  MachinePtr with_lumped_prototype() const override { return make(parameters()); }
  std::string platform_mass_parameter() const override { return "masses.m_z"; }
  double moving_mass(const ParameterSet& p, double payload_kg) const override;
  TaskPose home() const override { return geom_.home(); }
  Vec3 gravity() const override { return Vec3(0.0, 0.0, -geom_.g); }
  const JointInfos& joints() const override { return joints_; }
  const std::vector<PassiveRateInfo>& passive_rates() const override;
  void passive_jacobian(const KinematicState&, PassiveJacobian& Jp) const override {
    Jp.resize(0, 3);
  }
  std::unique_ptr<Trajectory> default_trajectory() const override;
  MassDistributionInfo mass_distribution() const override;
  MechanismDrawing drawing(const KinematicState& s) const override;

  void task_space_dynamics(const KinematicState& s, const TaskVector& xdot,
                           TaskSpaceDynamics& out) const override;
  void regressor(const KinematicState& s, const TaskVector& xdot, const TaskVector& a,
                 const TaskVector& v, Regressor& Y) const override;
  ParamVector theta() const override;
  std::vector<std::string> theta_names() const override { return {"M_xx", "M_yy", "M_zz"}; }
  JointVector per_leg_inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                       const TaskVector& xddot, const JointVector&) const override {
    return simplified_inverse_dynamics(s, xdot, xddot);
  }
  void prototype_dynamics(const KinematicState& s, const TaskVector& xdot,
                          RigidBodyDynamics& out) const override;
  double kinetic_energy(const KinematicState& s, const TaskVector& xdot) const override;
  double potential_energy(const KinematicState& s) const override;
  std::vector<std::string> prototype_base_names() const override { return theta_names(); }
  ParamVector prototype_base_theta() const override { return theta(); }
  void prototype_regressor(const KinematicState& s, const TaskVector& xdot, const TaskVector& xddot,
                           Regressor& Y) const override {
    regressor(s, xdot, xddot, xdot, Y);
  }
  ParamVector lumped_in_base(const ParamVector& theta) const override { return theta; }
  BaseParameterBounds prototype_base_bounds() const override;

 private:
  Geometry geom_;
  JointInfos joints_ = JointInfos(3);
};

// Adds the gantry to the machine registry (register_machine), once; for the tests' binaries
// before their test lists are built.
void register_gantry();

}  // namespace pkmlab::testing::gantry
