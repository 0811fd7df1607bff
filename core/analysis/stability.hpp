// The stability verdict of a closed loop from its sampled run (docs/MODEL.md section 5.11):
// stable, limit cycle (a sustained oscillation after the transient), or diverged (the run left
// the machine). A limit cycle's e_max is an oscillating loop's, not a stable loop's tracking
// error: the studies report the verdict beside the metrics and keep such loops out of the
// statistics of stable ones.
//
// Definitions, on the run sampled at the output rate:
//   window      the last window_fraction of the run, less [t_ev, t_ev_end + event_guard_s] for
//               each scheduled event (a payload step, a force pulse): its longest remaining
//               interval;
//   h(t)        a signal's oscillatory part: the signal less its least-squares cubic over the
//               window and the pad_s before it, through a 6th-order Butterworth high-pass at
//               band_low_hz (run from the pad's start, the pad then discarded); gain (f / f_c)^6
//               below the corner (1.1e-5 at a 3 Hz loop's transient), 0.96 at 1.25 f_c;
//   amplitude   sqrt(2) x RMS of h over the window's last third (the axis with the largest), so
//               a sinusoid of amplitude A reads A; the level is max |cubic| over the window;
//   commands    the actuator commands f (Sample::f), when the run recorded them: their
//               oscillation's amplitude over their level is the ratio;
//   error       e = x_d - x: its oscillation's amplitude is reported (m) and, without recorded
//               commands, judged against max(threshold_counts x count, threshold_floor_m),
//               count = the encoder's resolution in task space (0 for exact positions);
//   saturated   the time within the window with an actuator's command beyond its limit.
// Verdict: limit cycle when the commands' ratio exceeds command_fraction (an oscillation larger
// than quantisation chatter through any of the loops' gains: the realistic machines' stable
// loops stay below 6 %, their limit cycles above 17 %; docs/MODEL.md 5.11), or exceeds
// saturation_fraction while an actuator saturates for saturated_share of the window (an
// oscillation that saturates always is one); without commands, the same on the error's
// amplitude. Stable otherwise: "stable" means no sustained oscillation above band_low_hz (a
// slower limit cycle, e.g. friction's hunting, is not detected). Undetermined when the window holds
// fewer than min_samples or the output rate is below 4 band_low_hz (an oscillation above it would
// alias). frequency_hz: the peak of h's Hann-windowed spectrum over the window (the commands', else
// the error's, on the largest axis; parabolic interpolation between bins), computed only for a
// limit cycle.
//
// Pure computation: Eigen and the standard library, no I/O. Bad input throws pkmlab::Error.
#pragma once

#include <optional>
#include <span>
#include <string>

#include "core/task_space.hpp"
#include "core/types.hpp"

namespace pkmlab {

enum class Verdict { Stable, LimitCycle, Diverged, Undetermined };
// "stable", "limit_cycle", "diverged", "undetermined".
const char* verdict_name(Verdict v);

struct VerdictOptions {
  double window_fraction = 0.5;  // the window: the last half of the run
  double event_guard_s = 0.1;    // excluded after each scheduled event's end
  double pad_s = 0.1;            // the high-pass runs this long before the window (discarded)
  double band_low_hz = 20.0;     // oscillation: e's content above this corner
  double threshold_counts = 5.0;
  double threshold_floor_m = 1e-6;
  double saturation_floor_m = 1e-7;   // a saturating oscillation: above max(count, this)
  double command_fraction = 0.10;     // the commands' oscillation over their level
  double saturation_fraction = 0.05;  // the same while saturated for saturated_share of it
  double saturated_share = 0.05;      // of the window
  int min_samples = 64;
};

struct TimeInterval {
  double t0 = 0, t1 = 0;
};

struct VerdictInput {
  std::span<const double> t;      // the output grid, strictly increasing, equally spaced
  std::span<const TaskVector> e;  // e = x_d (-) x at t
  // Per sample: whether an actuator's command exceeds its limit (empty: no force limit).
  std::span<const char> saturated;
  std::span<const TimeInterval> events;  // scheduled events (payload steps, pulses)
  double count_m = 0.0;                  // one encoder count in task space (0: exact)
  // The actuator commands at t (empty, or all zero over the window: not recorded).
  std::span<const JointVector> f = {};
  bool angles = false;  // e in rad (a machine's rotations): the reason in mrad and urad
};

struct StabilityVerdict {
  Verdict verdict = Verdict::Undetermined;
  double window_start_s = 0, window_end_s = 0;
  double amplitude_m = 0;        // of h over the window's last third (the largest axis)
  double amplitude_first_m = 0;  // the same over its first third (growth = last / first)
  int axis = 0;                  // the axis of amplitude_m
  double frequency_hz = 0;       // a limit cycle's (0 otherwise)
  double threshold_m = 0;
  double command_amplitude = 0;  // of the commands' oscillation (N or N m; 0 without commands)
  double command_level = 0;      // the commands' level over the window
  double command_ratio = 0;      // amplitude / level
  double saturated_s = 0;        // within the window
  std::string reason;            // one sentence: why this verdict
  // A machine with orientation: the fields above judge the translations (m); the rotations are
  // judged apart (rad, the same thresholds' numbers in rad), never pooled with them, and the
  // verdict above is the worse of the two.
  struct Rotation {
    Verdict verdict = Verdict::Undetermined;
    double amplitude_rad = 0, amplitude_first_rad = 0, threshold_rad = 0;
    std::string reason;
  };
  std::optional<Rotation> rotation;
};

// The verdict of a machine with orientation from its translations' and its rotations' verdicts
// (classify_stability on each group of e): limit cycle or diverged if either is, undetermined if
// either is and neither is worse, stable otherwise.
StabilityVerdict combine_groups(StabilityVerdict translations, const StabilityVerdict& rotations);

// Throws pkmlab::Error for sizes that differ, a grid that is not increasing, or bad options.
StabilityVerdict classify_stability(const VerdictInput& in, const VerdictOptions& o = {});

// The verdict of a run that failed with this failure kind (SimulationResult::failure_kind):
// Diverged when the state left the machine (unreachable, joint_limit, singular,
// fk_not_converged), Undetermined otherwise (a numerical failure says nothing of stability).
StabilityVerdict verdict_of_failure(const std::string& failure_kind, double failure_t);

}  // namespace pkmlab
