// The hexapod on Simbody (see simbody_hexapod.hpp): its bodies, constraints, assembly and state
// mapping; the rest is SimbodyMachineModel's (simbody_machine.cpp). With the other machines'
// Simbody models, the only translation units of pkmlab that include Simbody's headers.
#include "solvers/simbody/hexapod/simbody_hexapod.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "solvers/simbody/simbody_machine.hpp"  // Simbody, without NDEBUG

namespace pkmlab::hexapod {

namespace {

using simbody_common::from_simtk;
using simbody_common::max_abs;
using simbody_common::to_simtk;

SimTK::Rotation rotation_to_simtk(const Mat3& R) {
  SimTK::Mat33 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R(r, c);
  return SimTK::Rotation(m, true);  // orthonormal already: taken as it is
}

Mat3 rotation_from_simtk(const SimTK::Rotation& R) {
  const SimTK::Mat33& M = R.asMat33();
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = M(r, c);
  return m;
}

// A leg body's frame in ground: x along n, without spin about it (the minimal rotation from e_x).
Mat3 leg_frame(const Vec3& n) {
  return Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), n).toRotationMatrix();
}

// The angle (rad) between two unit vectors.
double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

struct HexapodSystem final : SimbodyMachineModel::System {
  Geometry geom;
  RigidBodyModel model;
  SimTK::MobilizedBody::Free top;
  std::array<SimTK::MobilizedBody::Ball, 6> cylinder;
  std::array<SimTK::MobilizedBody::Slider, 6> rod;
  std::array<SimTK::Constraint::Ball, 6> platform_joint;
  // The inertias Simbody's leg bodies get (the prototype's; see SimbodyHexapod's constructor).
  double cyl_axial = 0, cyl_transverse = 0, rod_axial = 0, rod_transverse = 0;

  HexapodSystem(const Geometry& g, const RigidBodyModel& m, const SimbodyModelOptions& o)
      : System("Simbody hexapod", o), geom(g), model(m) {
    nq = 6;
  }

  const SimTK::MobilizedBody& platform_mobilizer() const override { return top; }
  // The Free mobilizer's frame is the platform's: its pose and the twist (p_dot, omega) from
  // Simbody's body kinematics in ground (u = (omega, p_dot) in Simbody's order).
  TaskPose platform_pose(const SimTK::State& st) const override {
    const SimTK::Transform& X = top.getBodyTransform(st);
    return pose_of(from_simtk(X.p()), rotation_from_simtk(X.R()));
  }
  TaskVector platform_velocity(const SimTK::State& st) const override {
    const SimTK::SpatialVec& V = top.getBodyVelocity(st);
    TaskVector v(6);
    v << from_simtk(V[1]), from_simtk(V[0]);
    return v;
  }
  TaskVector platform_acceleration(const SimTK::State& st) const override {
    const SimTK::SpatialVec& A = top.getBodyAcceleration(st);
    TaskVector a(6);
    a << from_simtk(A[1]), from_simtk(A[0]);
    return a;
  }

  void add_bodies() override;
  void assemble_at_home() override;
  void set_state(SimTK::State& st, const KinematicState& s, const TaskVector& xdot) const override;
  double max_leg_spin(const SimTK::State& st) const {
    double m = 0;
    for (const auto& c : cylinder)
      m = std::max(m,
                   std::abs(SimTK::dot(c.getBodyAngularVelocity(st), c.getBodyRotation(st).x())));
    return m;
  }
};

void HexapodSystem::add_bodies() {
  const MachineParams& mp = geom.params();
  const Masses& m = mp.masses;
  SimTK::Force::UniformGravity(forces, matter, SimTK::Vec3(0, 0, -mp.g));

  const Vec3& Ip = mp.platform_inertia;
  const SimTK::Body::Rigid platform_body(
      SimTK::MassProperties(m.m_platform, SimTK::Vec3(0), SimTK::Inertia(Ip.x(), Ip.y(), Ip.z())));
  top = SimTK::MobilizedBody::Free(matter.updGround(), SimTK::Transform(), platform_body,
                                   SimTK::Transform());

  // The legs' inertias: the prototype's; a leg without axial inertia (the lumped prototype) gets
  // that of a disc of radius leg_radius, and a transverse one of at least half of it.
  const double r = options.leg_radius;
  const auto axial = [r](double I_a, double mass) { return I_a > 0.0 ? I_a : 0.5 * mass * r * r; };
  cyl_axial = axial(model.cylinder_axial_inertia, m.m_cylinder);
  rod_axial = axial(model.rod_axial_inertia, m.m_rod);
  cyl_transverse = std::max(model.cylinder_inertia, 0.5 * cyl_axial);
  rod_transverse = std::max(model.rod_inertia, 0.5 * rod_axial);
  if (!(cyl_axial > 0.0) || !(rod_axial > 0.0))
    throw ParameterError("simbody.leg_radius", r,
                         "must be positive where the prototype's legs have no axial inertia");
  // Cylinder: origin at B_i, x along the leg, centre of mass at (c_cyl, 0, 0).
  const SimTK::Vec3 cyl_com(model.cylinder_com, 0, 0);
  const SimTK::Body::Rigid cylinder_body(
      SimTK::MassProperties(m.m_cylinder, cyl_com,
                            SimTK::Inertia(cyl_axial, cyl_transverse, cyl_transverse) +
                                SimTK::Inertia(cyl_com, m.m_cylinder)));
  // Rod: origin at the platform joint P_i^w, x along the leg, centre of mass at (-c_rod, 0, 0).
  const SimTK::Vec3 rod_com(-model.rod_com, 0, 0);
  const SimTK::Body::Rigid rod_body(
      SimTK::MassProperties(m.m_rod, rod_com,
                            SimTK::Inertia(rod_axial, rod_transverse, rod_transverse) +
                                SimTK::Inertia(rod_com, m.m_rod)));

  for (int i = 0; i < 6; ++i) {
    cylinder[i] =
        SimTK::MobilizedBody::Ball(matter.updGround(), SimTK::Transform(to_simtk(geom.B(i))),
                                   cylinder_body, SimTK::Transform());
    // The Slider translates along the common x axis of its frames: the cylinder's axis.
    rod[i] =
        SimTK::MobilizedBody::Slider(cylinder[i], SimTK::Transform(), rod_body, SimTK::Transform());
    platform_joint[i] = SimTK::Constraint::Ball(top, to_simtk(geom.P(i)), rod[i], SimTK::Vec3(0));
    actuated[i] = rod[i];
  }
}

// Sliders locked at IK(home), the platform and the legs started off home: Simbody's Assembler must
// bring the platform to home (p = (0, 0, home_z), R = I) and every leg along its n_i there.
void HexapodSystem::assemble_at_home() {
  const MachineParams& mp = geom.params();
  State home;
  compute_kinematics(geom, pose_of(Vec3(0.0, 0.0, mp.home_z), Mat3::Identity()), home);
  SimTK::State st = fwd;
  const Vec3 start_offset(0.004, -0.006, 0.003);
  const SimTK::Rotation start_tilt(0.03, SimTK::UnitVec3(1, -2, 3));
  top.setQToFitTransform(st, SimTK::Transform(start_tilt, to_simtk(Vec3(home.pos + start_offset))));
  for (int i = 0; i < 6; ++i) {
    rod[i].setOneQ(st, 0, home.qf(i));
    const SimTK::Rotation tilt(0.02 * (i + 1), SimTK::UnitVec3(1, 1, 1));
    cylinder[i].setQToFitRotation(st, tilt * rotation_to_simtk(leg_frame(home.n[i])));
  }
  SimTK::Assembler assembler(system);
  assembler.setAccuracy(1e-14).setErrorTolerance(options.assembly_tolerance);
  for (int i = 0; i < 6; ++i) assembler.lockMobilizer(rod[i].getMobilizedBodyIndex());
  assembler.assemble(st);
  system.realize(st, SimTK::Stage::Position);
  assembly.constraint_error = max_abs(st.getQErr());
  const SimTK::Transform& X = top.getBodyTransform(st);
  const double angle = Eigen::AngleAxisd(rotation_from_simtk(X.R())).angle();
  assembly.platform_error = std::max((from_simtk(X.p()) - home.pos).norm(), mp.r_p * angle);
  assembly.leg_angle_error = 0;  // here: the largest angle between a leg and n_i at home
  for (int i = 0; i < 6; ++i)
    assembly.leg_angle_error =
        std::max(assembly.leg_angle_error,
                 angle_between(from_simtk(cylinder[i].getBodyRotation(st).x()), home.n[i]));
  assembly.start_offset = start_offset.norm();
  double L_min = home.qf(0);
  for (int i = 1; i < 6; ++i) L_min = std::min(L_min, home.qf(i));
  if (!(assembly.constraint_error <= options.assembly_tolerance) ||
      !(assembly.platform_error <= options.assembly_tolerance) ||
      !(assembly.leg_angle_error <= options.assembly_tolerance / L_min)) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "Simbody hexapod: assembly at home missed the tolerance %.3g m: constraint "
                  "error %.3g m, platform %.3g m from home, leg angle error %.3g rad",
                  options.assembly_tolerance, assembly.constraint_error, assembly.platform_error,
                  assembly.leg_angle_error);
    throw Error(buf);
  }
}

// Every coordinate from the machine's kinematic state: the platform from (p, R) and the twist;
// leg i along n_i without spin, turning at w_l = n_i x n_i_dot = n_i x u_i / L_i
// (u_i = p_dot + omega x r_i, the platform joint's velocity), its slider at L_i and L_i_dot.
void HexapodSystem::set_state(SimTK::State& st, const KinematicState& ks,
                              const TaskVector& xdot) const {
  const State& s = HexapodMachine::state(ks);
  const Vec3 v = xdot.head<3>(), omega = xdot.tail<3>();
  top.setQToFitTransform(st, SimTK::Transform(rotation_to_simtk(s.R), to_simtk(s.pos)));
  top.setUToFitVelocity(st, SimTK::SpatialVec(to_simtk(omega), to_simtk(v)));
  for (int i = 0; i < 6; ++i) {
    const Vec3& n = s.n[i];
    const Vec3 u = v + omega.cross(s.r[i]);
    const double L = s.qf(i);
    cylinder[i].setQToFitRotation(st, rotation_to_simtk(leg_frame(n)));
    cylinder[i].setUToFitAngularVelocity(st, to_simtk(Vec3(n.cross(u) / L)));
    rod[i].setOneQ(st, 0, L);
    rod[i].setOneU(st, 0, n.dot(u));
  }
}

}  // namespace

SimbodyHexapod::SimbodyHexapod(std::shared_ptr<const HexapodMachine> machine,
                               const SimbodyModelOptions& options)
    : SimbodyMachineModel(machine, [&] {
        if (!machine) throw Error("Simbody hexapod model: no machine (null)");
        return std::make_unique<HexapodSystem>(machine->geometry(), machine->prototype(), options);
      }()) {}

SimbodyLegSpinRun SimbodyHexapod::integrate_watching_spin(
    const TaskPose& x0, const TaskVector& xdot0, const SliderForceSchedule& forces,
    const std::vector<double>& times, const SimbodyIntegratorOptions& options) const {
  const auto& sys = static_cast<const HexapodSystem&>(system());
  SimbodyLegSpinRun out;
  out.run = integrate_observed(x0, xdot0, forces, times, options, [&](const SimTK::State& st) {
    out.max_leg_spin = std::max(out.max_leg_spin, sys.max_leg_spin(st));
  });
  return out;
}

std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options) {
  auto hexapod = std::dynamic_pointer_cast<const HexapodMachine>(machine);
  if (!hexapod) throw Error("Simbody hexapod model: the machine is not a hexapod");
  return std::make_unique<SimbodyHexapod>(std::move(hexapod), options);
}

std::string SimbodyHexapod::description() const {
  return "the platform on a Free mobilizer, each leg's cylinder on a Ball mobilizer at its base "
         "joint and its piston rod on a Slider along the cylinder's axis (the actuator's force a "
         "mobility force on the slider), each rod closed to the platform by a Ball constraint; "
         "each leg's free spin about its own axis carries no torque and stays at zero (the legs' "
         "axial inertias keep the mass matrix regular).";
}

}  // namespace pkmlab::hexapod
