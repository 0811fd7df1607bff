// SimbodyMachineModel: what every machine's Simbody model does alike (simbody_model.hpp).
#include "solvers/simbody/simbody_machine.hpp"

#include <cmath>
#include <exception>
#include <string>
#include <utility>

#include "core/errors.hpp"

namespace pkmlab {

using simbody_common::kPrescribedForceSign;
using simbody_common::max_abs;

SimbodyMachineModel::System::System(std::string label_, const SimbodyModelOptions& options_)
    : label(std::move(label_)), options(options_) {
  if (!std::isfinite(options.leg_radius) || !(options.leg_radius >= 0.0))
    throw ParameterError("simbody.leg_radius", options.leg_radius,
                         "must be finite and non-negative");
  if (!std::isfinite(options.assembly_tolerance) || !(options.assembly_tolerance > 0.0))
    throw ParameterError("simbody.assembly_tolerance", options.assembly_tolerance,
                         "must be positive");
}

void SimbodyMachineModel::System::build() {
  try {
    add_bodies();
    if (nq < 1 || nq > kMaxDof)
      throw Error(label + ": " + std::to_string(nq) + " actuated joints (1 to " +
                  std::to_string(kMaxDof) + ")");
    for (int i = 0; i < nq; ++i) {
      actuator[i] = SimTK::Force::MobilityConstantForce(forces, actuated[i], 0.0);
      actuated_motion[i] = SimTK::Motion::Custom(
          actuated[i], new simbody_common::PrescribedAcceleration(&prescribed_udot[i]));
      actuated_motion[i].setDisabledByDefault(true);
    }
    SimTK::Force::Custom(forces, new simbody_common::ScheduledMobilityForces<SimTK::MobilizedBody>(
                                     &schedule, &actuated, nq));
    system.realizeTopology();
    fwd = system.getDefaultState();
    system.realizeModel(fwd);
    inv = fwd;
    for (int i = 0; i < nq; ++i) actuated_motion[i].enable(inv);
    system.realizeModel(inv);
    qp = platform_mobilizer().getFirstQIndex(fwd);
    up = platform_mobilizer().getFirstUIndex(fwd);
    assemble_at_home();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(label + ": building the multibody model failed: " + e.what());
  }
}

SimbodyMachineModel::SimbodyMachineModel(MachinePtr machine, std::unique_ptr<System> system)
    : machine_(std::move(machine)), system_(std::move(system)) {
  system_->build();
}

SimbodyMachineModel::~SimbodyMachineModel() = default;

const SimbodyAssemblyReport& SimbodyMachineModel::assembly() const { return system_->assembly; }

TaskVector SimbodyMachineModel::forward_dynamics(const KinematicState& s, const TaskVector& xdot,
                                                 const JointVector& f) const {
  System& m = *system_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return m.guarded("forward dynamics", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    return m.forward_acceleration(f);
  });
}

namespace {

// |v|, for three coordinates in the fixed-size arithmetic of Vec3 (the 3-DOF machines' results
// stay those of their fixed types).
double norm_of(const TaskVector& v) { return v.size() == 3 ? Vec3(v).norm() : v.norm(); }

}  // namespace

SimbodyInverseDynamics SimbodyMachineModel::inverse_dynamics(const KinematicState& s,
                                                             const TaskVector& xdot,
                                                             const TaskVector& xddot) const {
  System& m = *system_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return m.guarded("inverse dynamics", s.p, xdot, [&] {
    const JointVector qddot = mul(s.J, xddot) + machine_->jdot_times_xdot(s, xdot);
    for (int i = 0; i < m.nq; ++i) m.prescribed_udot[i] = qddot(i);
    m.set_state(m.inv, s, xdot);
    m.inv.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);  // the prescribed udot changed
    m.system.realize(m.inv, SimTK::Stage::Acceleration);
    SimbodyInverseDynamics out;
    out.f.setZero(m.nq);
    for (int i = 0; i < m.nq; ++i)
      out.f(i) = kPrescribedForceSign * m.actuated[i].getOneTau(m.inv, SimTK::MobilizerUIndex(0));
    out.platform_acceleration_residual = norm_of(m.platform_acceleration(m.inv) - xddot);
    return out;
  });
}

JointVector SimbodyMachineModel::inverse_dynamics_solved(const KinematicState& s,
                                                         const TaskVector& xdot,
                                                         const TaskVector& xddot) const {
  System& m = *system_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return m.guarded("inverse dynamics (solved)", s.p, xdot, [&]() -> JointVector {
    m.set_state(m.fwd, s, xdot);
    if (m.nq == 3 && xddot.size() == 3) {  // the 3-DOF machines: in Vec3 and Mat3, as always
      const auto accel = [&](const Vec3& f) { return Vec3(m.forward_acceleration(f)); };
      const Vec3 b = accel(Vec3::Zero());
      Mat3 A;
      for (int k = 0; k < 3; ++k) A.col(k) = accel(Vec3::Unit(k)) - b;
      return Vec3(A.partialPivLu().solve(Vec3(xddot) - b));
    }
    const int nq = m.nq, nv = static_cast<int>(xddot.size());
    const TaskVector b = m.forward_acceleration(JointVector::Zero(nq));
    Jacobian A(nv, nq);
    for (int k = 0; k < nq; ++k) A.col(k) = m.forward_acceleration(JointVector::Unit(nq, k)) - b;
    return JointVector(A.fullPivLu().solve(TaskVector(xddot - b)));
  });
}

SimbodyEnergy SimbodyMachineModel::energy(const KinematicState& s, const TaskVector& xdot) const {
  System& m = *system_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return m.guarded("energy", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    m.system.realize(m.fwd, SimTK::Stage::Dynamics);
    return SimbodyEnergy{m.system.calcKineticEnergy(m.fwd), m.system.calcPotentialEnergy(m.fwd)};
  });
}

SimbodyModel::ConstraintErrors SimbodyMachineModel::constraint_errors(
    const KinematicState& s, const TaskVector& xdot) const {
  System& m = *system_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  return m.guarded("constraint errors", s.p, xdot, [&] {
    m.set_state(m.fwd, s, xdot);
    m.system.realize(m.fwd, SimTK::Stage::Velocity);
    return ConstraintErrors{max_abs(m.fwd.getQErr()), max_abs(m.fwd.getUErr())};
  });
}

SimbodyRun SimbodyMachineModel::integrate(const TaskPose& x0, const TaskVector& xdot0,
                                          const SliderForceSchedule& forces,
                                          const std::vector<double>& times,
                                          const SimbodyIntegratorOptions& options) const {
  return integrate_observed(x0, xdot0, forces, times, options, nullptr);
}

SimbodyRun SimbodyMachineModel::integrate_observed(
    const TaskPose& x0, const TaskVector& xdot0, const SliderForceSchedule& forces,
    const std::vector<double>& times, const SimbodyIntegratorOptions& options,
    const std::function<void(const SimTK::State&)>& observe) const {
  if (!(options.accuracy > 0.0 && options.accuracy < 1.0) ||
      !(options.constraint_tolerance > 0.0 && options.constraint_tolerance < 1.0))
    throw Error("Simbody integrator: accuracy and constraint_tolerance must lie in (0, 1)");
  if (options.max_steps < 1) throw Error("Simbody integrator: max_steps must be at least 1");
  for (std::size_t k = 0; k < times.size(); ++k)
    if (!std::isfinite(times[k]) || times[k] < 0.0 || (k > 0 && !(times[k] > times[k - 1])))
      throw Error("Simbody integrator: sample times must be finite, >= 0 and increasing");
  const auto s0 = machine_->create_state();
  machine_->kinematics(x0, *s0);
  System& m = *system_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  struct ScheduleGuard {  // the schedule is live only during this run
    System& owner;
    ~ScheduleGuard() { owner.schedule = nullptr; }
  } guard{m};
  m.schedule = forces;
  return m.guarded("integration", x0, xdot0, [&] {
    SimTK::State st = m.fwd;
    st.setTime(0.0);
    m.set_state(st, *s0, xdot0);
    for (int i = 0; i < m.nq; ++i) m.actuator[i].setForce(st, 0.0);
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
      smp.x = m.platform_pose(cur);
      smp.xdot = m.platform_velocity(cur);
      smp.energy = m.system.calcEnergy(cur);
      smp.constraint_error = max_abs(cur.getQErr());
      run.samples.push_back(smp);
      if (observe) observe(cur);
    }
    run.steps = integ.getNumStepsTaken();
    run.realizations = integ.getNumRealizations();
    return run;
  });
}

}  // namespace pkmlab
