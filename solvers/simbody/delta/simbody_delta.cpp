// The Delta robot on Simbody (see simbody_delta.hpp): its bodies, constraints, assembly and
// state mapping; the rest is SimbodyMachineModel's (simbody_machine.cpp). With the other
// machines' Simbody models, the only translation units of pkmlab that include Simbody's headers.
#include "solvers/simbody/delta/simbody_delta.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "solvers/simbody/simbody_machine.hpp"  // Simbody, without NDEBUG

namespace pkmlab::delta {

namespace {

using simbody_common::max_abs;
using simbody_common::to_simtk;

struct DeltaSystem final : SimbodyMachineModel::System {
  Geometry geom;
  RigidBodyModel model;
  SimbodyDeltaOptions delta;
  std::array<SimTK::MobilizedBody::Pin, 3> arm, rotor;
  std::array<SimTK::MobilizedBody::Weld, 3> pins;
  std::array<SimTK::MobilizedBody::Ball, 6> bar;  // bar 2 i + k of arm i at offset (1 - 2 k) h a_i
  std::array<SimTK::Constraint::Ball, 6> platform_joint;
  std::array<SimTK::Constraint::CoordinateCoupler, 3> gear;
  bool has_rotor = false;
  double ratio = 1;

  DeltaSystem(const Geometry& g, const RigidBodyModel& m, const SimbodyModelOptions& o,
              const SimbodyDeltaOptions& d)
      : System("Simbody Delta", o), geom(g), model(m), delta(d) {
    // After the shared options (System's constructor), as the Delta's model always checked them.
    if (!std::isfinite(delta.half_width) || !(delta.half_width > 0.0))
      throw ParameterError("simbody.half_width", delta.half_width, "must be positive");
  }

  static double side(int k) { return k == 0 ? 1.0 : -1.0; }
  // A frame in ground with x along `x` and z along a_i made normal to x: the motor's (x = e_i),
  // the arm's (x = r_i, then y = t_i) and a bar's (x = u_i; any frame about its axis would do:
  // the bar is axisymmetric).
  SimTK::Rotation frame(const Vec3& x, int i) const {
    return SimTK::Rotation(SimTK::UnitVec3(to_simtk(x)), SimTK::XAxis, to_simtk(geom.a(i)),
                           SimTK::ZAxis);
  }
  void add_bodies() override;
  void assemble_at_home() override;
  void set_state(SimTK::State& st, const KinematicState& s, const TaskVector& xdot) const override;
  double max_bar_spin(const SimTK::State& st) const {
    double m = 0;
    for (const auto& b : bar)
      m = std::max(m,
                   std::abs(SimTK::dot(b.getBodyAngularVelocity(st), b.getBodyRotation(st).x())));
    return m;
  }
};

void DeltaSystem::add_bodies() {
  const MachineParams& mp = geom.params();
  const Masses& m = mp.masses;
  const double l1 = mp.l1, l2 = mp.l2, h = delta.half_width;
  SimTK::Force::UniformGravity(forces, matter, SimTK::Vec3(0, 0, -mp.g));

  // Platform: a disc of radius r3; its inertia does not enter (it only translates).
  const SimTK::Body::Rigid platform_body(
      SimTK::MassProperties(m.m_platform, SimTK::Vec3(0),
                            m.m_platform * SimTK::UnitInertia::cylinderAlongZ(mp.r3, 0.01)));
  platform = SimTK::MobilizedBody::Translation(matter.updGround(), SimTK::Transform(),
                                               platform_body, SimTK::Transform());

  // Upper arm: origin on the motor axis, x along the arm, z the motor axis; centre of mass at
  // (d1, 0, 0); centroidal inertia I about z (the only one that enters: the arm turns about z).
  const double I_c = mp.arm.inertia;
  const SimTK::Vec3 arm_com(mp.arm.com_distance, 0, 0);
  const SimTK::Body::Rigid arm_body(SimTK::MassProperties(
      m.m_arm, arm_com, SimTK::Inertia(0.1 * I_c, I_c, I_c) + SimTK::Inertia(arm_com, m.m_arm)));
  const SimTK::Body::Rigid pin_body(
      SimTK::MassProperties(m.m_elbow, SimTK::Vec3(0), SimTK::Inertia(0)));
  // Drive: the motor-side inertia J on a rotor turning ratio times as fast as the arm. Simbody
  // wants a mass with an inertia: a notional 1 kg on the fixed axis at z = 0 enters nothing.
  const double J = mp.arm.gearbox_inertia + mp.arm.motor_inertia;
  has_rotor = J > 0.0;
  ratio = mp.arm.gear_ratio;
  const SimTK::Body::Rigid rotor_body(
      SimTK::MassProperties(1.0, SimTK::Vec3(0), SimTK::Inertia(0.5 * J, 0.5 * J, J)));
  // Bar: origin at its elbow end, x along the bar, centre of mass at (c l2, 0, 0).
  const double I_t = model.bar_inertia;
  const double r = options.leg_radius;
  const double I_a = model.bar_axial_inertia > 0.0 ? model.bar_axial_inertia
                                                   : std::min(0.5 * m.m_bar * r * r, 2.0 * I_t);
  const SimTK::Vec3 bar_com(model.forearm_com_fraction * l2, 0, 0);
  const SimTK::Body::Rigid bar_body(SimTK::MassProperties(
      m.m_bar, bar_com, SimTK::Inertia(I_a, I_t, I_t) + SimTK::Inertia(bar_com, m.m_bar)));

  for (int i = 0; i < 3; ++i) {
    // Motor frame F at A_i: x = e_i, z = a_i (so y = -e_z and q turns the arm down).
    const SimTK::Transform X_GF(frame(geom.e(i), i), to_simtk(geom.A(i)));
    arm[i] = SimTK::MobilizedBody::Pin(matter.updGround(), X_GF, arm_body, SimTK::Transform());
    pins[i] = SimTK::MobilizedBody::Weld(arm[i], SimTK::Transform(SimTK::Vec3(l1, 0, 0)), pin_body,
                                         SimTK::Transform());
    if (has_rotor) {
      rotor[i] =
          SimTK::MobilizedBody::Pin(matter.updGround(), X_GF, rotor_body, SimTK::Transform());
      SimTK::Vector coefficients(3);
      coefficients[0] = 1.0, coefficients[1] = -ratio, coefficients[2] = 0.0;
      gear[i] = SimTK::Constraint::CoordinateCoupler(
          matter, new SimTK::Function::Linear(coefficients),
          std::vector<SimTK::MobilizedBodyIndex>{rotor[i].getMobilizedBodyIndex(),
                                                 arm[i].getMobilizedBodyIndex()},
          std::vector<SimTK::MobilizerQIndex>{SimTK::MobilizerQIndex(0),
                                              SimTK::MobilizerQIndex(0)});
    }
    for (int k = 0; k < 2; ++k) {
      const double s = side(k);
      bar[2 * i + k] = SimTK::MobilizedBody::Ball(
          arm[i], SimTK::Transform(SimTK::Vec3(l1, 0, s * h)), bar_body, SimTK::Transform());
      platform_joint[2 * i + k] =
          SimTK::Constraint::Ball(platform, to_simtk(mp.r3 * geom.e(i) + s * h * geom.a(i)),
                                  bar[2 * i + k], SimTK::Vec3(l2, 0, 0));
    }
    actuated[i] = arm[i];
  }
}

// Arms locked at IK(home), the platform and the bars started off home: Simbody's Assembler must
// bring the platform to home and every bar along its forearm direction there.
void DeltaSystem::assemble_at_home() {
  State home;
  compute_kinematics(geom, Geometry::home(), home);
  SimTK::State st = fwd;
  const Vec3 start_offset(0.004, -0.006, 0.003);
  platform.setTranslation(st, to_simtk(Geometry::home() + start_offset));
  for (int i = 0; i < 3; ++i) {
    arm[i].setOneQ(st, 0, home.q(i));
    if (has_rotor) rotor[i].setOneQ(st, 0, 0.0);
    const SimTK::Rotation R_GF = frame(home.r[i], i);
    for (int k = 0; k < 2; ++k) {
      const SimTK::Rotation tilt(0.05 * (2 * i + k + 1), SimTK::UnitVec3(1, 1, 1));
      bar[2 * i + k].setQToFitRotation(st, ~R_GF * tilt * frame(home.u[i], i));
    }
  }
  SimTK::Assembler assembler(system);
  assembler.setAccuracy(1e-14).setErrorTolerance(options.assembly_tolerance);
  for (int i = 0; i < 3; ++i) assembler.lockMobilizer(arm[i].getMobilizedBodyIndex());
  assembler.assemble(st);
  system.realize(st, SimTK::Stage::Position);
  assembly.constraint_error = max_abs(st.getQErr());
  const SimTK::Vector& q = st.getQ();
  assembly.platform_error = (Vec3(q[qp], q[qp + 1], q[qp + 2]) - Geometry::home()).norm();
  assembly.leg_angle_error = 0;  // here: the largest angle between a bar and u_i at home
  for (int b = 0; b < 6; ++b) {
    const SimTK::Vec3 axis = bar[b].getBodyRotation(st).x(), u = to_simtk(home.u[b / 2]);
    assembly.leg_angle_error = std::max(
        assembly.leg_angle_error, std::atan2(SimTK::cross(axis, u).norm(), SimTK::dot(axis, u)));
  }
  assembly.start_offset = start_offset.norm();
  if (!(assembly.constraint_error <= options.assembly_tolerance) ||
      !(assembly.platform_error <= options.assembly_tolerance) ||
      !(assembly.leg_angle_error <= options.assembly_tolerance / geom.l2())) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "Simbody Delta: assembly at home missed the tolerance %.3g m: constraint error "
                  "%.3g m, platform %.3g m from home, forearm angle error %.3g rad",
                  options.assembly_tolerance, assembly.constraint_error, assembly.platform_error,
                  assembly.leg_angle_error);
    throw Error(buf);
  }
}

// Every coordinate from the machine's kinematic state; each bar along u_i with zero spin:
// w_bar = u_i x (v_C - v_B) / l2, relative to the arm w_bar - q_dot_i a_i (docs/MODEL.md 6.4).
void DeltaSystem::set_state(SimTK::State& st, const KinematicState& ks,
                            const TaskVector& velocity) const {
  const Vec3 xdot(velocity);
  const State& s = DeltaMachine::state(ks);
  const double l1 = geom.l1(), l2 = geom.l2();
  const Vec3 qdot = mul(s.J, xdot);
  SimTK::Vector& q = st.updQ();
  for (int k = 0; k < 3; ++k) q[qp + k] = s.p(k);
  for (int i = 0; i < 3; ++i) {
    arm[i].setOneQ(st, 0, s.q(i));
    if (has_rotor) rotor[i].setOneQ(st, 0, ratio * s.q(i));
    const SimTK::Rotation R_FG = ~frame(s.r[i], i);
    for (int k = 0; k < 2; ++k) bar[2 * i + k].setQToFitRotation(st, R_FG * frame(s.u[i], i));
  }
  SimTK::Vector& u = st.updU();
  for (int k = 0; k < 3; ++k) u[up + k] = xdot(k);
  for (int i = 0; i < 3; ++i) {
    arm[i].setOneU(st, 0, qdot(i));
    if (has_rotor) rotor[i].setOneU(st, 0, ratio * qdot(i));
    const Vec3 w_bar = s.u[i].cross(xdot - qdot(i) * l1 * s.t[i]) / l2;
    const SimTK::Vec3 w_FM = ~frame(s.r[i], i) * to_simtk(w_bar - qdot(i) * geom.a(i));
    for (int k = 0; k < 2; ++k) bar[2 * i + k].setUToFitAngularVelocity(st, w_FM);
  }
}

}  // namespace

SimbodyDelta::SimbodyDelta(std::shared_ptr<const DeltaMachine> machine,
                           const SimbodyModelOptions& options,
                           const SimbodyDeltaOptions& delta_options)
    : SimbodyMachineModel(machine, [&] {
        if (!machine) throw Error("Simbody Delta model: no machine (null)");
        return std::make_unique<DeltaSystem>(machine->geometry(), machine->prototype(), options,
                                             delta_options);
      }()) {}

SimbodySpinRun SimbodyDelta::integrate_watching_spin(
    const TaskPose& x0, const TaskVector& xdot0, const SliderForceSchedule& forces,
    const std::vector<double>& times, const SimbodyIntegratorOptions& options) const {
  const auto& sys = static_cast<const DeltaSystem&>(system());
  SimbodySpinRun out;
  out.run = integrate_observed(x0, xdot0, forces, times, options, [&](const SimTK::State& st) {
    out.max_bar_spin = std::max(out.max_bar_spin, sys.max_bar_spin(st));
  });
  return out;
}

std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options) {
  auto delta = std::dynamic_pointer_cast<const DeltaMachine>(machine);
  if (!delta) throw Error("Simbody Delta model: the machine is not a Delta");
  return std::make_unique<SimbodyDelta>(std::move(delta), options);
}

std::string SimbodyDelta::description() const {
  return "the platform on a Translation mobilizer, one Pin per upper arm, the gearbox a rotor on "
         "its own Pin geared to the arm by a coordinate coupler (the reflected inertia is "
         "Simbody's, not ours), each of a forearm pair's two bars on a Ball mobilizer at the "
         "elbow and closed to the platform by a Ball constraint; each bar's free spin about its "
         "own axis carries no torque and stays at zero.";
}

}  // namespace pkmlab::delta
