// The stability verdict (core/analysis/stability.hpp) on signals whose answer is known by
// construction: a smooth tracking error with a loop's slow transient (stable), the same with a
// sustained sinusoid of known frequency and amplitude (a limit cycle: both recovered), encoder-
// level chatter (stable), a decaying ring (stable), an oscillation only inside an excluded event
// (stable), saturation with an oscillation of one count (a limit cycle), and the failure kinds.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "core/analysis/stability.hpp"
#include "core/counter_rng.hpp"
#include "core/errors.hpp"

namespace pkmlab {
namespace {

struct Samples {
  std::vector<double> t;
  std::vector<TaskVector> e;
  std::vector<char> sat;
};

// 2 s at 1 kHz: a helix-like tracking error of 2 mm at 0.5 Hz and a 3 Hz loop's decaying
// transient of 5 mm, plus `extra(t)` on axis 1.
Samples make(const std::function<double(double)>& extra, double rate = 1000.0) {
  Samples s;
  const int n = static_cast<int>(2.0 * rate) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = k / rate;
    s.t.push_back(t);
    const double smooth = 2e-3 * std::sin(2 * kPi * 0.5 * t) +
                          5e-3 * std::exp(-2 * kPi * 3.0 * t) * std::cos(2 * kPi * 3.0 * t);
    s.e.push_back(Vec3(smooth, 0.5 * smooth + extra(t), -smooth));
  }
  s.sat.assign(s.t.size(), 0);
  return s;
}

StabilityVerdict classify(const Samples& s, double count_m = 1e-6,
                          std::vector<TimeInterval> events = {}, bool with_sat = false) {
  return classify_stability(
      VerdictInput{s.t, s.e, with_sat ? std::span<const char>(s.sat) : std::span<const char>(),
                   events, count_m});
}

TEST(StabilityVerdict, SmoothTrackingErrorIsStable) {
  const StabilityVerdict v = classify(make([](double) { return 0.0; }));
  EXPECT_EQ(v.verdict, Verdict::Stable) << v.reason;
  // The 6th-order high-pass at 20 Hz leaves a 0.5 Hz and a 3 Hz signal of millimetres at well
  // below a micrometre (the filter's gain (f / f_c)^4 and the cubic's detrending).
  EXPECT_LT(v.amplitude_m, 1e-7) << v.reason;
  EXPECT_DOUBLE_EQ(v.window_start_s, 1.0);
  EXPECT_DOUBLE_EQ(v.window_end_s, 2.0);
}

TEST(StabilityVerdict, SustainedSinusoidIsALimitCycleAtItsFrequencyAndAmplitude) {
  for (const double f : {35.0, 81.0, 95.0, 240.0}) {
    const double A = 50e-6;
    const StabilityVerdict v =
        classify(make([&](double t) { return A * std::sin(2 * kPi * f * t); }));
    ASSERT_EQ(v.verdict, Verdict::LimitCycle) << f << " Hz: " << v.reason;
    EXPECT_NEAR(v.frequency_hz, f, 0.5) << v.reason;  // a 1 Hz bin, interpolated
    EXPECT_NEAR(v.amplitude_m, A, 0.02 * A) << v.reason;
    EXPECT_EQ(v.axis, 1);
  }
}

TEST(StabilityVerdict, EncoderLevelChatterIsStable) {
  // Chatter of +-1 count (1 um), random sign each millisecond: below 5 counts.
  rng::CounterRng r(7);
  std::vector<double> chatter(2001);
  for (double& c : chatter) c = (r.uniform() < 0.5 ? -1.0 : 1.0) * 1e-6;
  const StabilityVerdict v = classify(
      make([&](double t) { return chatter[static_cast<std::size_t>(std::lround(t * 1e3))]; }));
  EXPECT_EQ(v.verdict, Verdict::Stable) << v.reason;
  EXPECT_GT(v.amplitude_m, 0.5e-6) << "the chatter is seen, and judged below the threshold";
  // The same chatter with exact positions (no encoder): the threshold is the 1 um floor, and
  // 20 times the chatter is a limit cycle.
  const StabilityVerdict big =
      classify(make([&](double t) {
                 return 20.0 * chatter[static_cast<std::size_t>(std::lround(t * 1e3))];
               }),
               0.0);
  EXPECT_EQ(big.verdict, Verdict::LimitCycle) << big.reason;
}

TEST(StabilityVerdict, DecayingRingIsStable) {
  // A 95 Hz ring of 0.1 mm from t = 1 s decaying at zeta 0.05 (time constant 34 ms): gone by the
  // window's last third.
  const StabilityVerdict v = classify(make([](double t) {
    return t < 1.0 ? 0.0
                   : 1e-4 * std::exp(-0.05 * 2 * kPi * 95 * (t - 1.0)) *
                         std::sin(2 * kPi * 95 * (t - 1.0));
  }));
  EXPECT_EQ(v.verdict, Verdict::Stable) << v.reason;
  EXPECT_GT(v.amplitude_first_m, v.amplitude_m);
}

TEST(StabilityVerdict, ScheduledEventsAreOutsideTheWindow) {
  // A 95 Hz burst of 0.1 mm during [1.5, 1.55] s only: with the event declared, the window is
  // [1.0, 1.5) and the burst is not seen; undeclared, the window's last third [1.67, 2] does not
  // see it either, but its first third would.
  const auto burst = [](double t) {
    return t >= 1.5 && t < 1.55 ? 1e-4 * std::sin(2 * kPi * 95 * t) : 0.0;
  };
  const StabilityVerdict v = classify(make(burst), 1e-6, {{1.5, 1.55}});
  EXPECT_EQ(v.verdict, Verdict::Stable) << v.reason;
  EXPECT_DOUBLE_EQ(v.window_start_s, 1.0);
  EXPECT_LT(v.window_end_s, 1.5);
  // A sustained oscillation after the event (from 1.5 s on) is in the later interval's window
  // when that one is the longer: events at 1.0 and 1.2 leave [1.3, 2].
  const StabilityVerdict w =
      classify(make([](double t) { return t > 1.5 ? 1e-4 * std::sin(2 * kPi * 95 * t) : 0.0; }),
               1e-6, {{1.0, 1.0}, {1.2, 1.2}});
  EXPECT_DOUBLE_EQ(w.window_start_s, 1.3);
  EXPECT_EQ(w.verdict, Verdict::LimitCycle) << w.reason;
}

TEST(StabilityVerdict, SaturatedOscillationIsALimitCycleEvenBelowTheThreshold) {
  // 3 um at 90 Hz (below 5 counts of 1 um) while the actuator saturates: an oscillation that
  // saturates always is one. Without saturation it is stable.
  Samples s = make([](double t) { return 3e-6 * std::sin(2 * kPi * 90 * t); });
  EXPECT_EQ(classify(s, 1e-6, {}, true).verdict, Verdict::Stable);
  for (std::size_t i = 0; i < s.t.size(); i += 11) s.sat[i] = 1;
  const StabilityVerdict v = classify(s, 1e-6, {}, true);
  EXPECT_EQ(v.verdict, Verdict::LimitCycle) << v.reason;
  EXPECT_GT(v.saturated_s, 0.0);
  // A saturated loop that does not oscillate (a feedforward beyond the limit) is not one.
  Samples q = make([](double) { return 0.0; });
  q.sat.assign(q.t.size(), 1);
  EXPECT_EQ(classify(q, 1e-6, {}, true).verdict, Verdict::Stable);
}

TEST(StabilityVerdict, RecordedCommandsDecideByTheirOscillationOverTheirLevel) {
  // Commands of 40 N level (a smooth 0.5 Hz signal) with a 90 Hz oscillation of 15 % (6 N) and
  // of 5 % (2 N): above and below the 10 % limit, whatever the error shows (here nothing).
  Samples s = make([](double) { return 0.0; });
  for (const double frac : {0.15, 0.05}) {
    std::vector<JointVector> f;
    for (const double t : s.t) {
      const double smooth = 40.0 * std::cos(2 * kPi * 0.5 * t);
      f.push_back(Vec3(smooth + frac * 40.0 * std::sin(2 * kPi * 90.0 * t), 0.8 * smooth, 30.0));
    }
    VerdictInput in{s.t, s.e, {}, {}, 1e-6, f};
    const StabilityVerdict v = classify_stability(in);
    EXPECT_EQ(v.verdict, frac > 0.10 ? Verdict::LimitCycle : Verdict::Stable) << v.reason;
    // The level is the smooth part's largest value over the window [1, 2] s (40 N at t = 2 s).
    EXPECT_NEAR(v.command_level, 40.0, 0.5);
    EXPECT_NEAR(v.command_amplitude, frac * 40.0, 0.03 * frac * 40.0) << v.reason;
    if (frac > 0.10) {
      EXPECT_NEAR(v.frequency_hz, 90.0, 0.5) << v.reason;
    }
  }
}

TEST(StabilityVerdict, SaturationDecidesOnlyWhenSustained) {
  // 7 % of command oscillation: below the 10 % limit; a limit cycle when an actuator saturates
  // for 10 % of the window, not for one sample.
  Samples s = make([](double) { return 0.0; });
  std::vector<JointVector> f;
  for (const double t : s.t)
    f.push_back(Vec3(40.0 + 2.8 * std::sin(2 * kPi * 90.0 * t), 40.0, 40.0));
  s.sat.assign(s.t.size(), 0);
  s.sat[1500] = 1;
  VerdictInput once{s.t, s.e, s.sat, {}, 1e-6, f};
  EXPECT_EQ(classify_stability(once).verdict, Verdict::Stable) << classify_stability(once).reason;
  for (std::size_t i = 1000; i < s.t.size(); i += 9) s.sat[i] = 1;
  VerdictInput sustained{s.t, s.e, s.sat, {}, 1e-6, f};
  EXPECT_EQ(classify_stability(sustained).verdict, Verdict::LimitCycle);
}

TEST(StabilityVerdict, TooFewSamplesOrTooLowARateIsUndetermined) {
  EXPECT_EQ(classify(make([](double) { return 0.0; }, 50.0)).verdict, Verdict::Undetermined);
  Samples s = make([](double) { return 0.0; });
  s.t.resize(80);
  s.e.resize(80);
  EXPECT_EQ(classify(s).verdict, Verdict::Undetermined);
}

TEST(StabilityVerdict, FailuresAndBadInput) {
  EXPECT_EQ(verdict_of_failure("unreachable", 0.5).verdict, Verdict::Diverged);
  EXPECT_EQ(verdict_of_failure("joint_limit", 0.5).verdict, Verdict::Diverged);
  EXPECT_EQ(verdict_of_failure("cvode", 0.5).verdict, Verdict::Undetermined);
  Samples s = make([](double) { return 0.0; });
  s.e.pop_back();
  EXPECT_THROW(classify(s), Error);
  EXPECT_STREQ(verdict_name(Verdict::LimitCycle), "limit_cycle");
}

}  // namespace
}  // namespace pkmlab
