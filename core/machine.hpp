// The machine interface (docs/ARCHITECTURE.md): what the controllers, the joint sensor, the
// simulator, the metrics and every study see of a parallel kinematic machine. In the spirit of
// Pinocchio's Model / Data:
//   - a Machine is immutable: its geometry and one set of parameters (true masses, the
//     prototype's details, the simplified model's w). Another parameter set is another Machine
//     (with_parameters), so the controllers' perturbed model, a Monte-Carlo trial's true
//     machine and the nominal one are three Machines of one type;
//   - a KinematicState is the per-thread scratch of one machine at one pose (create_state()):
//     the generic part (q, J, J^-1) is read by everyone, the machine's own part only by the
//     machine that filled it.
// A machine is three things: its kinematics (IK, FK with warm start, J = dq/dx, J_dot x_dot,
// singularity measures, home, joints, gravity, passive joint rates), its task-space simplified
// model (M_x, C_x, G_x, the regressor Y and its parameter vector theta, of any length up to
// kMaxModelParameters) and its rigid-body virtual prototype (M, h, energies, its base parameters
// and their regressor). The quantities' spaces are in their types (core/task_space.hpp): a
// TaskPose x, TaskVector velocities and task-space forces, JointVector q and f, Jacobian J; today
// the platform centre (3 translations) and three actuated joints.
//
// Adding a machine: one folder core/machines/<name>/ implementing Machine, and one line in
// core/machines/registry.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/parameters.hpp"
#include "core/task_space.hpp"
#include "core/types.hpp"

namespace pkmlab {

class Trajectory;

// Fixed capacities: the right-hand side never allocates.
inline constexpr int kMaxModelParameters = 16;  // length of theta
inline constexpr int kMaxPassiveRates = 36;     // rows of the passive-joint Jacobian
using ParamVector =
    Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxModelParameters, 1>;
// Y: one row per task coordinate (Y theta is a TaskVector), one column per model parameter.
using Regressor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDof,
                                kMaxModelParameters>;
// Jp: passive rates = Jp x_dot, one column per task coordinate.
using PassiveJacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor,
                                      kMaxPassiveRates, kMaxDof>;

// How a machine's prototype distributes a leg's mass between its ends, for the model validation
// (the search of the prototype's centre-of-mass fraction that gives a target w) and its files.
struct MassDistributionInfo {
  std::string parameter;  // the prototype's fraction parameter ("prototype.leg_com_fraction")
  std::string key;        // its name in result files ("leg_com_fraction")
  std::vector<std::pair<std::string, double>> prototype;  // the prototype's values, by name
  std::vector<std::pair<std::string, double>> kept;       // what the search keeps, by name
  std::string method;                                     // the search, in words
  // The distal link is one body and `parameter` its centre-of-mass fraction c of its length, so
  // the reasoning of docs/MODEL.md section 3 holds (the lumped gravity exact at w = c; the first
  // three `prototype` values: c, the link's centroidal inertia, that of the two point masses).
  // False for legs of several bodies (the hexapod's cylinder and rod).
  bool single_link = true;
};

// One actuated joint.
struct JointInfo {
  std::string name;             // "d1", "q1"
  std::string unit;             // "m" (prismatic) or "rad" (revolute)
  std::string force_unit;       // "N" or "N m"
  double lower = 0, upper = 0;  // the joint's range, in `unit`
};

// The actuated joints, one per JointVector coordinate (nq of them).
using JointInfos = std::vector<JointInfo>;

// One passive-joint rate (a row of the passive-joint Jacobian).
struct PassiveRateInfo {
  std::string name;   // "R1", "C1_slide", ...
  std::string unit;   // "rad/s" or "m/s"
  std::string joint;  // the joint it belongs to ("R1", "C1")
};

// Thresholds below which a configuration is treated as singular. Every machine here has a
// constant-length leg (distal link) per actuator: lambda_i is the leg's unit vector projected on
// the actuated point's direction of motion (an actuator singularity when it vanishes), J_x the
// matrix of the legs' unit vectors (a direct singularity when it degenerates).
struct SingularityLimits {
  double min_abs_lambda = 1e-3;  // |lambda_i|
  double min_abs_det_jx = 1e-6;  // |det J_x|
};

struct SingularityMeasures {
  double min_abs_lambda = 0;  // min_i |lambda_i|
  double det_jx = 0;          // det J_x
  double cond_j = 0;          // 2-norm condition number of J
};

struct FkOptions {
  double tol = 1e-14;  // Newton step norm (m) at which the iteration stops
  int max_iter = 50;
  SingularityLimits limits{};
};

struct FkResult {
  TaskPose p;  // sized by the machine
  int iterations = 0;
};

// A picture of the mechanism at one pose (`pkmlab draw`): straight segments in the task frame
// (m), each in one of five parts drawn in its own style, and the joints as points. Each machine
// names its parts in its own words (the 3-PRC: base, rails, sliders, legs, platform; the Delta:
// base, motor axes, upper arms, forearms, platform).
enum class DrawingPart { Base, Guides, Actuated, Distal, Platform };
inline constexpr int kDrawingParts = 5;
struct DrawingSegment {
  DrawingPart part = DrawingPart::Base;
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
};
struct MechanismDrawing {
  std::array<std::string, kDrawingParts> part_names;  // indexed by DrawingPart
  std::vector<DrawingSegment> segments;
  std::vector<Vec3> joints;  // joint centres, drawn as points
  void add(DrawingPart part, const Vec3& a, const Vec3& b) { segments.push_back({part, a, b}); }
};

// The per-pose scratch (Pinocchio's Data). Machines derive their own, adding what their
// algorithms need; only the machine that created a state may read its derived part.
// create_state() sizes the generic part (zeros of the machine's dimensions).
class KinematicState {
 public:
  virtual ~KinematicState() = default;
  TaskPose p;      // the platform's pose of this state
  JointVector q;   // joint values IK(p)
  Jacobian J;      // q_dot = J x_dot (nq x nv)
  Jacobian J_inv;  // J^-1 (nv x nq)
  void resize(int npose, int nq, int nv) {
    p.setZero(npose);
    q.setZero(nq);
    J.setZero(nq, nv);
    J_inv.setZero(nv, nq);
  }

 protected:
  KinematicState() = default;
  KinematicState(const KinematicState&) = default;
  KinematicState& operator=(const KinematicState&) = default;
};

// The simplified (controllers') model in task space: f_x = M_x x_ddot + C_x x_dot + G_x.
// Sized by the machine that fills it.
struct TaskSpaceDynamics {
  TaskMatrix M;  // M_x
  TaskMatrix C;  // C_x
  TaskVector G;  // G_x
};

// The rigid-body prototype in the generalised coordinates x: M x_ddot + h = J^T f.
struct RigidBodyDynamics {
  TaskMatrix M;
  TaskVector h;  // velocity-product and gravity terms
};

// The drive's part of each actuated joint's inertia (kg on a slide, kg m^2 on a turn): the sum of
// `parameters` times `scale`, `value` with the machine's own parameters. The two-mass drive model
// (core/effects, docs/MODEL.md section 7.3) moves a fraction of it out of the rigid body to the
// drive's motor side, so that the machine's total inertia stays what it is.
struct DriveInertia {
  std::vector<std::string> parameters;  // empty: the machine declares no drive inertia
  double scale = 1.0;
  double value = 0.0;
  // Gravity's generalised force on a unit of drive inertia at each joint (m/s^2 along a slide:
  // g . the joint's axis; 0 for a balanced rotor): the motor side's weight moves with it.
  JointVector gravity;  // nq values (empty: the machine declares no drive inertia)
};

// One more bound of a machine's base parameters: g . theta_b + g0 + sum_j q_j theta_j^2 >= 0
// (q empty: a linear bound), named as it reads ("L_min - c_rod >= 0").
struct BaseParameterBound {
  std::string name;
  ParamVector gradient;   // g, one value per base parameter
  double offset = 0;      // g0
  ParamVector curvature;  // q: empty, or one value per base parameter
};

// What a machine implies for its prototype's base parameters (docs/MODEL.md section 8.2). A
// machine with one distal link per actuator (the 3-PRC's leg, the Delta's forearm pair), its
// catalogue mass m and length L known: the link's centre-of-mass fraction
// c = fraction_gradient . theta_b + fraction_offset must lie in [0, 1], and a body lying between
// its joints has -c (1 - c) m L^2 <= theta_b[inertia_excess] <= 0 (its centroidal inertia is at
// least 0 and at most that of its mass split between its ends). A machine without such a link
// (the hexapod's legs are two bodies each) leaves fraction_gradient empty and states its bounds
// in `bounds`, which any machine may add to.
struct BaseParameterBounds {
  std::vector<int> positive;      // the base parameters that are masses, inertias or moments (> 0)
  ParamVector fraction_gradient;  // empty: no single distal link (the fields below unused)
  double fraction_offset = 0;
  std::string fraction_name;               // "leg_com_fraction", "forearm_com_fraction"
  int inertia_excess = 0;                  // the index of Delta I = I - c (1 - c) m L^2
  double link_mass = 0;                    // m (kg): a leg, a forearm pair
  double link_length = 0;                  // L (m)
  std::vector<BaseParameterBound> bounds;  // further bounds, each checked as it is stated
  bool has_link() const { return fraction_gradient.size() != 0; }
};

class Machine {
 public:
  virtual ~Machine() = default;

  // ---- identity and parameters
  virtual std::string type() const = 0;  // the registry's name: "prc3", "delta"
  // The parameters this machine was built from (derived defaults resolved).
  const ParameterSet& parameters() const { return params_; }
  // The same type with other parameters; throws ParameterError for values that do not describe
  // a machine (field = the parameter's name).
  virtual std::shared_ptr<const Machine> with_parameters(const ParameterSet& p) const = 0;
  // The same machine with one parameter changed (throws like with_parameters).
  std::shared_ptr<const Machine> with_parameter(std::string_view name, double value) const;
  // Every Mass and Inertia parameter multiplied by `factor` (the controllers' perturbed model).
  std::shared_ptr<const Machine> with_masses_scaled(double factor) const;
  // A payload (kg) added to the platform's mass (a true plant's unknown load), centred on the
  // platform's centre of mass; on a machine whose platform turns, with the inertia of a body of
  // radius of gyration `gyration_m` about each axis (kg gyration_m^2 added to each of
  // platform_inertia_parameters()). Throws as with_parameters, and ParameterError for a
  // negative gyration_m or a non-zero one on a machine without platform inertia parameters.
  std::shared_ptr<const Machine> with_payload(double kg, double gyration_m = 0.0) const;
  // The parameters of with_payload on the parameter set `p` of this machine's type (throws
  // ParameterError for the gyration as with_payload).
  ParameterSet with_payload(ParameterSet p, double kg, double gyration_m) const;
  // The parameters holding the platform's principal moments of inertia about its centre of mass
  // (kg m^2); none for a machine whose platform only translates.
  virtual std::vector<std::string> platform_inertia_parameters() const { return {}; }
  // The same machine with a prototype whose distal links (legs, forearms) are two point masses,
  // a fraction w (the simplified model's) of each link's mass at its platform end and 1 - w at
  // its actuated end: the prototype the simplified model describes exactly (a test of both).
  virtual std::shared_ptr<const Machine> with_lumped_prototype() const = 0;
  // The parameter holding the platform's own mass ("masses.m_p").
  virtual std::string platform_mass_parameter() const = 0;
  // The drive's inertia at each actuated joint (the 3-PRC's slider, the Delta's reflected gearbox
  // and motor); none by default.
  virtual DriveInertia drive_inertia() const { return {}; }
  // This machine with `fraction` (in [0, 1]) of drive_inertia() taken out of its rigid body: each
  // of its parameters x (1 - fraction). Throws ParameterError (as with_parameters) when that does
  // not describe a machine, and Error when the machine declares no drive inertia.
  std::shared_ptr<const Machine> without_drive_inertia(double fraction) const;
  // Total moving mass (kg) of a parameter set of this type (need not describe a valid machine):
  // platform plus payload plus every moving body (for reports and uncertainty studies).
  virtual double moving_mass(const ParameterSet& p, double payload_kg) const = 0;

  // ---- kinematics
  virtual TaskPose home() const = 0;
  // How its poses combine (differences, steps, rates) and the names of its task coordinates;
  // R^3 (x, y, z) by default.
  virtual const TaskSpace& task_space() const { return TaskSpace::translation(); }
  int nv() const { return task_space().nv(); }  // task-space dimension
  int npose() const { return task_space().npose(); }
  int nq() const { return static_cast<int>(joints().size()); }  // actuated joints
  // "p = [x, y, z] m" (with orientation: then "angles = [roll, pitch, yaw] deg"), for messages.
  std::string pose_text(const TaskPose& x) const;
  virtual Vec3 gravity() const = 0;  // the gravity vector (m/s^2), e.g. (0, -g, 0)
  virtual const JointInfos& joints() const = 0;
  virtual std::unique_ptr<KinematicState> create_state() const = 0;
  // Closed-form inverse kinematics at p with J and J^-1; fills `s` (created by this machine's
  // type). Throws KinematicsError (Unreachable, Singular).
  virtual void kinematics(const TaskPose& p, KinematicState& s,
                          const SingularityLimits& limits = {}) const = 0;
  // q = IK(p) without the singularity checks. Throws KinematicsError (Unreachable).
  virtual JointVector inverse_kinematics(const TaskPose& p) const = 0;
  // Newton-Raphson from `guess`; throws KinematicsError (NotConverged, Singular).
  virtual FkResult forward_kinematics(const JointVector& q, const TaskPose& guess,
                                      const FkOptions& options = {}) const = 0;
  // Throws KinematicsError (JointLimit) naming the first joint (actuated or passive) outside its
  // range, its value, the range and the excess. The default checks joints() against s.q.
  virtual void check_joint_limits(const KinematicState& s) const;
  // q_ddot = J x_ddot + J_dot x_dot: the exact J_dot x_dot, and the whole J_dot.
  virtual JointVector jdot_times_xdot(const KinematicState& s, const TaskVector& xdot) const = 0;
  virtual Jacobian jdot(const KinematicState& s, const TaskVector& xdot) const = 0;
  virtual SingularityMeasures singularity_measures(const KinematicState& s) const = 0;
  // Passive joints: rates = Jp x_dot (rows as passive_rates()).
  virtual const std::vector<PassiveRateInfo>& passive_rates() const = 0;
  virtual void passive_jacobian(const KinematicState& s, PassiveJacobian& Jp) const = 0;
  // The trajectory the machine's studies run by default (the 3-PRC: the paper's Eq. 21).
  virtual std::unique_ptr<Trajectory> default_trajectory() const = 0;
  virtual MassDistributionInfo mass_distribution() const = 0;
  // The mechanism at the pose of `s` (filled by kinematics()), for pictures.
  virtual MechanismDrawing drawing(const KinematicState& s) const = 0;

  // ---- the simplified model (the controllers' model), with this machine's parameters
  virtual void task_space_dynamics(const KinematicState& s, const TaskVector& xdot,
                                   TaskSpaceDynamics& out) const = 0;
  // Y(x, x_dot, a, v) with Y theta = M_x a + C_x v + G_x.
  virtual void regressor(const KinematicState& s, const TaskVector& xdot, const TaskVector& a,
                         const TaskVector& v, Regressor& Y) const = 0;
  virtual ParamVector theta() const = 0;
  virtual std::vector<std::string> theta_names() const = 0;
  // The model with one mass-distribution factor per leg (model validation); with w_i = w for
  // every leg it is the model itself.
  virtual JointVector per_leg_inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                               const TaskVector& xddot,
                                               const JointVector& w) const = 0;
  // f = J^-T (M_x x_ddot + C_x x_dot + G_x) and x_ddot = M_x^-1 (J^T f - C_x x_dot - G_x).
  JointVector simplified_inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                          const TaskVector& xddot) const;
  TaskVector simplified_forward_dynamics(const KinematicState& s, const TaskVector& xdot,
                                         const JointVector& f) const;

  // ---- the rigid-body virtual prototype, with this machine's parameters
  virtual void prototype_dynamics(const KinematicState& s, const TaskVector& xdot,
                                  RigidBodyDynamics& out) const = 0;
  // Energies computed body by body from their velocities and heights (not from M).
  virtual double kinetic_energy(const KinematicState& s, const TaskVector& xdot) const = 0;
  virtual double potential_energy(const KinematicState& s) const = 0;
  // Its base parameters: the combinations of masses and inertias in which its dynamics is
  // linear, Y_b(x, x_dot, x_ddot) theta_b = M x_ddot + h (task space; docs/MODEL.md section 8.2).
  virtual std::vector<std::string> prototype_base_names() const = 0;
  virtual ParamVector prototype_base_theta() const = 0;  // of this machine's prototype
  virtual void prototype_regressor(const KinematicState& s, const TaskVector& xdot,
                                   const TaskVector& xddot, Regressor& Y) const = 0;
  // The simplified model's theta (at this machine's w) in the base parameters: the prototype
  // whose distal links are two point masses, c = w and Delta I = 0.
  virtual ParamVector lumped_in_base(const ParamVector& theta) const = 0;
  virtual BaseParameterBounds prototype_base_bounds() const = 0;
  // f = J^-T (M x_ddot + h) and x_ddot = M^-1 (J^T f - h).
  JointVector prototype_inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                         const TaskVector& xddot) const;
  TaskVector prototype_forward_dynamics(const KinematicState& s, const TaskVector& xdot,
                                        const JointVector& f) const;

 protected:
  explicit Machine(ParameterSet params) : params_(std::move(params)) {}

 private:
  ParameterSet params_;
};

using MachinePtr = std::shared_ptr<const Machine>;

// Joint forces from task-space forces: f = J^-T f_x.
JointVector joint_forces(const KinematicState& s, const TaskVector& f_x);

// Throws Error unless a and b are machines of one type (a kinematic state of one may then be
// handed to the other).
void require_same_type(const Machine& a, const Machine& b, const std::string& what);

}  // namespace pkmlab
