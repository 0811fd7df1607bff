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

std::string TrackingOutcome::failure_kind() const {
  if (!run.ok) return run.failure_kind;
  if (forced && !forced->ok) return "forced_response_" + forced->failure_kind;
  if (!metrics) return "metrics";
  return "";
}

std::string TrackingOutcome::failure_message() const {
  if (!run.ok) return run.failure_message;
  if (forced && !forced->ok) return "forced response: " + forced->failure_message;
  if (!metrics) return "no metrics computed";
  return "";
}

TrackingOutcome run_tracking(ClosedLoopSimulator& sim, const Plant& plant, Controller& controller,
                             const Trajectory& trajectory, const SimulationOptions& options,
                             double forced_lead_s, const MetricsOptions& metrics) {
  TrackingOutcome out;
  out.run = sim.run(plant, controller, trajectory, options);
  if (!out.run.ok || forced_lead_s <= 0) return out;
  SimulationOptions pre = options;
  pre.t_start = options.t_start - forced_lead_s;
  pre.initial_position_offset.setZero();
  pre.initial_velocity_offset.setZero();
  out.forced = sim.run(plant, controller, trajectory, pre);
  if (!out.forced->ok) return out;
  out.metrics = table2_metrics(error_series(out.run), error_series(*out.forced), metrics);
  return out;
}

}  // namespace pkmlab
