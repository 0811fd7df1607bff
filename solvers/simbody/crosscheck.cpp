#include "solvers/simbody/crosscheck.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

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

double max_rel(const Vec3& a, const Vec3& ref) {
  return (a - ref).cwiseAbs().cwiseQuotient(ref.cwiseAbs()).maxCoeff();
}

}  // namespace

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
    const Vec3 fr = machine.prototype_inverse_dynamics(*s, d.v, d.a);
    const SimbodyInverseDynamics id = simbody.model().inverse_dynamics(*s, d.v, d.a);
    const Vec3 fsol = simbody.model().inverse_dynamics_solved(*s, d.v, d.a);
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
  out.rigid = machine.prototype_inverse_dynamics(*s, Vec3::Zero(), Vec3::Zero());
  out.simbody = simbody.model().inverse_dynamics(*s, Vec3::Zero(), Vec3::Zero()).f;
  out.simbody_solved = simbody.model().inverse_dynamics_solved(*s, Vec3::Zero(), Vec3::Zero());
  out.max_rel_diff =
      std::max(max_rel(out.simbody, out.rigid), max_rel(out.simbody_solved, out.rigid));
  return out;
}

namespace {

struct OpenLoop {
  const Plant* plant;
  const SliderForceSchedule* forces;
  std::unique_ptr<KinematicState> s;
  static void rhs(void* ctx, double t, const double* y, double* ydot) {
    auto& L = *static_cast<OpenLoop*>(ctx);
    const Vec3 x(y[0], y[1], y[2]), xdot(y[3], y[4], y[5]);
    L.plant->kinematics(x, *L.s);
    const Vec3 xddot = L.plant->acceleration(*L.s, xdot, (*L.forces)(t));
    for (int k = 0; k < 3; ++k) {
      ydot[k] = xdot(k);
      ydot[3 + k] = xddot(k);
    }
  }
};

}  // namespace

OpenLoopRun integrate_open_loop(const Plant& plant, const Vec3& x0, const Vec3& xdot0,
                                const SliderForceSchedule& forces, const std::vector<double>& times,
                                const IntegratorOptions& options) {
  OpenLoop L{&plant, &forces, plant.machine().create_state()};
  CvodeIntegrator cv(6, &OpenLoop::rhs, &L, options);
  Vec6 y;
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
  for (std::size_t k = 0; k < out.t.size(); ++k) {
    Vec6 own;
    own << so.samples[k].x, so.samples[k].xdot;
    out.simbody_own.push_back(own);
    out.simbody_constraint_error.push_back(so.samples[k].constraint_error);
    const Vec6 ds = sc.y[k] - r.y[k], dow = own - r.y[k];
    out.same_integrator_position = std::max(out.same_integrator_position, ds.head<3>().norm());
    out.same_integrator_velocity = std::max(out.same_integrator_velocity, ds.tail<3>().norm());
    out.own_integrator_position = std::max(out.own_integrator_position, dow.head<3>().norm());
    out.own_integrator_velocity = std::max(out.own_integrator_velocity, dow.tail<3>().norm());
    out.max_constraint_error = std::max(out.max_constraint_error, so.samples[k].constraint_error);
    out.max_drift_from_eq21 = std::max(out.max_drift_from_eq21,
                                       (r.y[k].head<3>() - trajectory.sample(out.t[k]).p).norm());
  }
  return out;
}

EnergyCrosscheck crosscheck_energy(const RigidBodyPlant& rigid, const SimbodyPlant& simbody,
                                   const Vec3& x0, const Vec3& xdot0, double duration_s,
                                   double rate_hz, const SimbodyIntegratorOptions& options) {
  const Machine& machine = rigid.machine();
  EnergyCrosscheck out;
  out.duration_s = duration_s;
  out.t = sample_times(duration_s, rate_hz);
  const SliderForceSchedule none = [](double) { return Vec3::Zero().eval(); };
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
