#include "solvers/tracking.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <utility>

#include "core/effects/plant_effects.hpp"
#include "core/errors.hpp"

namespace pkmlab {

ErrorSeries error_series(const SimulationResult& r, const TaskSpace& space) {
  ErrorSeries s;
  s.rotations_from = space.rotations_from();
  s.t.reserve(r.samples.size());
  s.e.reserve(r.samples.size());
  s.edot.reserve(r.samples.size());
  for (const Sample& x : r.samples) {
    s.t.push_back(x.t);
    assign(s.e.emplace_back(), x.e);
    assign(s.edot.emplace_back(), x.edot);
  }
  return s;
}

std::string TrackingOutcome::failed_in() const {
  if (!run.ok) return "run";
  if (forced && !forced->ok) return "forced_response";
  if (!metrics) return "metrics";
  return "";
}

std::string TrackingOutcome::reason() const {
  if (!run.ok) return run.failure_kind;
  if (forced && !forced->ok) return forced->failure_kind;
  if (!metrics) return "metrics";
  return "";
}

std::string TrackingOutcome::failure_kind() const {
  const std::string where = failed_in();
  return where == "forced_response" ? "forced_response_" + reason() : reason();
}

std::string TrackingOutcome::failure_message() const {
  if (!run.ok) return run.failure_message;
  if (forced && !forced->ok) return "forced response: " + forced->failure_message;
  if (!metrics) return metrics_error.empty() ? "no metrics computed" : metrics_error;
  return "";
}

double TrackingOutcome::failure_t() const {
  if (!run.ok) return run.failure_t;
  if (forced && !forced->ok) return forced->failure_t;
  return 0.0;
}

namespace {

// The forced response of a controller whose states are held during the lead
// (Controller::hold_states_in_forced_lead): the same controller, its states' rates set to zero
// before t_release (the run's start), so that they keep initial_state() until then.
class StatesHeldBefore final : public Controller {
 public:
  StatesHeldBefore(const Controller& inner, double t_release)
      : Controller(inner.model_ptr(), inner.name()), inner_(inner), t_release_(t_release) {}
  std::unique_ptr<ControllerData> create_data() const override { return inner_.create_data(); }
  JointVector joint_forces(const ControlInput& in, ControllerData& data) const override {
    const JointVector f = inner_.joint_forces(in, data);
    if (in.zdot != nullptr && in.t < t_release_)
      for (int k = 0; k < inner_.state_size(); ++k) in.zdot[k] = 0.0;
    return f;
  }
  std::string name() const override { return inner_.name(); }
  std::optional<double> bandwidth_hz(const BandwidthContext& c) const override {
    return inner_.bandwidth_hz(c);
  }
  std::optional<double> slowest_decay_rate(const BandwidthContext& c) const override {
    return inner_.slowest_decay_rate(c);
  }
  int state_size() const override { return inner_.state_size(); }
  void initial_state(double* z) const override { inner_.initial_state(z); }

 private:
  const Controller& inner_;
  double t_release_;
};

}  // namespace

double forced_response_lead(const Controller& controller, const Trajectory& trajectory,
                            double t_end, double forced_lead_s, double lead_decay) {
  if (!(lead_decay > 0.0 && lead_decay < 1.0)) return forced_lead_s;
  const std::optional<double> sigma =
      controller.slowest_decay_rate(BandwidthContext{&trajectory, t_end, 5});
  if (!sigma || !(*sigma > 0.0)) return forced_lead_s;  // no rule, or not decaying: the maximum
  const double ln = std::log(1.0 / lead_decay);
  return std::min(forced_lead_s, (ln + 2.0 * std::log(ln)) / *sigma);
}

namespace {

const effects::EffectsPlant* saturating_plant(const Plant& plant) {
  const auto* e = dynamic_cast<const effects::EffectsPlant*>(&plant);
  return e != nullptr && e->effects().actuator.force_limit > 0.0 ? e : nullptr;
}

}  // namespace

bool plant_saturates(const Plant& plant) { return saturating_plant(plant) != nullptr; }

std::vector<char> saturation_flags(const Plant& plant, const SimulationResult& run) {
  const effects::EffectsPlant* e = saturating_plant(plant);
  if (e == nullptr) return {};
  const std::size_t n = run.samples.size();
  const auto per = static_cast<std::size_t>(run.states_per_sample);
  if (per < static_cast<std::size_t>(e->state_size()) || run.states.size() < n * per)
    throw Error("saturated_time: the run holds no internal states (record_states)");
  const double none = 0.0;  // a plant without internal states (a force limit alone)
  std::vector<char> flags(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    flags[i] = e->saturated(run.samples[i].f, per == 0 ? &none : run.states.data() + i * per);
  return flags;
}

std::optional<double> saturated_time(const Plant& plant, const SimulationResult& run,
                                     double output_rate_hz) {
  if (saturating_plant(plant) == nullptr) return std::nullopt;
  const std::vector<char> flags = saturation_flags(plant, run);
  const long count = std::count(flags.begin(), flags.end(), 1);
  return static_cast<double>(count) / output_rate_hz;
}

namespace {

// The verdict of a successful run from what run_tracking already holds: its error series, its
// saturation flags (empty without a force limit) and whether it recorded the commands.
StabilityVerdict stability_of(const Plant& plant, const SimulationResult& run,
                              const ErrorSeries& series, std::span<const char> saturation,
                              bool commands, const SimulationOptions& options,
                              const VerdictOptions& verdict) {
  std::vector<TimeInterval> events;
  if (const auto* e = dynamic_cast<const effects::EffectsPlant*>(&plant)) {
    const effects::Disturbances& d = e->effects().disturbances;
    if (d.payload()) events.push_back({d.payload_time_s, d.payload_time_s});
    if (d.pulse()) events.push_back({d.pulse_start_s, d.pulse_start_s + d.pulse_duration_s});
  }
  // One encoder count (or the joint noise's sigma) in the task space: ||dx/dq||_2 at x_d(0)
  // (with orientation, of the translations' and of the rotations' rows of J^-1 apart).
  const int rot = plant.machine().task_space().rotations_from();
  double count_m = 0.0, count_rad = 0.0;
  const double joint =
      std::max(options.mode == ControlMode::Sampled ? options.sensor.sampled.resolution : 0.0,
               options.sensor.noise.enabled() ? options.sensor.noise.sigma : 0.0);
  if (joint > 0.0 && !run.samples.empty() && !options.sensor.exact_state) {
    const auto s = plant.machine().create_state();
    plant.machine().kinematics(run.samples.front().xd, *s);
    const auto norm2 = [](const auto& m) {
      return Eigen::JacobiSVD<std::decay_t<decltype(m)>>(m).singularValues()(0);
    };
    if (rot < 0) {
      count_m = joint * with_fixed_3x3(s->J_inv, norm2);
    } else {
      count_m = joint * norm2(Eigen::MatrixXd(s->J_inv.topRows(rot)));
      count_rad = joint * norm2(Eigen::MatrixXd(s->J_inv.middleRows(rot, 3)));
    }
  }
  std::vector<JointVector> f;
  if (commands) {
    f.reserve(run.samples.size());
    for (const Sample& x : run.samples) assign(f.emplace_back(), x.f);
  }
  if (rot < 0)
    return classify_stability(VerdictInput{series.t, series.e, saturation, events, count_m, f},
                              verdict);
  // Translations (m) and rotations (rad) each judged on their own amplitude, never pooled.
  std::vector<TaskVector> et(series.e.size()), er(series.e.size());
  for (std::size_t k = 0; k < series.e.size(); ++k) {
    et[k] = series.e[k].head(rot);
    er[k] = series.e[k].segment(rot, 3);
  }
  return combine_groups(
      classify_stability(VerdictInput{series.t, et, saturation, events, count_m, f}, verdict),
      classify_stability(VerdictInput{series.t, er, saturation, events, count_rad, f, true},
                         verdict));
}

}  // namespace

StabilityVerdict run_stability(const Plant& plant, const SimulationResult& run,
                               const SimulationOptions& options, const VerdictOptions& verdict) {
  if (!run.ok) return verdict_of_failure(run.failure_kind, run.failure_t);
  std::vector<char> sat;
  if (saturating_plant(plant) != nullptr && options.record_states && options.record_forces)
    sat = saturation_flags(plant, run);
  return stability_of(plant, run, error_series(run, plant.machine().task_space()), sat,
                      options.record_forces || options.mode == ControlMode::Sampled, options,
                      verdict);
}

SampledMargin tracking_margin(const Plant& plant, const Controller& controller,
                              const Trajectory& trajectory, const SimulationOptions& options,
                              const Plant* ideal, double window_fraction) {
  if (options.mode != ControlMode::Sampled)
    return sampled_margin(plant, controller, trajectory, options);
  MarginOptions mo;
  mo.points = kMarginPoints;
  mo.t_from = std::max(0.0, (1.0 - window_fraction) * options.t_end);
  SimulationResult ir;
  if (ideal != nullptr) {
    SimulationOptions io;
    io.t_start = options.t_start;
    io.t_end = options.t_end;
    io.output_rate_hz = options.output_rate_hz;
    io.integrator = options.integrator;
    io.auto_method = options.auto_method;
    io.stiff_pole_rad_s = options.stiff_pole_rad_s;
    io.sensor.exact_state = true;
    io.initial_position_offset = options.initial_position_offset;
    io.initial_velocity_offset = options.initial_velocity_offset;
    io.record_forces = false;
    io.record_states = controller.state_size() > 0;  // an adaptive law's estimates
    io.joint_limits = options.joint_limits;
    ClosedLoopSimulator isim;
    isim.run(*ideal, controller, trajectory, io, ir);
    if (ir.ok && !ir.samples.empty()) {
      const int nc = controller.state_size(), per = ir.states_per_sample;
      mo.operating_point = [&ir, nc, per, rate = io.output_rate_hz](double t) {
        const double k = std::round((t - ir.samples.front().t) * rate);
        const auto i = static_cast<std::size_t>(
            std::clamp(k, 0.0, static_cast<double>(ir.samples.size() - 1)));
        MarginOptions::OperatingPoint op{ir.samples[i].e, ir.samples[i].edot, {}};
        if (nc > 0 && per >= nc) {  // the controller's states follow the plant's
          const auto at =
              ir.states.begin() + static_cast<std::ptrdiff_t>(i * static_cast<std::size_t>(per) +
                                                              static_cast<std::size_t>(per - nc));
          op.z.assign(at, at + nc);
        }
        return op;
      };
    }
  }
  SampledMargin m = sampled_margin(plant, controller, trajectory, options, mo);
  if (ideal != nullptr && !mo.operating_point) {
    std::string why = "about the desired motion: the ideal loop failed (";
    why += ir.failure_message;
    why += ")";
    m.note = m.note.empty() ? why : m.note + "; " + why;
  }
  return m;
}

void run_tracking(ClosedLoopSimulator& sim, const Plant& plant, const Controller& controller,
                  const Trajectory& trajectory, const SimulationOptions& options,
                  double forced_lead_s, const MetricsOptions& metrics, TrackingOutcome& out,
                  double lead_decay, const Plant* ideal) {
  out.metrics.reset();
  out.metrics_error.clear();
  out.forced_lead_s = 0;
  out.saturated_s.reset();
  out.margin = tracking_margin(plant, controller, trajectory, options, ideal,
                               metrics.stability.window_fraction);
  const bool saturates = saturating_plant(plant) != nullptr;
  if (saturates && !(options.record_states && options.record_forces)) {
    SimulationOptions recorded = options;  // the commands and the states saturated_time reads
    recorded.record_states = true;
    recorded.record_forces = true;
    sim.run(plant, controller, trajectory, recorded, out.run);
  } else {
    sim.run(plant, controller, trajectory, options, out.run);
  }
  // The run's error series and saturation flags, once: for saturated_s, the verdict and the
  // metrics.
  ErrorSeries series;
  if (out.run.ok) {
    series = error_series(out.run, plant.machine().task_space());
    std::vector<char> sat;
    if (saturates) {
      sat = saturation_flags(plant, out.run);
      out.saturated_s =
          static_cast<double>(std::count(sat.begin(), sat.end(), 1)) / options.output_rate_hz;
    }
    const bool commands =
        options.record_forces || saturates || options.mode == ControlMode::Sampled;
    out.stability = stability_of(plant, out.run, series, sat, commands, options, metrics.stability);
  } else {
    out.stability = verdict_of_failure(out.run.failure_kind, out.run.failure_t);
  }
  if (!out.run.ok || forced_lead_s <= 0) {
    out.forced.reset();
    return;
  }
  out.forced_lead_s =
      forced_response_lead(controller, trajectory, options.t_end, forced_lead_s, lead_decay);
  SimulationOptions pre = options;
  pre.t_start = options.t_start - out.forced_lead_s;
  pre.initial_position_offset.setZero();
  pre.initial_velocity_offset.setZero();
  pre.record_forces = false;
  if (!out.forced) out.forced.emplace();
  if (controller.state_size() > 0 && controller.hold_states_in_forced_lead()) {
    const StatesHeldBefore held(controller, options.t_start);
    sim.run(plant, held, trajectory, pre, *out.forced);
  } else {
    sim.run(plant, controller, trajectory, pre, *out.forced);
  }
  if (!out.forced->ok) return;
  try {
    out.metrics =
        table2_metrics(series, error_series(*out.forced, plant.machine().task_space()), metrics);
  } catch (const Error& e) {
    out.metrics_error = e.what();
  }
}

TrackingOutcome run_tracking(ClosedLoopSimulator& sim, const Plant& plant,
                             const Controller& controller, const Trajectory& trajectory,
                             const SimulationOptions& options, double forced_lead_s,
                             const MetricsOptions& metrics, double lead_decay, const Plant* ideal) {
  TrackingOutcome out;
  run_tracking(sim, plant, controller, trajectory, options, forced_lead_s, metrics, out, lead_decay,
               ideal);
  return out;
}

}  // namespace pkmlab
