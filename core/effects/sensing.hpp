// Sampled-data sensing (docs/MODEL.md section 7.5): encoder quantisation of the joints, a
// measurement delay of whole control periods, and the joint velocity by backward difference (or
// a first-order filter of it) from the quantised positions instead of the exact q_dot. These
// exist only in sampled-data control (the simulator refuses them in continuous mode): the
// readings are taken once per control period, at the sample instants.
#pragma once

#include <array>
#include <cmath>

#include "core/task_space.hpp"

namespace pkmlab::effects {

inline constexpr int kMaxDelayPeriods = 32;

struct SampledSensing {
  bool on = false;          // the sampled path is used (even with every value below at zero)
  double resolution = 0.0;  // joint units per count (m or rad); 0: exact positions
  int delay_periods = 0;    // whole control periods, 0 .. kMaxDelayPeriods
  enum class Velocity { Exact, Difference, Filter };
  Velocity velocity = Velocity::Exact;
  double filter_hz = 0.0;  // Filter: the first-order low-pass's corner of the difference
  double period_s = 1e-3;  // the control period (the simulator sets it from control_rate_hz)
};

// What the encoders' history holds: ring buffers of the quantised positions and the exact
// velocities of the last kMaxDelayPeriods + 2 sample instants, and the filter's state.
struct SensingHistory {
  static constexpr int kSize = kMaxDelayPeriods + 2;
  std::array<JointVector, kSize> q{}, qdot{};
  int head = 0;  // the newest entry
  bool primed = false;
  JointVector filtered;
  const JointVector& q_ago(int k) const {
    return q[static_cast<std::size_t>((head - k + kSize) % kSize)];
  }
  const JointVector& qdot_ago(int k) const {
    return qdot[static_cast<std::size_t>((head - k + kSize) % kSize)];
  }
};

// q rounded to the nearest count (resolution 0: q itself).
inline JointVector quantise(const JointVector& q, double resolution) {
  if (!(resolution > 0.0)) return q;
  JointVector out(q.size());
  for (int i = 0; i < q.size(); ++i) out(i) = resolution * std::round(q(i) / resolution);
  return out;
}

// One sample instant: the encoders read q (noise already added) with the exact rate q_dot; the
// controller receives the reading of delay_periods instants ago and its velocity. The history
// before the first instant is the straight line through the first reading at its velocity (the
// loop starts on the desired motion), quantised the same way.
inline void sampled_readings(const SampledSensing& o, SensingHistory& h, const JointVector& q,
                             const JointVector& qdot, JointVector& q_out, JointVector& qdot_out) {
  const double dt = o.period_s;
  if (!h.primed) {
    for (int k = 0; k < SensingHistory::kSize; ++k) {
      const std::size_t at =
          static_cast<std::size_t>((SensingHistory::kSize - k) % SensingHistory::kSize);
      h.q[at] = quantise(q - (static_cast<double>(k) * dt) * qdot, o.resolution);
      h.qdot[at] = qdot;
    }
    h.head = 0;
    h.filtered = qdot;
    h.primed = true;
  } else {
    h.head = (h.head + 1) % SensingHistory::kSize;
    h.q[static_cast<std::size_t>(h.head)] = quantise(q, o.resolution);
    h.qdot[static_cast<std::size_t>(h.head)] = qdot;
  }
  const int d = o.delay_periods;
  q_out = h.q_ago(d);
  if (o.velocity == SampledSensing::Velocity::Exact) {
    qdot_out = h.qdot_ago(d);
    return;
  }
  const JointVector difference = (h.q_ago(d) - h.q_ago(d + 1)) / dt;
  if (o.velocity == SampledSensing::Velocity::Difference) {
    qdot_out = difference;
    return;
  }
  const double a = std::exp(-2.0 * 3.14159265358979323846 * o.filter_hz * dt);
  h.filtered = a * h.filtered + (1.0 - a) * difference;
  qdot_out = h.filtered;
}

}  // namespace pkmlab::effects
