// The stability verdict (docs/MODEL.md section 5.11) on the realistic 3-PRC's closed loops
// (experiments/configs/realistic.toml with one value changed at a time), each checked against an
// indicator computed here independently of the classifier: the peak of the recorded commands'
// plain Hann-windowed DFT above 20 Hz over the same window (linear trend removed, no filter) and
// its frequency. Measured: at most 0.7 N on every stable loop of these cases, at least 8 N on
// every limit cycle; asserted: below 2 N and above 5 N, and the classifier's frequency within two
// of the DFT's 2.5 Hz bins of the peak's. The expected verdicts below were read off these runs
// and checked against that indicator. The cases (PBRC at masses x 0.8 unless said; the drive model
// of MODEL.md 7.3, half the slider on the motor side):
//
//   delay 0                      limit cycle near the mode (about 94 Hz), saturated
//   delay 1 (realistic.toml)     limit cycle (about 81 Hz), saturated
//   delay 2                      limit cycle (about 61 Hz), not saturated
//   delay 0, mode damping 0.2    limit cycle (about 91 Hz), not saturated
//   delay 0, mode at 150 Hz      stable
//   delay 1, mode at 85 Hz       limit cycle (about 74 Hz), saturated
//   Lambda = 60, delay 0         limit cycle (about 100 Hz), not saturated; delay 1 and 2 stable
//   RIDC(2) x1.2 and IDC x0.8    limit cycle (about 81 Hz, saturated); stable
//
// The margin computed before each run (solvers/sampled_margin.hpp, about the ideal loop's operating
// point, as Scenario::track) must predict the verdict: stable below its radius limit, a limit
// cycle above (measured spectral radii 1.005-1.093 on the limit cycles, 0.975-0.995 on the stable
// loops).
//
// Only the runs: the verdict does not use the forced response.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "experiments/config/toml.hpp"
#include "experiments/scenario.hpp"
#include "solvers/tracking.hpp"
#include "tests/support/files.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

struct Case {
  const char* name;
  const char* controller;
  double factor;
  int delay;
  double damping, frequency_hz, lambda;
  Verdict expected;
  double f_lo = 0, f_hi = 0;  // the limit cycle's frequency band (Hz)
  bool saturated = false;     // the limit cycle saturates the 100 N actuator
};

// The largest amplitude (N) of the commands' Hann-windowed DFT at or above 20 Hz over the
// samples with t in [a, b), each axis with its mean and linear trend removed, and its frequency.
struct Peak {
  double amplitude = 0.0, frequency_hz = 0.0, bin_hz = 0.0;
};
Peak command_peak(const SimulationResult& r, double a, double b) {
  Peak best;
  const int axes = r.samples.empty() ? 0 : static_cast<int>(r.samples.front().f.size());
  for (int ax = 0; ax < axes; ++ax) {
    std::vector<double> t, f;
    for (const Sample& s : r.samples)
      if (s.t >= a - 1e-9 && s.t < b - 1e-9) {
        t.push_back(s.t);
        f.push_back(s.f(ax));
      }
    const std::size_t n = f.size();
    const double nd = static_cast<double>(n);
    double mt = 0, mf = 0;
    for (std::size_t i = 0; i < n; ++i) mt += t[i] / nd, mf += f[i] / nd;
    double stt = 0, stf = 0;
    for (std::size_t i = 0; i < n; ++i)
      stt += (t[i] - mt) * (t[i] - mt), stf += (t[i] - mt) * (f[i] - mf);
    double wsum = 0;
    std::vector<double> y(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double w = 0.5 - 0.5 * std::cos(2 * kPi * static_cast<double>(i) / nd);
      y[i] = w * (f[i] - mf - stf / stt * (t[i] - mt));
      wsum += w;
    }
    const double dt = t[1] - t[0];
    for (auto k = static_cast<std::size_t>(std::ceil(20.0 * nd * dt)); k <= n / 2; ++k) {
      double re = 0, im = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double ph = 2 * kPi * static_cast<double>(k * i % n) / nd;
        re += y[i] * std::cos(ph);
        im -= y[i] * std::sin(ph);
      }
      const double amp = 2.0 * std::hypot(re, im) / wsum;
      if (amp > best.amplitude) best = {amp, static_cast<double>(k) / (nd * dt), 1.0 / (nd * dt)};
    }
  }
  return best;
}

// realistic.toml with the case's delay, mode damping and frequency, and PBRC's Lambda: a file
// that extends it and overrides them.
std::string case_config(const Case& c) {
  return "extends = \"" + testing::source_dir() + "/experiments/configs/realistic.toml\"\n" +
         "[effects.sensing]\ndelay_periods = " + std::to_string(c.delay) + "\n" +
         "[effects.structural_mode]\ndamping_ratio = " + std::to_string(c.damping) +
         "\nfrequency_hz = " + std::to_string(c.frequency_hz) + "\n" +
         "[controllers.pbrc]\nLambda = " + std::to_string(c.lambda) + "\n";
}

class RealisticVerdict : public ::testing::TestWithParam<Case> {};

TEST_P(RealisticVerdict, MatchesTheCase) {
  const Case& c = GetParam();
  const TomlTable root = TomlTable::parse(case_config(c), std::string(c.name) + ".toml");
  const SimulationConfig cfg = read_simulation_config(root);
  const Scenario sc(cfg);
  const auto ctrl = sc.controller(root.sub("controllers").sub(c.controller), c.factor);
  ClosedLoopSimulator sim;
  // As Scenario::track (the margin about the ideal loop's operating point), without the forced
  // response.
  const auto ideal = make_ideal_plant(cfg.plant, cfg.machine.machine);
  const TrackingOutcome o = run_tracking(sim, sc.plant(), *ctrl, sc.trajectory(), sc.options(), 0.0,
                                         sc.metrics(), 0.0, ideal.get());
  ASSERT_TRUE(o.run.ok) << o.run.failure_message;
  const StabilityVerdict& v = o.stability;
  EXPECT_EQ(verdict_name(v.verdict), std::string(verdict_name(c.expected))) << v.reason;
  const Peak peak = command_peak(o.run, v.window_start_s, v.window_end_s + 1e-3);
  RecordProperty("command_peak_N", testing::sci(peak.amplitude));
  // The margin computed before the run predicts the verdict.
  const SampledMargin& m = o.margin;
  ASSERT_TRUE(m.computed) << m.note;
  RecordProperty("spectral_radius", testing::sci(m.spectral_radius));
  EXPECT_EQ(m.stable(), c.expected == Verdict::Stable)
      << "spectral radius " << m.spectral_radius << " at " << m.frequency_hz << " Hz";
  if (c.expected == Verdict::LimitCycle) {
    EXPECT_GE(v.frequency_hz, c.f_lo) << v.reason;
    EXPECT_LE(v.frequency_hz, c.f_hi) << v.reason;
    EXPECT_EQ(v.saturated_s > 0.0, c.saturated) << v.reason;
    EXPECT_GT(peak.amplitude, 5.0) << "the independent indicator sees no oscillation; " << v.reason;
    EXPECT_NEAR(v.frequency_hz, peak.frequency_hz, 2.0 * peak.bin_hz) << v.reason;
  } else {
    EXPECT_LT(peak.amplitude, 2.0) << "the independent indicator sees an oscillation; " << v.reason;
    EXPECT_EQ(v.saturated_s, 0.0) << v.reason;
    // Chatter at the encoder's level: the error's oscillation below the 5-count threshold.
    EXPECT_LT(v.amplitude_m, v.threshold_m) << v.reason;
  }
}

constexpr Verdict kLC = Verdict::LimitCycle, kS = Verdict::Stable;
INSTANTIATE_TEST_SUITE_P(
    Cases, RealisticVerdict,
    ::testing::Values(
        Case{"delay0", "pbrc", 0.8, 0, 0.05, 100.0, 200.0, kLC, 88.0, 100.0, true},
        Case{"delay1", "pbrc", 0.8, 1, 0.05, 100.0, 200.0, kLC, 75.0, 87.0, true},
        Case{"delay2", "pbrc", 0.8, 2, 0.05, 100.0, 200.0, kLC, 55.0, 67.0, false},
        Case{"delay0_damping02", "pbrc", 0.8, 0, 0.2, 100.0, 200.0, kLC, 85.0, 97.0, false},
        Case{"delay0_mode150", "pbrc", 0.8, 0, 0.05, 150.0, 200.0, kS},
        Case{"delay1_mode85", "pbrc", 0.8, 1, 0.05, 85.0, 200.0, kLC, 68.0, 80.0, true},
        Case{"lambda60_delay0", "pbrc", 0.8, 0, 0.05, 100.0, 60.0, kLC, 94.0, 106.0, false},
        Case{"lambda60_delay1", "pbrc", 0.8, 1, 0.05, 100.0, 60.0, kS},
        Case{"lambda60_delay2", "pbrc", 0.8, 2, 0.05, 100.0, 60.0, kS},
        Case{"table2_ridc2_x12", "ridc2", 1.2, 1, 0.05, 100.0, 200.0, kLC, 75.0, 87.0, true},
        Case{"table2_idc_x08", "idc", 0.8, 1, 0.05, 100.0, 200.0, kS}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace pkmlab
