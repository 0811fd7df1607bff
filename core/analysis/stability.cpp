#include "core/analysis/stability.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "core/errors.hpp"

namespace pkmlab {

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::Stable:
      return "stable";
    case Verdict::LimitCycle:
      return "limit_cycle";
    case Verdict::Diverged:
      return "diverged";
    case Verdict::Undetermined:
      return "undetermined";
  }
  return "undetermined";
}

namespace {

std::string fmt_len(double m, bool angles) {
  char buf[64];
  if (std::abs(m) >= 1e-3)
    std::snprintf(buf, sizeof buf, angles ? "%.4g mrad" : "%.4g mm", 1e3 * m);
  else
    std::snprintf(buf, sizeof buf, angles ? "%.4g urad" : "%.4g um", 1e6 * m);
  return buf;
}

// One high-pass biquad (bilinear transform, the corner prewarped) in direct form II transposed.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  double s1 = 0, s2 = 0;
  Biquad(double fc, double fs, double q) {
    const double w0 = 2.0 * kPi * fc / fs;
    const double c = std::cos(w0), alpha = std::sin(w0) / (2.0 * q), a0 = 1.0 + alpha;
    b0 = (1.0 + c) / 2.0 / a0;
    b1 = -(1.0 + c) / a0;
    b2 = b0;
    a1 = -2.0 * c / a0;
    a2 = (1.0 - alpha) / a0;
  }
  // The state of a steady input x0 (a high-pass's output is then 0): no start-up transient.
  void prime(double x0) {
    s1 = -b0 * x0;
    s2 = b2 * x0;
  }
  double step(double x) {
    const double y = b0 * x + s1;
    s1 = b1 * x - a1 * y + s2;
    s2 = b2 * x - a2 * y;
    return y;
  }
};

// The longest part of [a, b] outside the excluded intervals (the later one of equal length).
TimeInterval longest_free(double a, double b, std::vector<TimeInterval> ex) {
  std::sort(ex.begin(), ex.end(),
            [](const TimeInterval& x, const TimeInterval& y) { return x.t0 < y.t0; });
  TimeInterval best{a, a};
  double from = a;
  const auto consider = [&](double lo, double hi) {
    if (hi - lo >= best.t1 - best.t0) best = {lo, hi};
  };
  for (const TimeInterval& x : ex) {
    if (x.t1 <= from || x.t0 >= b) continue;
    if (x.t0 > from) consider(from, x.t0);
    from = std::max(from, x.t1);
  }
  if (from < b) consider(from, b);
  return best;
}

// The Hann-windowed spectrum's peak at or above f_low (Hz), by parabolic interpolation of the
// log-magnitude between bins.
double peak_frequency(const std::vector<double>& h, double fs, double f_low) {
  const std::size_t n = h.size();
  const std::size_t k_lo = static_cast<std::size_t>(std::ceil(f_low * static_cast<double>(n) / fs));
  const std::size_t k_hi = n / 2;
  if (k_lo + 1 >= k_hi) return 0.0;
  std::vector<double> mag(k_hi + 1, 0.0);
  for (std::size_t k = k_lo > 0 ? k_lo - 1 : 0; k <= k_hi; ++k) {
    std::complex<double> s = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w =
          0.5 - 0.5 * std::cos(2.0 * kPi * static_cast<double>(i) / static_cast<double>(n - 1));
      const double ph = -2.0 * kPi * static_cast<double>(k * i % n) / static_cast<double>(n);
      s += w * h[i] * std::complex<double>(std::cos(ph), std::sin(ph));
    }
    mag[k] = std::abs(s);
  }
  std::size_t best = k_lo;
  for (std::size_t k = k_lo; k <= k_hi; ++k)
    if (mag[k] > mag[best]) best = k;
  double delta = 0.0;
  if (best > 0 && best < k_hi && mag[best - 1] > 0 && mag[best] > 0 && mag[best + 1] > 0) {
    const double a = std::log(mag[best - 1]), b = std::log(mag[best]), c = std::log(mag[best + 1]);
    const double den = a - 2.0 * b + c;
    if (den < 0.0) delta = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
  }
  return (static_cast<double>(best) + delta) * fs / static_cast<double>(n);
}

// The oscillatory part of a 3-axis signal over the window [i0, i_end): the signal less its
// least-squares cubic over [p0, i_end) (normalised time), through the 6th-order Butterworth
// high-pass (three biquads) run from p0; per axis sqrt(2) RMS over the window's first and last
// thirds; the level is max |cubic| over the window (the signal's smooth size).
struct Oscillation {
  std::vector<std::vector<double>> h;  // per axis, over the window
  double first = 0, last = 0, level = 0;
  int axis = 0;  // of the largest `last`
};

Oscillation oscillation(std::span<const double> t, std::span<const TaskVector> x, std::size_t p0,
                        std::size_t i0, std::size_t i_end, double fs, double fc) {
  const std::size_t m = i_end - p0;
  const auto axes = x[p0].size();
  Eigen::MatrixXd A(static_cast<Eigen::Index>(m), 4);
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(m), axes);
  const double tc = 0.5 * (t[p0] + t[i_end - 1]);
  const double th = std::max(0.5 * (t[i_end - 1] - t[p0]), 1.0 / fs);
  for (std::size_t i = 0; i < m; ++i) {
    const double s = (t[p0 + i] - tc) / th;
    const auto r = static_cast<Eigen::Index>(i);
    A(r, 0) = 1.0;
    A(r, 1) = s;
    A(r, 2) = s * s;
    A(r, 3) = s * s * s;
    Y.row(r) = x[p0 + i].transpose();
  }
  const Eigen::MatrixXd fit = A * A.colPivHouseholderQr().solve(Y);
  const Eigen::MatrixXd R = Y - fit;
  const std::size_t nw = i_end - i0, third = std::max<std::size_t>(nw / 3, 1);
  Oscillation out;
  out.h.resize(static_cast<std::size_t>(axes));
  std::vector<double> first(static_cast<std::size_t>(axes)), last(first);
  for (Eigen::Index a = 0; a < axes; ++a) {
    Biquad s1(fc, fs, 0.51763809020504152), s2(fc, fs, 0.70710678118654752),
        s3(fc, fs, 1.9318516525781366);
    std::vector<double>& h = out.h[static_cast<std::size_t>(a)];
    h.reserve(nw);
    s1.prime(R(0, a));  // the first section sees the residual; the others a zero steady state
    for (std::size_t i = 0; i < m; ++i) {
      const double y = s3.step(s2.step(s1.step(R(static_cast<Eigen::Index>(i), a))));
      if (p0 + i >= i0) {
        h.push_back(y);
        out.level = std::max(out.level, std::abs(fit(static_cast<Eigen::Index>(i), a)));
      }
    }
    for (std::size_t i = 0; i < third; ++i) {
      first[static_cast<std::size_t>(a)] += h[i] * h[i];
      last[static_cast<std::size_t>(a)] += h[nw - 1 - i] * h[nw - 1 - i];
    }
    first[static_cast<std::size_t>(a)] =
        std::sqrt(2.0 * first[static_cast<std::size_t>(a)] / static_cast<double>(third));
    last[static_cast<std::size_t>(a)] =
        std::sqrt(2.0 * last[static_cast<std::size_t>(a)] / static_cast<double>(third));
  }
  out.axis = static_cast<int>(std::max_element(last.begin(), last.end()) - last.begin());
  out.last = last[static_cast<std::size_t>(out.axis)];
  out.first = first[static_cast<std::size_t>(out.axis)];
  return out;
}

}  // namespace

StabilityVerdict verdict_of_failure(const std::string& failure_kind, double failure_t) {
  StabilityVerdict v;
  const bool left = failure_kind == "unreachable" || failure_kind == "joint_limit" ||
                    failure_kind == "singular" || failure_kind == "fk_not_converged";
  v.verdict = left ? Verdict::Diverged : Verdict::Undetermined;
  char buf[160];
  std::snprintf(buf, sizeof buf,
                left ? "the state left the machine at t = %.4g s (%s)"
                     : "the run failed at t = %.4g s (%s), which says nothing of stability",
                failure_t, failure_kind.c_str());
  v.reason = buf;
  return v;
}

StabilityVerdict classify_stability(const VerdictInput& in, const VerdictOptions& o) {
  const std::size_t n = in.t.size();
  if (in.e.size() != n) throw Error("stability verdict: e and t differ in size");
  if (!in.saturated.empty() && in.saturated.size() != n)
    throw Error("stability verdict: the saturation flags and t differ in size");
  if (!(o.window_fraction > 0.0 && o.window_fraction <= 1.0) || !(o.band_low_hz > 0.0) ||
      !(o.threshold_counts >= 0.0) || !(o.threshold_floor_m > 0.0) || !(o.event_guard_s >= 0.0) ||
      !(o.pad_s >= 0.0) || o.min_samples < 8)
    throw Error("stability verdict: bad options");
  if (!(in.count_m >= 0.0) || !std::isfinite(in.count_m))
    throw Error("stability verdict: the encoder count must be finite and >= 0");
  StabilityVerdict v;
  v.threshold_m = std::max(o.threshold_counts * in.count_m, o.threshold_floor_m);
  if (n < 2) {
    v.reason = "fewer than two samples";
    return v;
  }
  for (std::size_t i = 1; i < n; ++i)
    if (!(in.t[i] > in.t[i - 1])) throw Error("stability verdict: the grid is not increasing");
  const double dt = (in.t[n - 1] - in.t[0]) / static_cast<double>(n - 1), fs = 1.0 / dt;
  if (fs < 4.0 * o.band_low_hz) {
    v.reason = "the output rate is below 4 x the oscillation band's corner";
    return v;
  }
  std::vector<TimeInterval> ex;
  for (const TimeInterval& e : in.events) ex.push_back({e.t0, e.t1 + o.event_guard_s});
  const double t_a = in.t[n - 1] - o.window_fraction * (in.t[n - 1] - in.t[0]);
  const TimeInterval w = longest_free(t_a, in.t[n - 1], ex);
  const auto index_at = [&](double t, bool up) {
    const auto it = up ? std::lower_bound(in.t.begin(), in.t.end(), t - 1e-9 * dt)
                       : std::upper_bound(in.t.begin(), in.t.end(), t + 1e-9 * dt);
    return static_cast<std::size_t>(it - in.t.begin());
  };
  // [i0, i_end): an interval that ends at an event stops before the event's first sample.
  const std::size_t i0 = index_at(w.t0, true),
                    i_end = w.t1 < in.t[n - 1] ? index_at(w.t1, true) : n;
  if (i_end <= i0 || i_end - i0 < static_cast<std::size_t>(o.min_samples)) {
    v.reason = "the window free of scheduled events holds too few samples";
    return v;
  }
  v.window_start_s = in.t[i0];
  v.window_end_s = in.t[i_end - 1];
  // The pad starts no earlier than the end of the last event before the window.
  double pad_from = in.t[i0] - o.pad_s;
  for (const TimeInterval& e : in.events)
    if (e.t1 <= in.t[i0]) pad_from = std::max(pad_from, e.t1);
  const std::size_t p0 = index_at(pad_from, true);
  const Oscillation err = oscillation(in.t, in.e, p0, i0, i_end, fs, o.band_low_hz);
  v.axis = err.axis;
  v.amplitude_m = err.last;
  v.amplitude_first_m = err.first;
  long sat = 0;
  if (!in.saturated.empty())
    for (std::size_t i = i0; i < i_end; ++i) sat += in.saturated[i] != 0 ? 1 : 0;
  v.saturated_s = static_cast<double>(sat) * dt;
  // The commands, where the run recorded them (not all zero).
  bool commands = in.f.size() == n;
  if (commands) {
    double any = 0.0;
    for (std::size_t i = p0; i < i_end; ++i) any = std::max(any, in.f[i].cwiseAbs().maxCoeff());
    commands = any > 0.0;
  }
  Oscillation cmd;
  if (commands) {
    cmd = oscillation(in.t, in.f, p0, i0, i_end, fs, o.band_low_hz);
    v.command_amplitude = cmd.last;
    v.command_level = cmd.level;
    v.command_ratio = cmd.level > 0.0 ? cmd.last / cmd.level : 0.0;
  }
  const bool saturating =
      static_cast<double>(sat) >= o.saturated_share * static_cast<double>(i_end - i0);
  const bool oscillating =
      commands ? v.command_ratio > o.command_fraction ||
                     (saturating && v.command_ratio > o.saturation_fraction)
               : v.amplitude_m > v.threshold_m ||
                     (saturating && v.amplitude_m > std::max(in.count_m, o.saturation_floor_m));
  char buf[320];
  if (oscillating) {
    v.verdict = Verdict::LimitCycle;
    std::vector<double> hw(commands ? cmd.h[static_cast<std::size_t>(cmd.axis)]
                                    : err.h[static_cast<std::size_t>(err.axis)]);
    if (hw.size() > 4096) hw.erase(hw.begin(), hw.end() - 4096);
    v.frequency_hz = peak_frequency(hw, fs, o.band_low_hz);
    if (commands)
      std::snprintf(buf, sizeof buf,
                    "a sustained oscillation at %.1f Hz over [%.3f, %.3f] s: the commands' part "
                    "above %g Hz is %.3g %% of their level (limit %g %%), the error's %s; "
                    "saturated %.3f s of it",
                    v.frequency_hz, v.window_start_s, v.window_end_s, o.band_low_hz,
                    100.0 * v.command_ratio, 100.0 * o.command_fraction,
                    fmt_len(v.amplitude_m, in.angles).c_str(), v.saturated_s);
    else
      std::snprintf(buf, sizeof buf,
                    "a sustained oscillation of %s at %.1f Hz on axis %d over [%.3f, %.3f] s "
                    "(threshold %s; no commands recorded), saturated %.3f s of it",
                    fmt_len(v.amplitude_m, in.angles).c_str(), v.frequency_hz, v.axis, v.window_start_s,
                    v.window_end_s, fmt_len(v.threshold_m, in.angles).c_str(), v.saturated_s);
  } else {
    v.verdict = Verdict::Stable;
    if (commands)
      std::snprintf(buf, sizeof buf,
                    "over [%.3f, %.3f] s the commands' part above %g Hz is %.3g %% of their "
                    "level (limit %g %%), the error's %s%s",
                    v.window_start_s, v.window_end_s, o.band_low_hz, 100.0 * v.command_ratio,
                    100.0 * o.command_fraction, fmt_len(v.amplitude_m, in.angles).c_str(),
                    sat > 0 ? " (saturated, not oscillating)" : "");
    else
      std::snprintf(buf, sizeof buf,
                    "the error's content above %g Hz is %s over [%.3f, %.3f] s, below the "
                    "threshold %s%s",
                    o.band_low_hz, fmt_len(v.amplitude_m, in.angles).c_str(), v.window_start_s, v.window_end_s,
                    fmt_len(v.threshold_m, in.angles).c_str(), sat > 0 ? " (saturated, not oscillating)" : "");
  }
  v.reason = buf;
  return v;
}

StabilityVerdict combine_groups(StabilityVerdict translations, const StabilityVerdict& rotations) {
  const auto rank = [](Verdict v) {
    return v == Verdict::Stable ? 0 : v == Verdict::Undetermined ? 1 : 2;
  };
  StabilityVerdict::Rotation r;
  r.verdict = rotations.verdict;
  r.amplitude_rad = rotations.amplitude_m;
  r.amplitude_first_rad = rotations.amplitude_first_m;
  r.threshold_rad = rotations.threshold_m;
  r.reason = rotations.reason;
  if (rank(rotations.verdict) > rank(translations.verdict)) {
    translations.verdict = rotations.verdict;
    translations.frequency_hz = rotations.frequency_hz;
    translations.reason = "rotations: " + rotations.reason;
  }
  translations.rotation = std::move(r);
  return translations;
}

}  // namespace pkmlab
