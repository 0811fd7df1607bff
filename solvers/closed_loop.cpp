#include "solvers/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/errors.hpp"
#include "solvers/control_path.hpp"
#include "solvers/loop_output.hpp"

namespace pkmlab {

namespace {

using StateMap = Eigen::Map<const LoopState>;

// "at t = ... s, x = [...] m, x_dot = [...] m/s" (the pose's and the velocity's coordinates as
// integrated: with orientation, the quaternion and the twist).
std::string state_str(double t, const MechanicalState& y, int npose) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "at t = %.9g s, x = [", t);
  std::string s = buf;
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.9g", y(i));
    s += buf;
    if (i + 1 == npose)
      s += "] m, x_dot = [";
    else if (i + 1 < y.size())
      s += ", ";
  }
  return s + "] m/s";
}

// The offset `o` of a pose or velocity of dimension nv: zero when empty, else nv values.
TaskVector offset_of(const TaskVector& o, int nv, const char* what) {
  if (o.size() == 0) return TaskVector::Zero(nv);
  if (o.size() != nv)
    throw Error(std::string("simulation: the initial ") + what + " offset has " +
                std::to_string(o.size()) + " values for a task space of dimension " +
                std::to_string(nv));
  return o;
}

bool same_options(const IntegratorOptions& a, const IntegratorOptions& b) {
  return a.method == b.method && a.rtol == b.rtol && a.atol == b.atol &&
         a.max_steps == b.max_steps && a.max_step == b.max_step &&
         a.initial_step == b.initial_step && a.max_order == b.max_order &&
         a.small_vector_ops == b.small_vector_ops;
}

}  // namespace

struct ClosedLoopSimulator::Loop {
  const Plant* plant = nullptr;
  JointSensor sensor;
  ControlPath path;
  int nx = 6;  // (x, x_dot): npose + nv
  int n = 6, np = 0, nc = 0;
  bool continuous = true;
  JointVector f_hold;
  LoopState zdot_hold;  // sampled mode: the controller states' rates, held with f
  double last_t = 0;
  MechanicalState last_y;
  long control_updates = 0;

  // Sampled mode: the integrator carries (x, x_dot) and the plant's states less those the plant
  // solves in closed form under the held command (Plant::held_states, when `held` is set); the
  // controller's states advance at their held rates from the last control instant t_k. m is the
  // integrator's size; with no held states the integrator restarts at every control instant.
  Plant::HeldRange held;
  std::unique_ptr<Plant::Hold> hold;
  int m = 6;
  LoopState zc_k, scratch, scratch_dot;
  double t_k = 0;

  Loop(const Plant& p, const Controller& c, const Trajectory& traj, const SensorOptions& so)
      : plant(&p),
        sensor(p.machine(), so),
        path(p, c, traj, sensor),
        nx(path.mechanical_size()),
        n(nx + p.state_size() + c.state_size()),
        np(p.state_size()),
        nc(c.state_size()) {
    f_hold = JointVector::Zero(p.machine().nq());
    last_y = MechanicalState::Zero(nx);
    zdot_hold = LoopState::Zero(nc);
    zc_k = LoopState::Zero(nc);
    scratch = LoopState::Zero(n);
    scratch_dot = LoopState::Zero(n);
  }

  void set_sampled(bool closed_form) {
    if (closed_form) hold = plant->create_hold();
    held = hold ? plant->held_states() : Plant::HeldRange{};
    m = nx + np - held.count;
  }
  // The integrator's part of a whole state y, and back (the plant's held states at t from the
  // hold, the controller's at their held rates).
  void compress(const double* y, double* ode) const {
    std::copy_n(y, nx + held.first, ode);
    std::copy_n(y + nx + held.first + held.count, np - held.first - held.count,
                ode + nx + held.first);
  }
  void expand(double t, const double* ode, double* y, bool controller_states) const {
    std::copy_n(ode, nx + held.first, y);
    std::copy_n(ode + nx + held.first, np - held.first - held.count,
                y + nx + held.first + held.count);
    if (hold) plant->held_at(*hold, t, y + nx);
    if (controller_states)
      for (int k = 0; k < nc; ++k) y[nx + np + k] = zc_k(k) + zdot_hold(k) * (t - t_k);
  }

  // The controller's forces at the state y: sensing, then control.
  JointVector control(double t, const double* y, double* zdot) {
    // Where a failure inside sensing or control is reported (also outside the RHS).
    last_t = t;
    assign_from(last_y, y, nx);
    ++control_updates;
    return path.forces(t, y, zdot);
  }
};

ClosedLoopSimulator::ClosedLoopSimulator() = default;
ClosedLoopSimulator::~ClosedLoopSimulator() = default;

const ClosedLoopSimulator::DesiredOnGrid& ClosedLoopSimulator::desired_on_grid(
    const Trajectory& trajectory, long k0, long k1, double rate_hz) {
  DesiredOnGrid& d = desired_;
  if (d.trajectory_id == trajectory.instance_id() && d.k0 == k0 && d.k1 == k1 &&
      d.rate_hz == rate_hz)
    return d;
  d.trajectory_id = 0;  // invalid until filled (sample() may throw)
  d.points.clear();
  d.points.reserve(static_cast<std::size_t>(std::max(0L, k1 - k0 + 1)));
  for (long k = k0; k <= k1; ++k)
    assign(d.points.emplace_back(), trajectory.sample(static_cast<double>(k) / rate_hz));
  d.k0 = k0;
  d.k1 = k1;
  d.rate_hz = rate_hz;
  d.trajectory_id = trajectory.instance_id();
  return d;
}

void ClosedLoopSimulator::rhs(void* ctx, double t, const double* y, double* ydot) {
  Loop& L = *static_cast<Loop*>(ctx);
  const int nx = L.nx, npose = L.path.npose;
  L.last_t = t;
  assign_from(L.last_y, y, nx);
  const TaskVector xdot = L.path.velocity_of(y);
  TaskVector xddot;
  if (L.continuous) {
    const JointVector f = L.control(t, y, ydot + nx + L.np);
    xddot = L.plant->dynamics(t, *L.path.s_true, xdot, f, y + nx, ydot + nx);
  } else {
    // The plant under the held force, its held states from their closed form.
    L.path.true_kinematics(L.path.pose_of(y));
    L.expand(t, y, L.scratch.data(), false);
    xddot = L.plant->dynamics(t, *L.path.s_true, xdot, L.f_hold, L.scratch.data() + nx,
                              L.scratch_dot.data() + nx);
    L.compress(L.scratch_dot.data(), ydot);
  }
  L.path.space->pose_rate(y, xdot, ydot);
  for (int k = 0; k < L.path.nv; ++k) ydot[npose + k] = xddot(k);
}

SimulationResult ClosedLoopSimulator::run(const Plant& plant, const Controller& controller,
                                          const Trajectory& trajectory,
                                          const SimulationOptions& opt) {
  SimulationResult res;
  run(plant, controller, trajectory, opt, res);
  return res;
}

void ClosedLoopSimulator::run(const Plant& plant, const Controller& controller,
                              const Trajectory& trajectory, const SimulationOptions& opt,
                              SimulationResult& res) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (!(opt.t_end > opt.t_start) || !(opt.output_rate_hz > 0) ||
      (opt.mode == ControlMode::Sampled && !(opt.control_rate_hz > 0)))
    throw Error("simulation: need t_end > t_start and positive output and control rates");
  if (plant.machine().type() != controller.model().type())
    throw Error("simulation: the plant is a '" + plant.machine().type() +
                "' machine and the controller's model a '" + controller.model().type() + "'");
  // Sampled-data sensing (quantisation, delay, velocity from positions) reads the encoders once
  // per control period: it needs the sampled loop and the joint path.
  SensorOptions sensor = opt.sensor;
  if (sensor.sampled.on) {
    if (opt.mode != ControlMode::Sampled || sensor.exact_state)
      throw Error(
          "simulation: encoder quantisation, measurement delay and velocity from positions need "
          "sampled-data control (simulation.control = \"sampled\") and the joint sensor "
          "(simulation.sensor = \"joints\")");
    const int delay = sensor.sampled.delay_periods;
    if (delay < 0 || delay > effects::kMaxDelayPeriods)
      throw Error("simulation: a measurement delay of " + std::to_string(delay) +
                  " periods is outside [0, " + std::to_string(effects::kMaxDelayPeriods) + "]");
    sensor.sampled.period_s = 1.0 / opt.control_rate_hz;
  }
  Loop L(plant, controller, trajectory, sensor);
  if (L.n > kMaxLoopStates || L.np < 0 || L.nc < 0)
    throw Error("simulation: " + std::to_string(L.n) + " states (the plant's " +
                std::to_string(L.np) + ", the controller's " + std::to_string(L.nc) +
                ") exceed the simulator's " + std::to_string(kMaxLoopStates));
  L.continuous = opt.mode == ControlMode::Continuous;
  if (!L.continuous) L.set_sampled(opt.sampled_integration == SampledIntegration::Hold);
  const int m = L.continuous ? L.n : L.m;
  L.path.joint_limits = opt.joint_limits;
  // The recording observer: its own sensing and control data, started where the loop starts.
  std::optional<ControlPath> recorder;
  if (L.continuous && opt.record_forces) recorder.emplace(plant, controller, trajectory, L.sensor);

  IntegratorOptions iopt = opt.integrator;
  if (opt.auto_method && L.hold) {
    // A sampled loop whose actuator chain the plant holds in closed form: Adams (SimulationOptions
    // and docs/SPEED.md; the controller is not in the integrator, whose stiffest states went).
    iopt.method = OdeMethod::Adams;
  } else if (opt.auto_method) {
    // The fastest pole from a few points of the trajectory (cheap: no closed loop).
    const std::optional<double> hz =
        controller.bandwidth_hz(BandwidthContext{&trajectory, std::max(opt.t_end, 0.0), 3});
    const double fastest = std::max(hz ? 2.0 * kPi * *hz : 0.0, plant.fastest_rate_rad_s());
    iopt.method = fastest > opt.stiff_pole_rad_s ? OdeMethod::Bdf : OdeMethod::Adams;
  }
  if (!integrator_ || integrator_size_ != m || !same_options(integrator_options_, iopt)) {
    integrator_ = std::make_unique<CvodeIntegrator>(m, &ClosedLoopSimulator::rhs, &L, iopt);
    integrator_options_ = iopt;
    integrator_size_ = m;
  } else {
    integrator_->set_rhs(&ClosedLoopSimulator::rhs, &L);
  }
  CvodeIntegrator& cv = *integrator_;
  const IntegratorStats stats0 = cv.stats();

  std::vector<Sample> buffer = std::move(res.samples);
  std::vector<double> state_buffer = std::move(res.states);
  buffer.clear();
  state_buffer.clear();
  res = SimulationResult{};
  res.samples = std::move(buffer);
  res.states = std::move(state_buffer);
  res.states_per_sample = opt.record_states ? L.np + L.nc : 0;

  // The initial state: on the desired motion (plus the offsets), the plant's and the
  // controller's own initial values.
  const TrajectoryPoint d0 = trajectory.sample(opt.t_start);
  const int npose = L.path.npose, nv = L.path.nv, nx = L.nx;
  const TaskSpace& space = plant.machine().task_space();
  LoopState y = LoopState::Zero(L.n);
  y.head(npose) = space.step(d0.p, offset_of(opt.initial_position_offset, nv, "position"));
  y.segment(npose, nv) = d0.v + offset_of(opt.initial_velocity_offset, nv, "velocity");
  L.last_t = opt.t_start;
  L.last_y = y.head(nx);
  L.sensor.reset(*L.path.sensor_data, y.head(npose));
  if (recorder) {
    L.sensor.reset(*recorder->sensor_data, y.head(npose));
    recorder->joint_limits = opt.joint_limits;
    // Exact joint readings through FK from the true position give the true state back (to FK's
    // tolerance): the observer skips the FK and the sensed state's kinematics.
    const SensorOptions& so = L.sensor.options();
    recorder->true_state_readings = !so.exact_state && !so.noise.enabled() && !so.sampled.on &&
                                    so.fk_start == FkStart::TruePosition && plant.reads_joints();
  }

  // Output grid k / rate on [max(t_start, 0), t_end]; sample instants j / control_rate.
  const double t_out0 = std::max(opt.t_start, 0.0);
  const double n_samples = std::floor(opt.t_end * opt.output_rate_hz + 1e-9) -
                           std::ceil(t_out0 * opt.output_rate_hz - 1e-9) + 1;
  const auto num = [](double v) { return ParameterError::format_value(v); };
  if (!(n_samples <= opt.max_samples))
    throw Error("simulation: " + num(n_samples) + " output samples (t_end " + num(opt.t_end) +
                " s at " + num(opt.output_rate_hz) + " Hz, about " +
                num(std::ceil(n_samples * static_cast<double>(sizeof(Sample)) / 1e6)) +
                " MB) exceed the limit of " + num(opt.max_samples) + " samples");
  const double updates = (opt.t_end - opt.t_start) * opt.control_rate_hz;
  if (opt.mode == ControlMode::Sampled && !(updates <= opt.max_control_updates))
    throw Error("simulation: " + num(updates) + " control updates (" + num(opt.control_rate_hz) +
                " Hz over " + num(opt.t_end - opt.t_start) + " s) exceed the limit of " +
                num(opt.max_control_updates));
  const long k0 = static_cast<long>(std::ceil(t_out0 * opt.output_rate_hz - 1e-9));
  const long k1 = static_cast<long>(std::floor(opt.t_end * opt.output_rate_hz + 1e-9));
  res.samples.reserve(static_cast<std::size_t>(std::max(0L, k1 - k0 + 1)));
  if (opt.record_states)
    res.states.reserve(static_cast<std::size_t>(std::max(0L, k1 - k0 + 1)) *
                       static_cast<std::size_t>(L.np + L.nc));
  long j_next = 0;
  double t_sample_next = INFINITY;
  auto sample_time = [&](long j) { return static_cast<double>(j) / opt.control_rate_hz; };

  double t = opt.t_start;
  const double step_budget = opt.max_steps_per_second * (opt.t_end - opt.t_start);
  auto check_budget = [&] {
    if (static_cast<double>(cv.stats().steps - stats0.steps) > step_budget)
      throw CvodeError("too much work: more than " +
                           std::to_string(static_cast<long>(step_budget)) +
                           " CVODE steps (simulation.max_steps_per_second = " +
                           std::to_string(opt.max_steps_per_second) + "); the loop is too stiff",
                       -1, L.last_t);
  };
  // Sampled mode: the integrator's state, and the next instant at which the plant jumps.
  LoopState y_ode = LoopState::Zero(m);
  constexpr double kEventTol = 1e-9;  // an event this close to a control instant happens there
  double t_event = INFINITY;
  // The held force (and controller-state rates) at a control instant, from the whole state y.
  auto sample_control = [&](double ts) {
    L.f_hold = L.control(ts, y.data(), L.nc > 0 ? L.zdot_hold.data() : nullptr);
    L.zc_k = y.segment(nx + L.np, L.nc);
    L.t_k = ts;
    if (L.hold) plant.hold(ts, L.f_hold, y.data() + nx, *L.hold);
  };
  // The integrator's stop: the next control instant, the run's end or a plant's event before it.
  auto set_stop = [&] {
    const double ts = std::min(t_sample_next, opt.t_end);
    cv.set_stop_time(t_event < ts - kEventTol ? t_event : ts);
  };
  // Restarts the integrator at t (the right-hand side jumps there) and finds the next event.
  auto restart_sampled = [&] {
    cv.reset(t, y_ode.data());
    t_event = plant.next_event(t + kEventTol);
  };
  // Integrates the sampled loop to `target` (at most the next control instant), restarting at
  // each event on the way, and sets the whole state y there.
  auto advance_sampled = [&](double target) {
    while (t_event < target - kEventTol) {
      if (t_event > t) t = cv.advance(t_event, y_ode.data());
      restart_sampled();
      set_stop();
    }
    if (target > t) t = cv.advance(target, y_ode.data());
    L.expand(t, y_ode.data(), y.data(), true);
  };
  const std::vector<TrajectoryPoint>* desired = nullptr;  // x_d on the output grid
  try {
    desired = &desired_on_grid(trajectory, k0, k1, opt.output_rate_hz).points;
    if (L.np > 0) {
      // In equilibrium with the true machine's inverse dynamics along the desired motion.
      L.path.true_kinematics(L.path.pose_of(y.data()));
      const TaskVector v0 = L.path.velocity_of(y.data());
      const JointVector f0 = plant.machine().prototype_inverse_dynamics(*L.path.s_true, v0, d0.a);
      plant.initial_state(*L.path.s_true, v0, f0, y.data() + nx);
    }
    if (L.nc > 0) controller.initial_state(y.data() + nx + L.np);
    if (L.continuous) {
      cv.reset(t, y.data());
    } else {
      L.compress(y.data(), y_ode.data());
      restart_sampled();
      sample_control(t);
      j_next = static_cast<long>(std::floor(t * opt.control_rate_hz + 1e-9)) + 1;
      t_sample_next = sample_time(j_next);
      set_stop();
    }
    // Continuous mode: CVODE takes its own steps (one-step mode) and the outputs are read from
    // its interpolant within each step, with no restart and no CVode call per output.
    double t_reached = t;
    LoopState y_step = y;
    // Hermite modes: the current step [t_a, t_b] with states and derivatives at both ends.
    const bool quintic = opt.interpolation == SimulationOptions::Interpolation::Quintic;
    const bool hermite = quintic || opt.interpolation == SimulationOptions::Interpolation::Hermite;
    HermiteStep step;
    step.t_a = step.t_b = t;
    step.y_a = step.y_b = y;
    step.yd_a = step.ydd_a = step.ydd_b = LoopState::Zero(L.n);
    if (hermite && L.continuous) cv.derivative_output(t, step.yd_a.data());
    step.yd_b = step.yd_a;
    // Whether an output needs the whole state (the recorder's forces, the recorded internal
    // states) or only (x, x_dot).
    const bool full_state = L.n > nx && (recorder || opt.record_states);
    const int n_out = full_state ? L.n : nx;
    bool have_ydd_b = false;  // y'' at the step's end is known
    const RecordErrors record = record_errors_for(space);
    for (long k = k0; k <= k1; ++k) {
      const double t_out = static_cast<double>(k) / opt.output_rate_hz;
      if (L.continuous) {
        if (hermite) {
          while (t_reached < t_out) {
            check_budget();
            step.t_a = t_reached;
            step.y_a = step.y_b;
            step.yd_a = step.yd_b;
            step.ydd_a = step.ydd_b;
            const bool have_ydd_a = have_ydd_b;
            t_reached = step.t_b = cv.step(opt.t_end, step.y_b.data());
            cv.derivative_output(t_reached, step.yd_b.data());
            step.quintic = quintic && cv.last_order() >= 2;
            if (step.quintic) {
              // y'' from the step just taken, at both of its ends (the start's from this
              // step's interpolant when the previous step gave none).
              cv.derivative_output(t_reached, step.ydd_b.data(), 2);
              if (!have_ydd_a) cv.derivative_output(step.t_a, step.ydd_a.data(), 2);
            }
            have_ydd_b = step.quintic;
          }
          step.interpolate(t_out, n_out, y);
        } else {
          while (t_reached < t_out) {
            check_budget();
            t_reached = cv.step(opt.t_end, y_step.data());
          }
          cv.dense_output(t_out, y.data());
        }
        t = t_out;
      } else {
        // Sampled mode: stop at every sample instant before t_out and update the held force
        // there. The integrator restarts where the right-hand side jumps: at every instant when
        // the command reaches the machine directly, else (the plant holds its actuator chain in
        // closed form, so the force is continuous) only at the plant's events.
        while (t_sample_next <= t_out + 1e-12) {
          advance_sampled(t_sample_next);
          sample_control(t);
          if (!L.hold || std::abs(t_event - t) <= kEventTol) restart_sampled();
          ++j_next;
          t_sample_next = sample_time(j_next);
          set_stop();
        }
        advance_sampled(t_out);
      }
      // Filled in place (no copy of its vectors); taken back if anything below throws, so that
      // the samples hold complete, finite outputs only.
      Sample& s = res.samples.emplace_back();
      struct TakeBackUnlessKept {
        std::vector<Sample>& samples;
        bool kept = false;
        ~TakeBackUnlessKept() {
          if (!kept) samples.pop_back();
        }
      } sample_guard{res.samples, false};
      s.t = t_out;
      const TrajectoryPoint& d = (*desired)[static_cast<std::size_t>(k - k0)];
      record(space, d, y.data(), s);
      if (!L.continuous) {
        assign(s.f, L.f_hold);
      } else if (recorder) {
        L.last_t = t_out;
        assign_from(L.last_y, y.data(), nx);
        assign(s.f, recorder->forces(t_out, y.data(), nullptr, &d));
      } else {
        s.f.setZero(plant.machine().nq());
      }
      const bool y_finite = full_state ? y.allFinite()
                            : nx == 6  ? y.head<6>().allFinite()
                                       : y.head(nx).allFinite();
      if (!all_finite(s.f) || !y_finite)
        throw Error("non-finite state or actuator force " + state_str(t_out, y.head(nx), npose));
      sample_guard.kept = true;
      if (opt.record_states) res.states.insert(res.states.end(), y.data() + nx, y.data() + L.n);
    }
  } catch (const KinematicsError& e) {
    res.ok = false;
    res.failure_kind = KinematicsError::kind_name(e.kind());
    res.failure_message =
        std::string(e.what()) + " (" + state_str(L.last_t, L.last_y, L.path.npose) + ")";
  } catch (const CvodeError& e) {
    res.ok = false;
    res.failure_kind = "cvode";
    res.failure_message =
        std::string(e.what()) + " (" + state_str(L.last_t, L.last_y, L.path.npose) + ")";
  } catch (const std::exception& e) {  // pkmlab::Error, or anything a user's controller throws
    res.ok = false;
    res.failure_kind = "error";
    res.failure_message =
        std::string(e.what()) + " (" + state_str(L.last_t, L.last_y, L.path.npose) + ")";
  }
  if (!res.ok) {
    res.failure_t = L.last_t;
    res.failure_state = L.last_y;
  }
  const IntegratorStats st = cv.stats();
  res.stats.steps = st.steps - stats0.steps;
  res.stats.rhs_evals = st.rhs_evals - stats0.rhs_evals;
  res.stats.error_test_fails = st.error_test_fails - stats0.error_test_fails;
  res.stats.nonlin_conv_fails = st.nonlin_conv_fails - stats0.nonlin_conv_fails;
  res.stats.reinits = st.reinits - stats0.reinits;
  res.stats.fk_iterations = L.path.sensor_data->fk_iterations;
  res.stats.fk_calls = L.path.sensor_data->fk_calls;
  res.stats.control_updates = L.control_updates;
  res.stats.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // The integrator keeps a pointer to this run's Loop: leave it pointing at nothing live.
  cv.set_rhs(&ClosedLoopSimulator::rhs, nullptr);
}

}  // namespace pkmlab
