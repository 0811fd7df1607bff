// A tracking experiment as Table 2 measures it: the run from the desired state at t = 0, the
// loop's forced response (the same loop started forced_lead_s before t = 0), and the metrics.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/analysis/metrics.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/sampled_margin.hpp"

namespace pkmlab {

struct TrackingOutcome {
  SimulationResult run;
  std::optional<SimulationResult> forced;
  std::optional<Table2Metrics> metrics;  // absent when the run or the forced response failed
  std::string metrics_error;             // why the metrics could not be computed ("" if none)
  double forced_lead_s = 0;              // the lead the forced response started with (s)
  // With an actuator force limit in the plant (effects::EffectsPlant): the time the run spent
  // saturated (s), the output samples at which some actuator's rate-limited command exceeds the
  // limit, times the output period (saturated_time). Absent without a force limit, and for a
  // run that failed (as its other metrics).
  std::optional<double> saturated_s;
  // The run's stability verdict (analysis/stability.hpp): stable, limit cycle, diverged (the run
  // left the machine) or undetermined; computed for every run, failed or not.
  StabilityVerdict stability;
  // The sampled-data loop's margin, computed before the run (solvers/sampled_margin.hpp): about
  // the operating point of the ideal loop (run_tracking's `ideal` plant) when one is given, else
  // about the desired motion. Not computed for continuous control.
  SampledMargin margin;
  bool stable() const { return stability.verdict == Verdict::Stable; }
  bool ok() const { return run.ok && forced && forced->ok && metrics.has_value(); }
  // The one failure vocabulary: where the first failure happened ("run", "forced_response",
  // "metrics"; "" when ok) and its reason (the simulation's failure kind: cvode, unreachable,
  // singular, fk_not_converged, error; "metrics").
  std::string failed_in() const;
  std::string reason() const;
  // "<reason>" for the run, "forced_response_<reason>" for the forced response ("" when ok).
  std::string failure_kind() const;
  std::string failure_message() const;
  double failure_t() const;  // s, 0 when ok or when the metrics failed
};

// The run's errors as a series, its components split as the machine's task space's.
ErrorSeries error_series(const SimulationResult& r, const TaskSpace& space);

// The lead of the forced response: forced_lead_s, or, with lead_decay > 0, the time its own
// start-up transient takes to decay by the factor lead_decay at the loop's slowest decay rate
// sigma (Controller::slowest_decay_rate), (ln(1/lead_decay) + 2 ln ln(1/lead_decay)) / sigma
// (the second term covers a double pole's t e^{-sigma t}), at most forced_lead_s.
double forced_response_lead(const Controller& controller, const Trajectory& trajectory,
                            double t_end, double forced_lead_s, double lead_decay);

// Whether the plant limits its actuators' force (an effects::EffectsPlant with a force limit).
bool plant_saturates(const Plant& plant);
// The time `run` spent with an actuator saturated on `plant` (TrackingOutcome::saturated_s): the
// number of output samples (both ends of the grid included) whose rate-limited command exceeds
// the limit, over the output rate; nothing when the plant has no force limit. The run must hold
// its commands and internal states (SimulationOptions::record_forces, record_states).
std::optional<double> saturated_time(const Plant& plant, const SimulationResult& run,
                                     double output_rate_hz);

// Per output sample of `run` on `plant`: whether some actuator's rate-limited command exceeds
// the limit (empty when the plant has no force limit). The run must hold its commands and
// internal states, as for saturated_time.
std::vector<char> saturation_flags(const Plant& plant, const SimulationResult& run);

// The verdict of `run` (analysis/stability.hpp) on `plant` under `options`: the plant's scheduled
// events (payload step, force pulse) excluded from the window, one encoder count (or the joint
// noise's sigma, the larger) mapped to the task space at the run's first desired point. A
// failed run gets verdict_of_failure.
StabilityVerdict run_stability(const Plant& plant, const SimulationResult& run,
                               const SimulationOptions& options, const VerdictOptions& verdict);

// The run, then (when forced_lead_s > 0 and the run succeeded) the forced response, then the
// metrics. The forced response records no forces (only its errors enter the metrics). Writes
// into `out`, reusing its sample buffers (no allocation when runs repeat). Never throws for a
// failure of the loops or of the metrics: they are recorded in `out`. With lead_decay > 0 the
// lead is adaptive (forced_response_lead). A controller with states that asks for it
// (Controller::hold_states_in_forced_lead: an adaptive law) keeps them at initial_state()
// throughout the lead and lets them evolve from options.t_start on, as in the run.
// Sampled-data control: before the run, the loop's margin (sampled_margin) at
// kMarginPoints points, linearised about the operating point of the same controller on `ideal`
// (the machine's ideal plant: continuous control, exact sensing, no effects), whose tracking
// error puts a robust term in the regime it works in; nullptr: about the desired motion.
inline constexpr int kMarginPoints = 20;
void run_tracking(ClosedLoopSimulator& sim, const Plant& plant, const Controller& controller,
                  const Trajectory& trajectory, const SimulationOptions& options,
                  double forced_lead_s, const MetricsOptions& metrics, TrackingOutcome& out,
                  double lead_decay = 0.0, const Plant* ideal = nullptr);
TrackingOutcome run_tracking(ClosedLoopSimulator& sim, const Plant& plant,
                             const Controller& controller, const Trajectory& trajectory,
                             const SimulationOptions& options, double forced_lead_s,
                             const MetricsOptions& metrics = {}, double lead_decay = 0.0,
                             const Plant* ideal = nullptr);

// The margin of run_tracking: sampled_margin at kMarginPoints points about the ideal loop's
// operating point (ideal: nullptr, about the desired motion).
// The points lie in the part of the run the verdict judges: t >= (1 - window_fraction) t_end.
SampledMargin tracking_margin(const Plant& plant, const Controller& controller,
                              const Trajectory& trajectory, const SimulationOptions& options,
                              const Plant* ideal, double window_fraction);

}  // namespace pkmlab
