#include "solvers/tracking.hpp"

#include "core/errors.hpp"

namespace pkmlab {

ErrorSeries error_series(const SimulationResult& r) {
  ErrorSeries s;
  s.t.reserve(r.samples.size());
  s.e.reserve(r.samples.size());
  s.edot.reserve(r.samples.size());
  for (const Sample& x : r.samples) {
    s.t.push_back(x.t);
    s.e.push_back(x.e);
    s.edot.push_back(x.edot);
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

void run_tracking(ClosedLoopSimulator& sim, const Plant& plant, const Controller& controller,
                  const Trajectory& trajectory, const SimulationOptions& options,
                  double forced_lead_s, const MetricsOptions& metrics, TrackingOutcome& out) {
  out.metrics.reset();
  out.metrics_error.clear();
  sim.run(plant, controller, trajectory, options, out.run);
  if (!out.run.ok || forced_lead_s <= 0) {
    out.forced.reset();
    return;
  }
  SimulationOptions pre = options;
  pre.t_start = options.t_start - forced_lead_s;
  pre.initial_position_offset.setZero();
  pre.initial_velocity_offset.setZero();
  pre.record_forces = false;
  if (!out.forced) out.forced.emplace();
  sim.run(plant, controller, trajectory, pre, *out.forced);
  if (!out.forced->ok) return;
  try {
    out.metrics = table2_metrics(error_series(out.run), error_series(*out.forced), metrics);
  } catch (const Error& e) {
    out.metrics_error = e.what();
  }
}

TrackingOutcome run_tracking(ClosedLoopSimulator& sim, const Plant& plant,
                             const Controller& controller, const Trajectory& trajectory,
                             const SimulationOptions& options, double forced_lead_s,
                             const MetricsOptions& metrics) {
  TrackingOutcome out;
  run_tracking(sim, plant, controller, trajectory, options, forced_lead_s, metrics, out);
  return out;
}

}  // namespace pkmlab
