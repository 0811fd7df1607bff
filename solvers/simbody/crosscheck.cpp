#include "solvers/simbody/crosscheck.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "core/errors.hpp"

namespace pkmlab {

std::vector<double> sample_times(double t_end, double rate_hz) {
  if (!(t_end >= 0.0) || !std::isfinite(t_end) || !(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw Error("sample times: need a finite t_end >= 0 and a positive rate");
  const auto n = static_cast<long>(std::floor(t_end * rate_hz + 1e-9));
  std::vector<double> t(static_cast<std::size_t>(n + 1));
  for (long k = 0; k <= n; ++k) t[static_cast<std::size_t>(k)] = static_cast<double>(k) / rate_hz;
  return t;
}

namespace {

double max_rel(const JointVector& a, const JointVector& ref) {
  return (a - ref).cwiseAbs().cwiseQuotient(ref.cwiseAbs()).maxCoeff();
}

// |v| of three values in Vec3's fixed-size arithmetic (the 3-DOF machines' results stay those of
// their fixed types), else as it is.
template <class V>
double norm3(const V& v) {
  return v.size() == 3 ? Vec3(v).norm() : v.norm();
}

}  // namespace

LoopDifference loop_difference(const TaskSpace& space, const OpenLoopState& a,
                               const OpenLoopState& b) {
  const int np = space.npose(), nv = space.nv();
  LoopDifference d;
  if (!space.has_orientation()) {
    d.position = norm3(OpenLoopState(a.head(np) - b.head(np)));
    d.velocity = norm3(OpenLoopState(a.segment(np, nv) - b.segment(np, nv)));
    return d;
  }
  const TaskVector dx = space.difference(TaskPose(a.head(np)), TaskPose(b.head(np)));
  const TaskVector dv = a.segment(np, nv) - b.segment(np, nv);
  const int r = space.rotations_from();
  d.position = dx.head(r).norm();
  d.rotation = dx.tail(nv - r).norm();
  d.velocity = dv.head(r).norm();
  d.angular_velocity = dv.tail(nv - r).norm();
  return d;
}

ForceCrosscheck crosscheck_forces(const RigidBodyPlant& rigid, const SimbodyPlant& simbody,
                                  const Trajectory& trajectory, double t_end, double rate_hz) {
  const Machine& machine = rigid.machine();
  ForceCrosscheck out;
  out.t = sample_times(t_end, rate_hz);
  out.min_abs_force_N = INFINITY;
  const auto s = machine.create_state();
  for (const double t : out.t) {
    const TrajectoryPoint d = trajectory.sample(t);
    machine.kinematics(d.p, *s);
    const JointVector fr = machine.prototype_inverse_dynamics(*s, d.v, d.a);
    const SimbodyInverseDynamics id = simbody.model().inverse_dynamics(*s, d.v, d.a);
    const JointVector fsol = simbody.model().inverse_dynamics_solved(*s, d.v, d.a);
    out.rigid.push_back(fr);
    out.simbody.push_back(id.f);
    out.simbody_solved.push_back(fsol);
    out.max_rel_diff = std::max(out.max_rel_diff, max_rel(id.f, fr));
    out.max_rel_diff_solved = std::max(out.max_rel_diff_solved, max_rel(fsol, fr));
    out.max_abs_diff_N = std::max(out.max_abs_diff_N, (id.f - fr).cwiseAbs().maxCoeff());
    out.min_abs_force_N = std::min(out.min_abs_force_N, fr.cwiseAbs().minCoeff());
    out.max_platform_acceleration_residual =
        std::max(out.max_platform_acceleration_residual, id.platform_acceleration_residual);
  }
  return out;
}

StaticCrosscheck crosscheck_static(const RigidBodyPlant& rigid, const SimbodyPlant& simbody) {
  const Machine& machine = rigid.machine();
  const auto s = machine.create_state();
  machine.kinematics(machine.home(), *s);
  StaticCrosscheck out;
  const TaskVector zero = TaskVector::Zero(machine.nv());
  out.rigid = machine.prototype_inverse_dynamics(*s, zero, zero);
  out.simbody = simbody.model().inverse_dynamics(*s, zero, zero).f;
  out.simbody_solved = simbody.model().inverse_dynamics_solved(*s, zero, zero);
  out.max_rel_diff =
      std::max(max_rel(out.simbody, out.rigid), max_rel(out.simbody_solved, out.rigid));
  return out;
}

namespace {

// y = (x, x_dot): the pose's rate (TaskSpace::pose_rate) and the plant's acceleration.
struct OpenLoop {
  const Plant* plant;
  const SliderForceSchedule* forces;
  std::unique_ptr<KinematicState> s;
  const TaskSpace* space;
  static void rhs(void* ctx, double t, const double* y, double* ydot) {
    auto& L = *static_cast<OpenLoop*>(ctx);
    const int np = L.space->npose(), nv = L.space->nv();
    TaskPose x;
    L.space->pose_from(y, x);
    TaskVector xdot;
    assign_from(xdot, y + np, nv);
    L.plant->kinematics(x, *L.s);
    const TaskVector xddot = L.plant->acceleration(*L.s, xdot, (*L.forces)(t));
    L.space->pose_rate(y, xdot, ydot);
    for (int k = 0; k < nv; ++k) ydot[np + k] = xddot(k);
  }
};

}  // namespace

OpenLoopRun integrate_open_loop(const Plant& plant, const TaskPose& x0, const TaskVector& xdot0,
                                const SliderForceSchedule& forces, const std::vector<double>& times,
                                const IntegratorOptions& options) {
  const TaskSpace& space = plant.machine().task_space();
  OpenLoop L{&plant, &forces, plant.machine().create_state(), &space};
  const int np = space.npose(), nv = space.nv();
  if (x0.size() != np || xdot0.size() != nv)
    throw Error("open loop: the initial pose and velocity must have the machine's " +
                std::to_string(np) + " and " + std::to_string(nv) + " coordinates");
  CvodeIntegrator cv(np + nv, &OpenLoop::rhs, &L, options);
  OpenLoopState y(np + nv);
  y << x0, xdot0;
  double t = times.empty() ? 0.0 : std::min(0.0, times.front());
  cv.reset(t, y.data());
  OpenLoopRun run;
  run.t.reserve(times.size());
  run.y.reserve(times.size());
  for (const double tk : times) {
    if (tk > t) t = cv.advance(tk, y.data());
    run.t.push_back(tk);
    run.y.push_back(y);
    if (space.has_orientation()) {  // the pose as the integrator leaves it, made a pose
      TaskPose x = run.y.back().head(np);
      space.normalise(x);
      run.y.back().head(np) = x;
    }
  }
  run.stats = cv.stats();
  return run;
}

ForwardCrosscheck crosscheck_forward(const RigidBodyPlant& rigid, const SimbodyPlant& simbody,
                                     const Trajectory& trajectory,
                                     const ForwardCrosscheckOptions& options) {
  const Machine& machine = rigid.machine();
  // The same forces for every run: our prototype's inverse dynamics along the trajectory, as a
  // function of time only (open loop).
  const std::shared_ptr<KinematicState> s = machine.create_state();
  const SliderForceSchedule forces = [&machine, &trajectory, s](double t) {
    const TrajectoryPoint d = trajectory.sample(t);
    machine.kinematics(d.p, *s);
    return machine.prototype_inverse_dynamics(*s, d.v, d.a);
  };
  ForwardCrosscheck out;
  out.options = options;
  out.t = sample_times(options.duration_s, options.rate_hz);
  const TrajectoryPoint d0 = trajectory.sample(0.0);
  const OpenLoopRun r = integrate_open_loop(rigid, d0.p, d0.v, forces, out.t, options.cvode);
  const OpenLoopRun sc = integrate_open_loop(simbody, d0.p, d0.v, forces, out.t, options.cvode);
  const SimbodyRun so = simbody.model().integrate(d0.p, d0.v, forces, out.t, options.simbody);
  out.rigid_cvode = r.y;
  out.simbody_cvode = sc.y;
  out.rigid_stats = r.stats;
  out.simbody_stats = sc.stats;
  out.simbody_own_steps = so.steps;
  const TaskSpace& space = machine.task_space();
  const int np = space.npose(), nv = space.nv();
  for (std::size_t k = 0; k < out.t.size(); ++k) {
    OpenLoopState own(np + nv);
    own << so.samples[k].x, so.samples[k].xdot;
    out.simbody_own.push_back(own);
    out.simbody_constraint_error.push_back(so.samples[k].constraint_error);
    const LoopDifference ds = loop_difference(space, sc.y[k], r.y[k]);
    const LoopDifference dow = loop_difference(space, own, r.y[k]);
    out.same_integrator_position = std::max(out.same_integrator_position, ds.position);
    out.same_integrator_velocity = std::max(out.same_integrator_velocity, ds.velocity);
    out.own_integrator_position = std::max(out.own_integrator_position, dow.position);
    out.own_integrator_velocity = std::max(out.own_integrator_velocity, dow.velocity);
    out.same_integrator_rotation = std::max(out.same_integrator_rotation, ds.rotation);
    out.same_integrator_angular_velocity =
        std::max(out.same_integrator_angular_velocity, ds.angular_velocity);
    out.own_integrator_rotation = std::max(out.own_integrator_rotation, dow.rotation);
    out.own_integrator_angular_velocity =
        std::max(out.own_integrator_angular_velocity, dow.angular_velocity);
    out.max_constraint_error = std::max(out.max_constraint_error, so.samples[k].constraint_error);
    const TaskPose x_d = trajectory.sample(out.t[k]).p;
    const double drift =
        space.has_orientation()
            ? space.difference(TaskPose(r.y[k].head(np)), x_d).head(space.rotations_from()).norm()
            : (Vec3(r.y[k].head(3)) - Vec3(x_d)).norm();
    out.max_drift_from_eq21 = std::max(out.max_drift_from_eq21, drift);
  }
  return out;
}

EnergyCrosscheck crosscheck_energy(const RigidBodyPlant& rigid, const SimbodyPlant& simbody,
                                   const TaskPose& x0, const TaskVector& xdot0, double duration_s,
                                   double rate_hz, const SimbodyIntegratorOptions& options) {
  const Machine& machine = rigid.machine();
  EnergyCrosscheck out;
  out.duration_s = duration_s;
  out.t = sample_times(duration_s, rate_hz);
  const int nq = machine.nq();
  const SliderForceSchedule none = [nq](double) { return JointVector::Zero(nq).eval(); };
  const SimbodyRun run = simbody.model().integrate(x0, xdot0, none, out.t, options);
  const auto s = machine.create_state();
  const double E0 = run.samples.front().energy;
  for (const SimbodySample& smp : run.samples) {
    machine.kinematics(smp.x, *s);
    const double T = machine.kinetic_energy(*s, smp.xdot);
    const double E_ours = T + machine.potential_energy(*s);
    out.energy_simbody.push_back(smp.energy);
    out.energy_ours.push_back(E_ours);
    out.max_drift_J = std::max(out.max_drift_J, std::abs(smp.energy - E0));
    out.max_kinetic_J = std::max(out.max_kinetic_J, T);
    out.max_model_diff_J = std::max(out.max_model_diff_J, std::abs(smp.energy - E_ours));
    out.max_constraint_error = std::max(out.max_constraint_error, smp.constraint_error);
  }
  return out;
}

}  // namespace pkmlab
