// The Delta robot on Simbody (see simbody_delta.hpp). With the other machines' Simbody models, the
// only translation units of pkmlab that include Simbody's headers.
#include "solvers/simbody/delta/simbody_delta.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "solvers/simbody/simbody_common.hpp"  // Simbody, without NDEBUG

namespace pkmlab::delta {

namespace {

using simbody_common::kPrescribedForceSign;
using simbody_common::max_abs;
using simbody_common::to_simtk;
using simbody_common::vec_str;
using PrescribedArmAcceleration = simbody_common::PrescribedAcceleration;
using ScheduledArmTorques = simbody_common::ScheduledMobilityForces<SimTK::MobilizedBody::Pin>;

}  // namespace

struct SimbodyDelta::Impl {
  Geometry geom;
  RigidBodyModel model;
  SimbodyModelOptions options;
  SimbodyDeltaOptions delta;

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Translation platform;
  std::array<SimTK::MobilizedBody::Pin, 3> arm, rotor;
  std::array<SimTK::MobilizedBody::Weld, 3> pins;
  std::array<SimTK::MobilizedBody::Ball, 6> bar;  // bar 2 i + k of arm i at offset (1 - 2 k) h a_i
  std::array<SimTK::Constraint::Ball, 6> platform_joint;
  std::array<SimTK::Constraint::CoordinateCoupler, 3> gear;
  std::array<SimTK::Force::MobilityConstantForce, 3> actuator;
  std::array<SimTK::Motion::Custom, 3> arm_motion;
  bool has_rotor = false;
  double ratio = 1;

  std::array<double, 3> prescribed_udot{};  // read by the arms' Motion::Custom
  SliderForceSchedule schedule;             // read by ScheduledArmTorques

  SimTK::State fwd;  // arm motions disabled: forward dynamics
  SimTK::State inv;  // arm motions enabled: inverse dynamics by prescribed motion
  int qp = 0, up = 0;
  SimbodyAssemblyReport assembly;
  std::mutex mutex;

  Impl(const Geometry& g, const RigidBodyModel& m, const SimbodyModelOptions& o,
       const SimbodyDeltaOptions& d)
      : geom(g), model(m), options(o), delta(d) {}

  static double side(int k) { return k == 0 ? 1.0 : -1.0; }
  // A frame in ground with x along `x` and z along a_i made normal to x: the motor's (x = e_i),
  // the arm's (x = r_i, then y = t_i) and a bar's (x = u_i; any frame about its axis would do:
  // the bar is axisymmetric).
  SimTK::Rotation frame(const Vec3& x, int i) const {
    return SimTK::Rotation(SimTK::UnitVec3(to_simtk(x)), SimTK::XAxis, to_simtk(geom.a(i)),
                           SimTK::ZAxis);
  }
  void build();
  void assemble_at_home();
  void set_state(SimTK::State& st, const State& s, const Vec3& xdot) const;
  double max_bar_spin(const SimTK::State& st) const {
    double m = 0;
    for (const auto& b : bar)
      m = std::max(m,
                   std::abs(SimTK::dot(b.getBodyAngularVelocity(st), b.getBodyRotation(st).x())));
    return m;
  }
  Vec3 platform_udot(const SimTK::State& st) const {
    const SimTK::Vector& udot = st.getUDot();
    return Vec3(udot[up], udot[up + 1], udot[up + 2]);
  }
};

void SimbodyDelta::Impl::build() {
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
    actuator[i] = SimTK::Force::MobilityConstantForce(forces, arm[i], 0.0);
    arm_motion[i] =
        SimTK::Motion::Custom(arm[i], new PrescribedArmAcceleration(&prescribed_udot[i]));
    arm_motion[i].setDisabledByDefault(true);
  }
  SimTK::Force::Custom(forces, new ScheduledArmTorques(&schedule, &arm));

  system.realizeTopology();
  fwd = system.getDefaultState();
  system.realizeModel(fwd);
  inv = fwd;
  for (int i = 0; i < 3; ++i) arm_motion[i].enable(inv);
  system.realizeModel(inv);
  qp = platform.getFirstQIndex(fwd);
  up = platform.getFirstUIndex(fwd);
}

// Arms locked at IK(home), the platform and the bars started off home: Simbody's Assembler must
// bring the platform to home and every bar along its forearm direction there.
void SimbodyDelta::Impl::assemble_at_home() {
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
void SimbodyDelta::Impl::set_state(SimTK::State& st, const State& s, const Vec3& xdot) const {
  const double l1 = geom.l1(), l2 = geom.l2();
  const Vec3 qdot = s.J * xdot;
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

namespace {

// Runs `fn`, turning Simbody's exceptions into pkmlab::Error with the call and the state.
template <class F>
auto guarded(const char* what, const Vec3& p, const Vec3& xdot, F&& fn) {
  try {
    return fn();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(std::string("Simbody Delta: ") + what + " at p = " + vec_str(p) +
                " m, x_dot = " + vec_str(xdot) + " m/s failed: " + e.what());
  }
}

}  // namespace

SimbodyDelta::SimbodyDelta(std::shared_ptr<const DeltaMachine> machine,
                           const SimbodyModelOptions& options,
                           const SimbodyDeltaOptions& delta_options)
    : machine_(std::move(machine)) {
  if (!machine_) throw Error("Simbody Delta model: no machine (null)");
  if (!std::isfinite(options.leg_radius) || !(options.leg_radius >= 0.0))
    throw ParameterError("simbody.leg_radius", options.leg_radius,
                         "must be finite and non-negative");
  if (!std::isfinite(options.assembly_tolerance) || !(options.assembly_tolerance > 0.0))
    throw ParameterError("simbody.assembly_tolerance", options.assembly_tolerance,
                         "must be positive");
  if (!std::isfinite(delta_options.half_width) || !(delta_options.half_width > 0.0))
    throw ParameterError("simbody.half_width", delta_options.half_width, "must be positive");
  impl_ =
      std::make_unique<Impl>(machine_->geometry(), machine_->prototype(), options, delta_options);
  try {
    impl_->build();
    impl_->assemble_at_home();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(std::string("Simbody Delta: building the multibody model failed: ") + e.what());
  }
}

SimbodyDelta::~SimbodyDelta() = default;

const Machine& SimbodyDelta::machine() const { return *machine_; }
const SimbodyAssemblyReport& SimbodyDelta::assembly() const { return impl_->assembly; }

Vec3 SimbodyDelta::forward_dynamics(const KinematicState& ks, const Vec3& xdot,
                                    const Vec3& f) const {
  const State& s = DeltaMachine::state(ks);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return guarded("forward dynamics", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    for (int i = 0; i < 3; ++i) m.actuator[i].setForce(m.fwd, f(i));
    m.system.realize(m.fwd, SimTK::Stage::Acceleration);
    return m.platform_udot(m.fwd);
  });
}

SimbodyInverseDynamics SimbodyDelta::inverse_dynamics(const KinematicState& ks, const Vec3& xdot,
                                                      const Vec3& xddot) const {
  const State& s = DeltaMachine::state(ks);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return guarded("inverse dynamics", s.p, xdot, [&] {
    const Vec3 qddot = s.J * xddot + jdot_times_xdot(m.geom, s, xdot);  // docs/MODEL.md 6.2
    for (int i = 0; i < 3; ++i) m.prescribed_udot[i] = qddot(i);
    m.set_state(m.inv, s, xdot);
    m.inv.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);  // the prescribed udot changed
    m.system.realize(m.inv, SimTK::Stage::Acceleration);
    SimbodyInverseDynamics out;
    for (int i = 0; i < 3; ++i)
      out.f(i) = kPrescribedForceSign * m.arm[i].getOneTau(m.inv, SimTK::MobilizerUIndex(0));
    out.platform_acceleration_residual = (m.platform_udot(m.inv) - xddot).norm();
    return out;
  });
}

Vec3 SimbodyDelta::inverse_dynamics_solved(const KinematicState& ks, const Vec3& xdot,
                                           const Vec3& xddot) const {
  const State& s = DeltaMachine::state(ks);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return guarded("inverse dynamics (solved)", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    auto accel = [&](const Vec3& f) {
      for (int i = 0; i < 3; ++i) m.actuator[i].setForce(m.fwd, f(i));
      m.system.realize(m.fwd, SimTK::Stage::Acceleration);
      return m.platform_udot(m.fwd);
    };
    const Vec3 b = accel(Vec3::Zero());
    Mat3 A;
    for (int k = 0; k < 3; ++k) A.col(k) = accel(Vec3::Unit(k)) - b;
    return Vec3(A.partialPivLu().solve(xddot - b));
  });
}

SimbodyEnergy SimbodyDelta::energy(const KinematicState& ks, const Vec3& xdot) const {
  const State& s = DeltaMachine::state(ks);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return guarded("energy", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    m.system.realize(m.fwd, SimTK::Stage::Dynamics);
    return SimbodyEnergy{m.system.calcKineticEnergy(m.fwd), m.system.calcPotentialEnergy(m.fwd)};
  });
}

SimbodyDelta::ConstraintErrors SimbodyDelta::constraint_errors(const KinematicState& ks,
                                                               const Vec3& xdot) const {
  const State& s = DeltaMachine::state(ks);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return guarded("constraint errors", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    m.system.realize(m.fwd, SimTK::Stage::Velocity);
    return ConstraintErrors{max_abs(m.fwd.getQErr()), max_abs(m.fwd.getUErr())};
  });
}

SimbodyRun SimbodyDelta::integrate(const Vec3& x0, const Vec3& xdot0,
                                   const SliderForceSchedule& forces,
                                   const std::vector<double>& times,
                                   const SimbodyIntegratorOptions& options) const {
  return integrate_watching_spin(x0, xdot0, forces, times, options).run;
}

SimbodySpinRun SimbodyDelta::integrate_watching_spin(
    const Vec3& x0, const Vec3& xdot0, const SliderForceSchedule& forces,
    const std::vector<double>& times, const SimbodyIntegratorOptions& options) const {
  if (!(options.accuracy > 0.0 && options.accuracy < 1.0) ||
      !(options.constraint_tolerance > 0.0 && options.constraint_tolerance < 1.0))
    throw Error("Simbody integrator: accuracy and constraint_tolerance must lie in (0, 1)");
  if (options.max_steps < 1) throw Error("Simbody integrator: max_steps must be at least 1");
  for (std::size_t k = 0; k < times.size(); ++k)
    if (!std::isfinite(times[k]) || times[k] < 0.0 || (k > 0 && !(times[k] > times[k - 1])))
      throw Error("Simbody integrator: sample times must be finite, >= 0 and increasing");
  State s0;
  compute_kinematics(impl_->geom, x0, s0);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  struct ScheduleGuard {  // the schedule is live only during this run
    Impl& owner;
    ~ScheduleGuard() { owner.schedule = nullptr; }
  } guard{m};
  m.schedule = forces;
  return guarded("integration", x0, xdot0, [&] {
    SimTK::State st = m.fwd;
    st.setTime(0.0);
    m.set_state(st, s0, xdot0);
    for (int i = 0; i < 3; ++i) m.actuator[i].setForce(st, 0.0);
    SimTK::RungeKuttaMersonIntegrator integ(m.system);
    integ.setAccuracy(options.accuracy);
    integ.setConstraintTolerance(options.constraint_tolerance);
    integ.setAllowInterpolation(false);  // stop exactly at each sample: no interpolation error
    integ.setInternalStepLimit(1000);    // stepTo() returns often enough to check the budget
    integ.initialize(st);
    SimbodySpinRun out;
    out.run.samples.reserve(times.size());
    for (const double t : times) {
      // stepTo() also returns at other events (the start of the continuous interval right after
      // initialize(), for one): call it until the sample time is reached.
      while (integ.getTime() < t) {
        const auto status = integ.stepTo(t);
        if (status == SimTK::Integrator::EndOfSimulation)
          throw Error("Simbody integrator: ended before t = " + std::to_string(t) + ": " +
                      SimTK::Integrator::getTerminationReasonString(integ.getTerminationReason()));
        if (integ.getNumStepsTaken() > options.max_steps)
          throw Error("Simbody integrator: too much work: more than " +
                      std::to_string(options.max_steps) + " steps before t = " +
                      std::to_string(integ.getTime()) + " s (sample at " + std::to_string(t) +
                      " s): the model is too stiff for the integrator at this accuracy");
      }
      const SimTK::State& cur = integ.getState();
      if (std::abs(cur.getTime() - t) > 1e-12 * std::max(1.0, t))
        throw Error("Simbody integrator: returned t = " + std::to_string(cur.getTime()) +
                    " for the sample at " + std::to_string(t));
      m.system.realize(cur, SimTK::Stage::Dynamics);
      SimbodySample smp;
      smp.t = cur.getTime();
      const SimTK::Vector& q = cur.getQ();
      const SimTK::Vector& u = cur.getU();
      smp.x = Vec3(q[m.qp], q[m.qp + 1], q[m.qp + 2]);
      smp.xdot = Vec3(u[m.up], u[m.up + 1], u[m.up + 2]);
      smp.energy = m.system.calcEnergy(cur);
      smp.constraint_error = max_abs(cur.getQErr());
      out.run.samples.push_back(smp);
      out.max_bar_spin = std::max(out.max_bar_spin, m.max_bar_spin(cur));
    }
    out.run.steps = integ.getNumStepsTaken();
    out.run.realizations = integ.getNumRealizations();
    return out;
  });
}

std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options) {
  auto delta = std::dynamic_pointer_cast<const DeltaMachine>(machine);
  if (!delta) throw Error("Simbody Delta model: the machine is not a Delta");
  return std::make_unique<SimbodyDelta>(std::move(delta), options);
}

}  // namespace pkmlab::delta
