// Table 2 metrics on synthetic signals whose answers are known in closed form or computed here
// independently (dense evaluation of the analytic signals).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/analysis/metrics.hpp"
#include "core/errors.hpp"

namespace pkmlab {
namespace {

constexpr double kDt = 1e-3;  // grid step (s)
constexpr double kT = 2.0;    // run length (s), as in the paper
constexpr double kA = 2e-3;   // forced-response amplitude (m)
const std::array<double, 3> kPhase = {0.0, 2.0 * kPi / 3.0, 4.0 * kPi / 3.0};

// An analytic error signal: e_i(t) and its derivative.
struct Signal {
  std::function<double(int, double)> e, edot;
};

// Forced response e_inf,i(t) = A sin(2 pi t + phi_i).
Signal forced_sine(double amp = kA) {
  return {[amp](int i, double t) { return amp * std::sin(2.0 * kPi * t + kPhase[i]); },
          [amp](int i, double t) { return 2.0 * kPi * amp * std::cos(2.0 * kPi * t + kPhase[i]); }};
}

// run = e_inf + B_i exp(-t / tau), component-wise.
Signal with_transient(const Signal& f, Vec3 b, double tau) {
  return {[f, b, tau](int i, double t) { return f.e(i, t) + b[i] * std::exp(-t / tau); },
          [f, b, tau](int i, double t) { return f.edot(i, t) - b[i] / tau * std::exp(-t / tau); }};
}

std::vector<double> grid(double t0, double t1, double dt) {
  const auto n = static_cast<std::size_t>(std::llround((t1 - t0) / dt)) + 1;
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = t0 + static_cast<double>(k) * dt;
  return t;
}

ErrorSeries sample(const Signal& s, const std::vector<double>& t) {
  ErrorSeries out;
  out.t = t;
  for (const double tk : t) {
    out.e.push_back(Vec3(s.e(0, tk), s.e(1, tk), s.e(2, tk)));
    out.edot.push_back(Vec3(s.edot(0, tk), s.edot(1, tk), s.edot(2, tk)));
  }
  return out;
}

// Independent reference: max |f|, min f, max f over [t0, t1] on a grid 100 times finer.
struct Dense {
  double abs_max, lo, hi;
};
Dense dense_extrema(const std::function<double(int, double)>& f, double t0, double t1) {
  Dense d{0.0, std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  // 100 sub-steps per grid step, so the dense grid contains the sampled one.
  const int n = 100 * static_cast<int>(std::llround((t1 - t0) / kDt));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(t1, t0 + (t1 - t0) * k / n);
    for (int i = 0; i < 3; ++i) {
      const double v = f(i, t);
      d.abs_max = std::max(d.abs_max, std::abs(v));
      d.lo = std::min(d.lo, v);
      d.hi = std::max(d.hi, v);
    }
  }
  return d;
}

// Sampling a smooth signal at step dt misses its true extremum by at most max|f''| dt^2 / 8.
// Here |e''| <= (2 pi)^2 A + |B| / tau^2 and |e_dot''| <= (2 pi)^3 A + |B| / tau^3; the
// tolerances below are those bounds (with the transient already decayed to the threshold
// where the window starts) times a safety factor of 2.
double sampling_tol(double second_derivative_bound) {
  return 2.0 * second_derivative_bound * kDt * kDt / 8.0;
}

std::string thrown_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no pkmlab::Error thrown>";
}

// ---------------------------------------------------------------------------------------------

TEST(Table2Metrics, SettlingTimeOfAnExponentialTransient) {
  const Vec3 b(3e-3, -1e-3, 2e-3);  // the largest |B_i| governs max_i |transient_i|
  const double tau = 0.1;
  const auto t = grid(0.0, kT, kDt);
  const Signal f = forced_sine();
  const Signal r = with_transient(f, b, tau);
  const Table2Metrics m = table2_metrics(sample(r, t), sample(f, t));

  // max_{t,i} |A sin(2 pi t + phi_i)| = A, reached on the grid (t = 0.25 for phi = 0).
  EXPECT_NEAR(m.transient_threshold, 0.02 * kA, 1e-15);

  // max_i |B_i| exp(-t / tau) < 0.02 A  <=>  t > tau ln(max|B| / (0.02 A)): the first grid
  // time past that instant, i.e. within (t*, t* + dt].
  const double t_star = tau * std::log(3e-3 / (0.02 * kA));
  ASSERT_TRUE(m.t_s.has_value());
  EXPECT_GT(*m.t_s, t_star - 1e-12);
  EXPECT_LE(*m.t_s, t_star + kDt + 1e-12);

  // Extrema over [t_s, T] against a dense evaluation of the analytic signals.
  const Dense de = dense_extrema(r.e, *m.t_s, kT);
  const Dense dd = dense_extrema(r.edot, *m.t_s, kT);
  const double thr = 0.02 * kA;
  const double tol_e = sampling_tol(std::pow(2.0 * kPi, 2) * kA + thr / (tau * tau));
  const double tol_ed = sampling_tol(std::pow(2.0 * kPi, 3) * kA + thr / (tau * tau * tau));
  EXPECT_NEAR(m.e_max, de.abs_max, tol_e);
  EXPECT_NEAR(m.e_tol, de.hi - de.lo, 2.0 * tol_e);
  EXPECT_NEAR(m.edot_max, dd.abs_max, tol_ed);
  EXPECT_NEAR(m.edot_tol, dd.hi - dd.lo, 2.0 * tol_ed);
  // The sampled extrema can only fall inside the true ones.
  EXPECT_LE(m.e_max, de.abs_max + 1e-12);
  EXPECT_LE(m.e_tol, de.hi - de.lo + 1e-12);

  // Sanity of the reference: three phases 120 degrees apart span nearly [-A, A].
  EXPECT_GT(de.hi - de.lo, 1.9 * kA);
}

TEST(Table2Metrics, SettleFractionOptionMovesTheThreshold) {
  const Vec3 b(3e-3, -1e-3, 2e-3);
  const double tau = 0.1;
  const auto t = grid(0.0, kT, kDt);
  const Signal f = forced_sine();
  const Table2Metrics m =
      table2_metrics(sample(with_transient(f, b, tau), t), sample(f, t), MetricsOptions{0.05});
  EXPECT_NEAR(m.transient_threshold, 0.05 * kA, 1e-15);
  const double t_star = tau * std::log(3e-3 / (0.05 * kA));
  ASSERT_TRUE(m.t_s.has_value());
  EXPECT_GT(*m.t_s, t_star - 1e-12);
  EXPECT_LE(*m.t_s, t_star + kDt + 1e-12);
}

TEST(Table2Metrics, NoTransientSettlesAtTheFirstSample) {
  const auto t = grid(0.0, kT, kDt);
  const ErrorSeries f = sample(forced_sine(), t);
  const Table2Metrics m = table2_metrics(f, f);
  ASSERT_TRUE(m.t_s.has_value());
  EXPECT_EQ(*m.t_s, 0.0);
}

TEST(Table2Metrics, SlowTransientIsNotSettledAndUsesTheWholeRun) {
  const Vec3 b(3e-3, -1e-3, 2e-3);
  const double tau = 10.0;  // 3e-3 exp(-0.2) = 2.5e-3 >> 4e-5 at t = 2 s
  const auto t = grid(0.0, kT, kDt);
  const Signal f = forced_sine();
  const Signal r = with_transient(f, b, tau);
  const ErrorSeries run = sample(r, t);
  const Table2Metrics m = table2_metrics(run, sample(f, t));
  EXPECT_FALSE(m.t_s.has_value());

  // Whole-run extrema computed here from the samples...
  double e_abs = 0, e_lo = 1e9, e_hi = -1e9, d_abs = 0, d_lo = 1e9, d_hi = -1e9;
  for (std::size_t k = 0; k < t.size(); ++k)
    for (int i = 0; i < 3; ++i) {
      e_abs = std::max(e_abs, std::abs(run.e[k][i]));
      e_lo = std::min(e_lo, run.e[k][i]);
      e_hi = std::max(e_hi, run.e[k][i]);
      d_abs = std::max(d_abs, std::abs(run.edot[k][i]));
      d_lo = std::min(d_lo, run.edot[k][i]);
      d_hi = std::max(d_hi, run.edot[k][i]);
    }
  EXPECT_EQ(m.e_max, e_abs);
  EXPECT_EQ(m.e_tol, e_hi - e_lo);
  EXPECT_EQ(m.edot_max, d_abs);
  EXPECT_EQ(m.edot_tol, d_hi - d_lo);

  // ...and from the analytic signals over [0, T] (the transient is large at t = 0).
  const Dense de = dense_extrema(r.e, 0.0, kT);
  const double tol_e = sampling_tol(std::pow(2.0 * kPi, 2) * kA + 3e-3 / (tau * tau));
  EXPECT_NEAR(m.e_max, de.abs_max, tol_e);
  EXPECT_NEAR(m.e_tol, de.hi - de.lo, 2.0 * tol_e);
  EXPECT_GT(m.e_max, kA);  // the start-up offset is inside the window
}

TEST(Table2Metrics, LastSampleAboveThresholdIsNotSettled) {
  const auto t = grid(0.0, 1.0, kDt);
  const ErrorSeries f = sample(forced_sine(), t);
  ErrorSeries run = f;
  run.e.back()[1] += 0.05 * kA;  // a late excursion, 5 % > 2 %
  const Table2Metrics m = table2_metrics(run, f);
  EXPECT_FALSE(m.t_s.has_value());
}

TEST(Table2Metrics, SettlingTimeFollowsTheLastExcursion) {
  const auto t = grid(0.0, 1.0, kDt);
  const ErrorSeries f = sample(forced_sine(), t);
  ErrorSeries run = f;
  run.e[100][0] += 0.05 * kA;  // t = 0.1
  run.e[600][2] -= 0.05 * kA;  // t = 0.6: the last sample at or above the threshold
  run.e[601][2] -= 0.01 * kA;  // below the threshold: does not count
  const Table2Metrics m = table2_metrics(run, f);
  ASSERT_TRUE(m.t_s.has_value());
  EXPECT_DOUBLE_EQ(*m.t_s, t[601]);
}

TEST(Table2Metrics, PooledToleranceExceedsMaxForOppositeSigns) {
  // e_x = +3 mm and e_y = -2 mm (constant), e_z = 0: |e| <= 3 mm, but the pooled range is 5 mm.
  const auto t = grid(0.0, 1.0, kDt);
  ErrorSeries run;
  run.t = t;
  for (std::size_t k = 0; k < t.size(); ++k) {
    run.e.push_back(Vec3(3e-3, -2e-3, 0.0));
    run.edot.push_back(Vec3(0.0, 4e-3, -1e-3));
  }
  const Table2Metrics m = table2_metrics(run, run);
  ASSERT_TRUE(m.t_s.has_value());
  EXPECT_DOUBLE_EQ(m.e_max, 3e-3);
  EXPECT_DOUBLE_EQ(m.e_tol, 5e-3);
  EXPECT_GT(m.e_tol, m.e_max);
  EXPECT_DOUBLE_EQ(m.edot_max, 4e-3);
  EXPECT_DOUBLE_EQ(m.edot_tol, 5e-3);

  // The same with anti-phase sines: max |e| = A, pooled range 2 A.
  ErrorSeries s;
  s.t = t;
  for (const double tk : t) {
    const double v = kA * std::sin(2.0 * kPi * tk);
    s.e.push_back(Vec3(v, -v, 0.0));
    s.edot.push_back(Vec3(0.0, 0.0, 0.0));
  }
  const Table2Metrics ms = table2_metrics(s, s);
  EXPECT_NEAR(ms.e_max, kA, 1e-15);
  EXPECT_NEAR(ms.e_tol, 2.0 * kA, 1e-15);
}

TEST(Table2Metrics, ForcedEdotMayBeOmitted) {
  const auto t = grid(0.0, kT, kDt);
  const Signal f = forced_sine();
  ErrorSeries forced = sample(f, t);
  const ErrorSeries run = sample(with_transient(f, Vec3(1e-3, 0, 0), 0.1), t);
  const Table2Metrics with = table2_metrics(run, forced);
  forced.edot.clear();
  const Table2Metrics without = table2_metrics(run, forced);
  EXPECT_EQ(with.t_s, without.t_s);
  EXPECT_EQ(with.edot_max, without.edot_max);
}

TEST(Table2Metrics, BadInputThrows) {
  const auto t = grid(0.0, 1.0, kDt);
  const ErrorSeries good = sample(forced_sine(), t);
  const auto msg = [&](ErrorSeries run, ErrorSeries forced, MetricsOptions o = {}) {
    return thrown_message([&] { (void)table2_metrics(run, forced, o); });
  };

  EXPECT_NE(msg(ErrorSeries{}, good).find("empty"), std::string::npos);
  EXPECT_NE(msg(good, ErrorSeries{}).find("forced: empty"), std::string::npos);

  ErrorSeries short_e = good;
  short_e.e.pop_back();
  EXPECT_NE(msg(short_e, good).find("e has 1000 samples for 1001 times"), std::string::npos);
  ErrorSeries short_edot = good;
  short_edot.edot.pop_back();
  EXPECT_NE(msg(short_edot, good).find("edot has"), std::string::npos);
  ErrorSeries no_edot = good;
  no_edot.edot.clear();
  EXPECT_NE(msg(no_edot, good).find("run: edot has 0"), std::string::npos);  // required in run

  // Mismatched grids: a different length, a shifted time.
  ErrorSeries shorter = good;
  shorter.t.pop_back();
  shorter.e.pop_back();
  shorter.edot.pop_back();
  EXPECT_NE(msg(good, shorter).find("share one time grid"), std::string::npos);
  ErrorSeries shifted = good;
  shifted.t[500] += 0.1 * kDt;
  EXPECT_NE(msg(good, shifted).find("time grids differ at sample 500"), std::string::npos);
  // ...but rounding-level differences are accepted.
  ErrorSeries rounded = good;
  for (double& tk : rounded.t) tk += 1e-13;
  EXPECT_NO_THROW((void)table2_metrics(good, rounded));

  ErrorSeries backwards = good;
  std::swap(backwards.t[10], backwards.t[11]);
  EXPECT_NE(msg(backwards, good).find("not strictly increasing at sample 11"), std::string::npos);

  // Non-finite samples name the series, the signal, the component and the time.
  ErrorSeries nan_e = good;
  nan_e.e[500][1] = std::numeric_limits<double>::quiet_NaN();
  const std::string m1 = msg(nan_e, good);
  EXPECT_NE(m1.find("run: e[1] is nan at t = 0.5"), std::string::npos) << m1;
  ErrorSeries inf_edot = good;
  inf_edot.edot[250][2] = std::numeric_limits<double>::infinity();
  EXPECT_NE(msg(inf_edot, good).find("run: edot[2] is inf at t = 0.25"), std::string::npos);
  ErrorSeries nan_forced = good;
  nan_forced.e[0][0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(msg(good, nan_forced).find("forced: e[0] is nan at t = 0"), std::string::npos);
  ErrorSeries nan_t = good;
  nan_t.t[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(msg(nan_t, good).find("t is nan at sample 3"), std::string::npos);

  EXPECT_NE(msg(good, good, MetricsOptions{0.0}).find("settle_fraction"), std::string::npos);
  EXPECT_NE(msg(good, good, MetricsOptions{1.0}).find("settle_fraction"), std::string::npos);
  EXPECT_NE(msg(good, good, MetricsOptions{std::nan("")}).find("settle_fraction"),
            std::string::npos);

  ErrorSeries zero = good;
  for (TaskVector& v : zero.e) v.setZero();
  EXPECT_NE(msg(good, zero).find("identically zero"), std::string::npos);
}

TEST(SettleIndex, Cases) {
  const std::vector<double> falling = {5, 4, 3, 2, 1};
  EXPECT_EQ(settle_index(falling, 2.5), std::optional<std::size_t>(3));
  EXPECT_EQ(settle_index(falling, 10.0), std::optional<std::size_t>(0));
  EXPECT_EQ(settle_index(falling, 1.0), std::nullopt);  // the last is not below
  EXPECT_EQ(settle_index(std::vector<double>{}, 1.0), std::nullopt);
  const std::vector<double> nan_last = {1, 0, std::nan("")};
  EXPECT_EQ(settle_index(nan_last, 2.0), std::nullopt);
  const std::vector<double> bump = {0, 3, 0, 0};
  EXPECT_EQ(settle_index(bump, 1.0), std::optional<std::size_t>(2));
  // A deviation exactly at the threshold is not below it.
  const std::vector<double> at = {0.0, 2.0, 0.5};
  EXPECT_EQ(settle_index(at, 2.0), std::optional<std::size_t>(2));

  const std::vector<double> t = {0.0, 0.1, 0.2, 0.3, 0.4};
  EXPECT_EQ(settle_time_of_transient(t, falling, 2.5), std::optional<double>(0.3));
  EXPECT_EQ(settle_time_of_transient(t, falling, 0.5), std::nullopt);
  EXPECT_THROW((void)settle_time_of_transient(t, bump, 1.0), Error);
}

TEST(Table2Metrics, ReportUnits) {
  Table2Metrics m;
  m.t_s = 0.31;
  m.e_max = 4.8e-3;
  m.e_tol = 5.8e-3;
  m.edot_max = 5.6e-3;
  m.edot_tol = 10.8e-3;
  m.transient_threshold = 4e-5;
  const Table2Report r = to_report_units(m);
  ASSERT_TRUE(r.t_s_s.has_value());
  EXPECT_DOUBLE_EQ(*r.t_s_s, 0.31);
  EXPECT_DOUBLE_EQ(r.e_max_mm, 4.8);
  EXPECT_DOUBLE_EQ(r.e_tol_mm, 5.8);
  EXPECT_DOUBLE_EQ(r.edot_max_mm_s, 5.6);
  EXPECT_DOUBLE_EQ(r.edot_tol_mm_s, 10.8);
  EXPECT_DOUBLE_EQ(r.transient_threshold_mm, 0.04);
  m.t_s.reset();
  EXPECT_FALSE(to_report_units(m).t_s_s.has_value());
}

// ---------------------------------------------------------------------------------------------
// A task space with orientation: translations (m) and rotations (rad) are two groups, each with
// its own threshold and extrema; the run settles when both have.

// Components 0..2 from `trans`, 3..5 from `rot`, rotations from 3.
ErrorSeries sample6(const Signal& trans, const Signal& rot, const std::vector<double>& t) {
  ErrorSeries out;
  out.t = t;
  out.rotations_from = 3;
  for (const double tk : t) {
    TaskVector e(6), ed(6);
    for (int i = 0; i < 3; ++i) {
      e(i) = trans.e(i, tk), ed(i) = trans.edot(i, tk);
      e(3 + i) = rot.e(i, tk), ed(3 + i) = rot.edot(i, tk);
    }
    out.e.push_back(e);
    out.edot.push_back(ed);
  }
  return out;
}

TEST(Table2Metrics, RotationsAreAGroupOfTheirOwn) {
  const auto t = grid(0.0, kT, kDt);
  const double a_rot = 0.5;  // rad: far above the translations', so pooling them would show
  const Vec3 b(3e-3, -1e-3, 2e-3), b_rot(0.2, 0.4, -0.1);
  const double tau = 0.1;
  // The rotations settle later or earlier than the translations, by their time constant.
  for (const double tau_rot : {0.3, 0.05}) {
    const Signal f = forced_sine(), f_rot = forced_sine(a_rot);
    const Signal r = with_transient(f, b, tau), r_rot = with_transient(f_rot, b_rot, tau_rot);
    const Table2Metrics m = table2_metrics(sample6(r, r_rot, t), sample6(f, f_rot, t));
    ASSERT_TRUE(m.rotation.has_value());
    EXPECT_NEAR(m.transient_threshold, 0.02 * kA, 1e-15);
    EXPECT_NEAR(m.rotation->transient_threshold, 0.02 * a_rot, 1e-14);
    // Each group's first time below its threshold (closed form, as above); t_s is the later.
    const double t_trans = tau * std::log(3e-3 / (0.02 * kA));
    const double t_rot = tau_rot * std::log(0.4 / (0.02 * a_rot));
    const double t_star = std::max(t_trans, t_rot);
    ASSERT_TRUE(m.t_s.has_value());
    EXPECT_GT(*m.t_s, t_star - 1e-12) << tau_rot;
    EXPECT_LE(*m.t_s, t_star + kDt + 1e-12) << tau_rot;
    // Both groups' extrema over the same window, each against its own signal densely evaluated.
    const Dense de = dense_extrema(r.e, *m.t_s, kT), de_rot = dense_extrema(r_rot.e, *m.t_s, kT);
    const double tol_e = sampling_tol(std::pow(2.0 * kPi, 2) * kA + 0.02 * kA / (tau * tau));
    const double tol_rot = sampling_tol(std::pow(2.0 * kPi, 2) * a_rot + 0.4 / (tau_rot * tau_rot));
    EXPECT_NEAR(m.e_max, de.abs_max, tol_e);
    EXPECT_NEAR(m.e_tol, de.hi - de.lo, 2.0 * tol_e);
    EXPECT_NEAR(m.rotation->e_max, de_rot.abs_max, tol_rot);
    EXPECT_NEAR(m.rotation->e_tol, de_rot.hi - de_rot.lo, 2.0 * tol_rot);
    EXPECT_LT(m.e_max, 1e-2);  // no rotation pooled into the translations
    // Over the whole run: the groups' own maxima (the transients' peaks at t = 0 bound them).
    EXPECT_LE(m.e_max_run, kA + 3e-3 + 1e-12);
    EXPECT_GE(m.rotation->e_max_run, 0.4 - 1e-12);
    // Report units: mrad beside mm.
    const Table2Report rep = to_report_units(m);
    ASSERT_TRUE(rep.rotation.has_value());
    EXPECT_DOUBLE_EQ(rep.rotation->e_max_mrad, 1e3 * m.rotation->e_max);
    EXPECT_DOUBLE_EQ(rep.rotation->edot_tol_mrad_s, 1e3 * m.rotation->edot_tol);
  }
  // A translational series has no rotation group.
  EXPECT_FALSE(table2_metrics(sample(forced_sine(), t), sample(forced_sine(), t)).rotation);
}

TEST(Table2Metrics, RotationGroupBadInput) {
  const auto t = grid(0.0, 0.5, kDt);
  const Signal f = forced_sine();
  const Signal zero{[](int, double) { return 0.0; }, [](int, double) { return 0.0; }};
  // A forced response without rotation has no rotational threshold.
  EXPECT_NE(thrown_message([&] {
              (void)table2_metrics(sample6(f, f, t), sample6(f, zero, t));
            }).find("of the rotations is identically zero"),
            std::string::npos);
  // run and forced must split alike.
  ErrorSeries forced = sample6(f, f, t);
  forced.rotations_from = -1;
  EXPECT_NE(thrown_message([&] {
              (void)table2_metrics(sample6(f, f, t), forced);
            }).find("split their components differently"),
            std::string::npos);
  // No translation at all.
  ErrorSeries only_rot = sample6(f, f, t);
  only_rot.rotations_from = 0;
  EXPECT_NE(thrown_message([&] {
              (void)table2_metrics(only_rot, only_rot);
            }).find("no translational component"),
            std::string::npos);
}

}  // namespace
}  // namespace pkmlab
