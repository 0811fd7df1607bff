// The 3-PRC machine on Simbody (see simbody_prc3.hpp). With the other machines' Simbody models, the
// only translation units of pkmlab that include Simbody's headers.
#include "solvers/simbody/prc3/simbody_prc3.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <string>

#include "core/errors.hpp"
#include "solvers/simbody/simbody_common.hpp"  // Simbody, without NDEBUG

namespace pkmlab::prc3 {

namespace {

using simbody_common::from_simtk;
using simbody_common::kPrescribedForceSign;
using simbody_common::max_abs;
using simbody_common::to_simtk;
using simbody_common::vec_str;
using PrescribedSliderAcceleration = simbody_common::PrescribedAcceleration;
using ScheduledSliderForces = simbody_common::ScheduledMobilityForces<SimTK::MobilizedBody::Slider>;

}  // namespace

struct SimbodyPrc3::Impl {
  Geometry geom;
  RigidBodyModel model;
  SimbodyModelOptions options;

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Translation platform;
  std::array<SimTK::MobilizedBody::Slider, 3> slider;
  std::array<SimTK::MobilizedBody::Pin, 3> leg;
  std::array<SimTK::Constraint::PointOnLine, 3> c_joint;
  std::array<SimTK::Force::MobilityConstantForce, 3> actuator;
  std::array<SimTK::Motion::Custom, 3> slider_motion;

  // The leg's angle theta_i about s_i0 is measured from its direction at home:
  // l_i0 = cos(theta) e1_i + sin(theta) e2_i, with e1_i = l_i0(home), e2_i = s_i0 x e1_i.
  std::array<Vec3, 3> e1, e2;

  std::array<double, 3> prescribed_udot{};  // read by the sliders' Motion::Custom
  SliderForceSchedule schedule;             // read by ScheduledSliderForces

  SimTK::State fwd;  // slider motions disabled: forward dynamics
  SimTK::State inv;  // slider motions enabled: inverse dynamics by prescribed motion
  int qp = 0, up = 0;
  std::array<int, 3> qs{}, us{}, ql{}, ul{};
  SimbodyAssemblyReport assembly;
  std::mutex mutex;

  Impl(const Geometry& g, const RigidBodyModel& m, const SimbodyModelOptions& o)
      : geom(g), model(m), options(o) {}

  void build();
  void assemble_at_home();
  void set_state(SimTK::State& st, const State& s, const Vec3& xdot) const;
  Vec3 platform_udot(const SimTK::State& st) const {
    const SimTK::Vector& udot = st.getUDot();
    return Vec3(udot[up], udot[up + 1], udot[up + 2]);
  }
};

void SimbodyPrc3::Impl::build() {
  const double l = geom.l();
  const Masses& m = model.masses;
  SimTK::Force::UniformGravity(forces, matter, SimTK::Vec3(0, -model.g, 0));

  // Platform: a disc of radius b; its inertia does not enter (it only translates).
  const SimTK::Body::Rigid platform_body(SimTK::MassProperties(
      m.m_p, SimTK::Vec3(0), m.m_p * SimTK::UnitInertia::cylinderAlongY(geom.b(), 0.01)));
  platform = SimTK::MobilizedBody::Translation(matter.updGround(), SimTK::Transform(),
                                               platform_body, SimTK::Transform());

  // Slider: a small block (it only translates). Leg: a rod from its pin at C_i (body origin)
  // along the body's x axis to B_i at (l, 0, 0); centre of mass at (c l, 0, 0); centroidal
  // inertia I_l about the transverse axes (s_i0 is one of them) and a small axial inertia.
  const SimTK::Body::Rigid slider_body(SimTK::MassProperties(
      m.m_s, SimTK::Vec3(0), m.m_s * SimTK::UnitInertia::brick(0.02, 0.02, 0.02)));
  const double I_l = model.leg_inertia;
  const double r = options.leg_radius;
  const double I_axial = std::min(0.5 * m.m_l * r * r, 2.0 * I_l);
  const SimTK::Vec3 com(model.leg_com_fraction * l, 0, 0);
  const SimTK::Inertia leg_inertia_about_pin =
      SimTK::Inertia(I_axial, I_l, I_l) + SimTK::Inertia(com, m.m_l);  // parallel axes
  const SimTK::Body::Rigid leg_body(SimTK::MassProperties(m.m_l, com, leg_inertia_about_pin));

  State home;
  compute_kinematics(geom, geom.home(), home);
  for (int i = 0; i < 3; ++i) {
    // Rail frame F at A_i: x along d_i0, z along s_i0 (d_i0 is normal to s_i0).
    const SimTK::Rotation R_rail(SimTK::UnitVec3(to_simtk(geom.d0(i))), SimTK::XAxis,
                                 to_simtk(geom.s0(i)), SimTK::ZAxis);
    slider[i] = SimTK::MobilizedBody::Slider(matter.updGround(),
                                             SimTK::Transform(R_rail, to_simtk(geom.A(i))),
                                             slider_body, SimTK::Transform());
    // Pin frame on the slider at C_i: z along s_i0, x along the leg at home (theta = 0 there).
    const Vec3 x_rail = from_simtk(R_rail.x()), y_rail = from_simtk(R_rail.y());
    const double theta_home = std::atan2(home.l0[i].dot(y_rail), home.l0[i].dot(x_rail));
    leg[i] = SimTK::MobilizedBody::Pin(
        slider[i], SimTK::Transform(SimTK::Rotation(theta_home, SimTK::ZAxis), SimTK::Vec3(0)),
        leg_body, SimTK::Transform());
    e1[i] = home.l0[i];
    e2[i] = geom.s0(i).cross(home.l0[i]);
    // C joint: B_i on the line through B'_i = p + b r_i along s_i0, both fixed in the platform.
    c_joint[i] = SimTK::Constraint::PointOnLine(platform, SimTK::UnitVec3(to_simtk(geom.s0(i))),
                                                to_simtk(geom.b() * geom.r(i)), leg[i],
                                                SimTK::Vec3(l, 0, 0));
    actuator[i] = SimTK::Force::MobilityConstantForce(forces, slider[i], 0.0);
    slider_motion[i] =
        SimTK::Motion::Custom(slider[i], new PrescribedSliderAcceleration(&prescribed_udot[i]));
    slider_motion[i].setDisabledByDefault(true);
  }
  SimTK::Force::Custom(forces, new ScheduledSliderForces(&schedule, &slider));

  system.realizeTopology();
  fwd = system.getDefaultState();
  system.realizeModel(fwd);
  inv = fwd;
  for (int i = 0; i < 3; ++i) slider_motion[i].enable(inv);
  system.realizeModel(inv);

  qp = platform.getFirstQIndex(fwd);
  up = platform.getFirstUIndex(fwd);
  for (int i = 0; i < 3; ++i) {
    qs[i] = slider[i].getFirstQIndex(fwd);
    us[i] = slider[i].getFirstUIndex(fwd);
    ql[i] = leg[i].getFirstQIndex(fwd);
    ul[i] = leg[i].getFirstUIndex(fwd);
  }
}

// Sliders locked at d = 0 (home by definition), the platform and the legs started off home:
// Simbody's Assembler must bring the platform to (0, h0, 0) and every leg to theta = 0.
void SimbodyPrc3::Impl::assemble_at_home() {
  SimTK::State st = fwd;
  const Vec3 start_offset(0.004, -0.006, 0.003);
  platform.setTranslation(st, to_simtk(geom.home() + start_offset));
  for (int i = 0; i < 3; ++i) {
    slider[i].setOneQ(st, 0, 0.0);
    leg[i].setOneQ(st, 0, 0.05 * (i + 1));
  }
  SimTK::Assembler assembler(system);
  assembler.setAccuracy(1e-14).setErrorTolerance(options.assembly_tolerance);
  for (int i = 0; i < 3; ++i) assembler.lockMobilizer(slider[i].getMobilizedBodyIndex());
  assembler.assemble(st);
  system.realize(st, SimTK::Stage::Position);
  assembly.constraint_error = max_abs(st.getQErr());
  const SimTK::Vector& q = st.getQ();
  assembly.platform_error = (Vec3(q[qp], q[qp + 1], q[qp + 2]) - geom.home()).norm();
  assembly.leg_angle_error = 0;
  for (int i = 0; i < 3; ++i)
    assembly.leg_angle_error = std::max(assembly.leg_angle_error, std::abs(q[ql[i]]));
  assembly.start_offset = start_offset.norm();
  if (!(assembly.constraint_error <= options.assembly_tolerance) ||
      !(assembly.platform_error <= options.assembly_tolerance) ||
      !(assembly.leg_angle_error <= options.assembly_tolerance / geom.l())) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "Simbody prototype: assembly at home missed the tolerance %.3g m: constraint "
                  "error %.3g m, platform %.3g m from home, leg angle error %.3g rad",
                  options.assembly_tolerance, assembly.constraint_error, assembly.platform_error,
                  assembly.leg_angle_error);
    throw Error(buf);
  }
}

void SimbodyPrc3::Impl::set_state(SimTK::State& st, const State& s, const Vec3& xdot) const {
  const Vec3 qdot = s.J * xdot;
  SimTK::Vector& q = st.updQ();
  for (int k = 0; k < 3; ++k) q[qp + k] = s.p(k);
  for (int i = 0; i < 3; ++i) {
    q[qs[i]] = s.q(i);
    q[ql[i]] = std::atan2(s.l0[i].dot(e2[i]), s.l0[i].dot(e1[i]));
  }
  SimTK::Vector& u = st.updU();
  for (int k = 0; k < 3; ++k) u[up + k] = xdot(k);
  for (int i = 0; i < 3; ++i) {
    u[us[i]] = qdot(i);
    // theta_dot = n_i^T (v_B - v_C) / l, v_B = P_i x_dot, v_C = d_dot_i d_i0 (docs/MODEL.md section
    // 4).
    u[ul[i]] = s.n[i].dot(geom.P(i) * xdot - qdot(i) * geom.d0(i)) / geom.l();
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
    throw Error(std::string("Simbody prototype: ") + what + " at p = " + vec_str(p) +
                " m, x_dot = " + vec_str(xdot) + " m/s failed: " + e.what());
  }
}

}  // namespace

SimbodyPrc3::SimbodyPrc3(std::shared_ptr<const Prc3Machine> machine,
                         const SimbodyModelOptions& options)
    : machine_(std::move(machine)) {
  if (!machine_) throw Error("Simbody 3-PRC model: no machine (null)");
  impl_ = std::make_unique<Impl>(machine_->geometry(), machine_->prototype(), options);
  if (!std::isfinite(options.leg_radius) || !(options.leg_radius >= 0.0))
    throw ParameterError("simbody.leg_radius", options.leg_radius,
                         "must be finite and non-negative");
  if (!std::isfinite(options.assembly_tolerance) || !(options.assembly_tolerance > 0.0))
    throw ParameterError("simbody.assembly_tolerance", options.assembly_tolerance,
                         "must be positive");
  try {
    impl_->build();
    impl_->assemble_at_home();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(std::string("Simbody prototype: building the multibody model failed: ") + e.what());
  }
}

SimbodyPrc3::~SimbodyPrc3() = default;

const Machine& SimbodyPrc3::machine() const { return *machine_; }
const SimbodyAssemblyReport& SimbodyPrc3::assembly() const { return impl_->assembly; }

Vec3 SimbodyPrc3::forward_dynamics(const KinematicState& ks, const Vec3& xdot,
                                   const Vec3& f) const {
  const State& s = Prc3Machine::state(ks);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return guarded("forward dynamics", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    for (int i = 0; i < 3; ++i) m.actuator[i].setForce(m.fwd, f(i));
    m.system.realize(m.fwd, SimTK::Stage::Acceleration);
    return m.platform_udot(m.fwd);
  });
}

SimbodyInverseDynamics SimbodyPrc3::inverse_dynamics(const KinematicState& ks, const Vec3& xdot,
                                                     const Vec3& xddot) const {
  const State& s = Prc3Machine::state(ks);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return guarded("inverse dynamics", s.p, xdot, [&] {
    const Vec3 qddot = s.J * xddot + jdot_times_xdot(m.geom, s, xdot);  // docs/MODEL.md section 2
    for (int i = 0; i < 3; ++i) m.prescribed_udot[i] = qddot(i);
    m.set_state(m.inv, s, xdot);
    m.inv.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);  // the prescribed udot changed
    m.system.realize(m.inv, SimTK::Stage::Acceleration);
    SimbodyInverseDynamics out;
    for (int i = 0; i < 3; ++i)
      out.f(i) = kPrescribedForceSign * m.slider[i].getOneTau(m.inv, SimTK::MobilizerUIndex(0));
    out.platform_acceleration_residual = (m.platform_udot(m.inv) - xddot).norm();
    return out;
  });
}

Vec3 SimbodyPrc3::inverse_dynamics_solved(const KinematicState& ks, const Vec3& xdot,
                                          const Vec3& xddot) const {
  const State& s = Prc3Machine::state(ks);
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

SimbodyEnergy SimbodyPrc3::energy(const KinematicState& ks, const Vec3& xdot) const {
  const State& s = Prc3Machine::state(ks);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return guarded("energy", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    m.system.realize(m.fwd, SimTK::Stage::Dynamics);
    return SimbodyEnergy{m.system.calcKineticEnergy(m.fwd), m.system.calcPotentialEnergy(m.fwd)};
  });
}

SimbodyPrc3::ConstraintErrors SimbodyPrc3::constraint_errors(const KinematicState& ks,
                                                             const Vec3& xdot) const {
  const State& s = Prc3Machine::state(ks);
  Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return guarded("constraint errors", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    m.system.realize(m.fwd, SimTK::Stage::Velocity);
    return ConstraintErrors{max_abs(m.fwd.getQErr()), max_abs(m.fwd.getUErr())};
  });
}

SimbodyRun SimbodyPrc3::integrate(const Vec3& x0, const Vec3& xdot0,
                                  const SliderForceSchedule& forces,
                                  const std::vector<double>& times,
                                  const SimbodyIntegratorOptions& options) const {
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
    // stepTo() returns after this many internal steps at most, so the budget below is checked
    // while a stiff run is still inside one sample interval.
    integ.setInternalStepLimit(1000);
    integ.initialize(st);
    SimbodyRun run;
    run.samples.reserve(times.size());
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
      run.samples.push_back(smp);
    }
    run.steps = integ.getNumStepsTaken();
    run.realizations = integ.getNumRealizations();
    return run;
  });
}

}  // namespace pkmlab::prc3

namespace pkmlab::prc3 {

std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options) {
  auto prc3 = std::dynamic_pointer_cast<const Prc3Machine>(machine);
  if (!prc3) throw Error("Simbody 3-PRC model: the machine is not a 3-PRC");
  return std::make_unique<SimbodyPrc3>(std::move(prc3), options);
}

}  // namespace pkmlab::prc3
