// Tests of the CVODE wrapper against closed-form solutions: accuracy, stop times, dense
// output and resets. Every tolerance is stated and justified beside its check.
#include <cvode/cvode.h>  // CV_BAD_T
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/errors.hpp"
#include "solvers/cvode_integrator.hpp"
#include "tests/solvers/cvode_problems.hpp"

namespace pkmlab {
namespace {

using namespace cvode_test;

// ---- 1. harmonic oscillator ---------------------------------------------------------------

// Returns the largest error over outputs t = 0.5, 1.0, ..., 10.
double oscillator_error(OdeMethod method, IntegratorStats* stats_out) {
  Oscillator osc;
  CvodeIntegrator integ(2, &oscillator_rhs, &osc, with_method(method, 1e-10, 1e-12));
  const std::array<double, 2> y0{1.0, 0.0};
  integ.reset(0.0, y0.data());
  std::array<double, 2> y{};
  double err = 0.0;
  for (int i = 1; i <= 20; ++i) {
    const double tout = 0.5 * i;
    EXPECT_EQ(integ.advance(tout, y.data()), tout);
    err = std::max(err, std::fabs(y[0] - std::cos(osc.omega * tout)));
    err = std::max(err, std::fabs(y[1] + osc.omega * std::sin(osc.omega * tout)) / osc.omega);
  }
  EXPECT_EQ(integ.current_time(), 10.0);
  *stats_out = integ.stats();
  return err;
}

// Tolerance 1e-7 (absolute, on x and on v / omega, both of amplitude 1): CVODE keeps the local
// error per step near rtol = 1e-10; over 20 rad (3.2 periods) the undamped oscillator accumulates
// it roughly linearly with the number of steps (here ~370 Adams, ~1060 BDF steps), so the global
// error is expected at 1e-9..1e-8 (measured on this machine: BDF 1.1e-8, Adams 1.5e-9). 1e-7
// leaves a margin of 9 (BDF) over that yet fails for a wrong sign, a wrong omega, or BDF run at
// the default tolerances (rtol 1e-8 gave 3.5e-7).
TEST(CvodeIntegrator, HarmonicOscillatorBdf) {
  IntegratorStats s;
  EXPECT_LT(oscillator_error(OdeMethod::Bdf, &s), 1e-7);
  EXPECT_GT(s.steps, 0);
  EXPECT_GT(s.rhs_evals, s.steps);
  EXPECT_GT(s.jac_evals, 0);  // Newton + dense LU with a difference-quotient Jacobian
  EXPECT_EQ(s.reinits, 0);
}

TEST(CvodeIntegrator, HarmonicOscillatorAdams) {
  IntegratorStats s;
  EXPECT_LT(oscillator_error(OdeMethod::Adams, &s), 1e-7);
  EXPECT_GT(s.steps, 0);
  EXPECT_GT(s.rhs_evals, s.steps);
  EXPECT_EQ(s.jac_evals, 0);  // fixed-point iteration: no Jacobian
}

// ---- 2. exponential decay -----------------------------------------------------------------

// Tolerance: relative error 1e-6 = 100 rtol at every output (rtol = 1e-8, atol = 1e-10). For
// y' = -k y the relative global error is about the sum of the local relative errors, i.e. the
// number of steps (~90 Adams, ~150 BDF to t = 2) times a fraction of rtol; at t = 2,
// y = exp(-6) = 2.5e-3 and atol / y = 4e-8. Measured: 2.7e-7 (BDF), 3.0e-7 (Adams), a margin of
// 3. A k off by 1e-3 would give a relative error of 2e-3 at t = 2.
void check_decay(OdeMethod method) {
  Decay d;
  CvodeIntegrator integ(1, &decay_rhs, &d, with_method(method));
  const double y0 = 1.0;
  integ.reset(0.0, &y0);
  double y = 0.0;
  for (int i = 1; i <= 8; ++i) {
    const double tout = 0.25 * i;
    ASSERT_EQ(integ.advance(tout, &y), tout);
    const double exact = std::exp(-d.k * tout);
    EXPECT_LT(std::fabs(y - exact) / exact, 1e-6) << "t = " << tout;
  }
}

TEST(CvodeIntegrator, ExponentialDecayBdf) { check_decay(OdeMethod::Bdf); }
TEST(CvodeIntegrator, ExponentialDecayAdams) { check_decay(OdeMethod::Adams); }

// ---- 3. stop time -------------------------------------------------------------------------

// Tolerance on y: 1e-7 absolute (rtol 1e-8 on a decay of amplitude 1, as in test 2).
// The stop time itself is checked exactly (EXPECT_EQ): CVODE returns tstop, not a neighbour.
void check_stop_time(OdeMethod method) {
  Decay d;
  d.k = 1.0;
  CvodeIntegrator integ(1, &decay_rhs, &d, with_method(method));
  const double y0 = 1.0;
  integ.reset(0.0, &y0);
  integ.set_stop_time(0.7);
  double y = 0.0;
  EXPECT_EQ(integ.advance(2.0, &y), 0.7);
  EXPECT_LE(d.t_max, 0.7);  // the right-hand side was never evaluated beyond tstop
  EXPECT_NEAR(y, std::exp(-0.7), 1e-7);
  EXPECT_EQ(integ.current_time(), 0.7);

  // The stop time stays in force: at tstop, advance() and step() return at once.
  const long calls = d.calls;
  EXPECT_EQ(integ.advance(2.0, &y), 0.7);
  EXPECT_EQ(integ.step(2.0, &y), 0.7);
  EXPECT_EQ(d.calls, calls);
  EXPECT_NEAR(y, std::exp(-0.7), 1e-7);

  // A stop time beyond tout does not stop the run early; the next advance stops at it.
  integ.set_stop_time(1.5);
  EXPECT_EQ(integ.advance(1.0, &y), 1.0);
  EXPECT_EQ(integ.advance(3.0, &y), 1.5);
  EXPECT_LE(d.t_max, 1.5);
  EXPECT_NEAR(y, std::exp(-1.5), 1e-7);

  // clear_stop_time lets the integration go on past it.
  integ.clear_stop_time();
  EXPECT_EQ(integ.advance(3.0, &y), 3.0);
  EXPECT_GT(d.t_max, 1.5);
  EXPECT_NEAR(y, std::exp(-3.0), 1e-7);

  // A stop time far before tout (1e-5 of the distance): the initial-step estimate stays within it.
  d.t_max = -kInf;
  integ.reset(0.0, &y0);
  integ.set_stop_time(1e-3);
  EXPECT_EQ(integ.advance(100.0, &y), 1e-3);
  EXPECT_LE(d.t_max, 1e-3);
  EXPECT_NEAR(y, std::exp(-1e-3), 1e-7);

  // reset() clears the stop time (CVODE 6.4 itself would keep it across CVodeReInit).
  expect_unit_decay_after_reset(integ, 2.0, 1e-7);
}

TEST(CvodeIntegrator, StopTimeBdf) { check_stop_time(OdeMethod::Bdf); }
TEST(CvodeIntegrator, StopTimeAdams) { check_stop_time(OdeMethod::Adams); }

// step() with a stop time: every internal step ends at or before tstop, the last one exactly at
// it. Dense output within the last step matches the closed form. Tolerances as in test 1 (1e-7
// absolute: rtol 1e-10, fewer than 2 periods).
TEST(CvodeIntegrator, StepAndDenseOutput) {
  Oscillator osc;
  CvodeIntegrator integ(2, &oscillator_rhs, &osc, with_method(OdeMethod::Bdf, 1e-10, 1e-12));
  const std::array<double, 2> y0{1.0, 0.0};
  integ.reset(0.0, y0.data());
  std::array<double, 2> y{};
  integ.dense_output(0.0, y.data());  // at the initial time, before any step: y0
  EXPECT_EQ(y, y0);

  integ.set_stop_time(3.0);
  double t_prev = 0.0;
  double t = 0.0;
  int steps = 0;
  while (t < 3.0) {
    t_prev = t;
    t = integ.step(10.0, y.data());
    ASSERT_GT(t, t_prev);
    ASSERT_LE(t, 3.0);
    EXPECT_NEAR(y[0], std::cos(osc.omega * t), 1e-7);
    ++steps;
    ASSERT_LT(steps, 100000);
  }
  EXPECT_EQ(t, 3.0);
  EXPECT_GT(steps, 10);

  const double t_mid = 0.5 * (t_prev + t);
  integ.dense_output(t_mid, y.data());
  EXPECT_NEAR(y[0], std::cos(osc.omega * t_mid), 1e-7);
  EXPECT_NEAR(y[1], -osc.omega * std::sin(osc.omega * t_mid), 1e-7 * osc.omega);

  try {
    integ.dense_output(4.0, y.data());  // beyond the last step
    ADD_FAILURE() << "dense_output outside the last step did not throw";
  } catch (const CvodeError& e) {
    EXPECT_EQ(e.flag(), CV_BAD_T);
    EXPECT_TRUE(contains(e.what(), "CV_BAD_T")) << e.what();
  }
}

// ---- 4. reset twice -----------------------------------------------------------------------

// Tolerance: 1e-14 absolute on a state of amplitude 1 (the same run twice is expected to be
// bitwise identical: CVodeReInit restarts from exactly the state CVodeInit gave).
void check_reset_twice(OdeMethod method) {
  Oscillator osc;
  CvodeIntegrator integ(2, &oscillator_rhs, &osc, with_method(method));
  const std::array<double, 2> y0{1.0, 0.0};
  std::array<double, 2> y1{};
  std::array<double, 2> y2{};

  integ.reset(0.0, y0.data());
  ASSERT_EQ(integ.advance(5.0, y1.data()), 5.0);
  const IntegratorStats s1 = integ.stats();
  ASSERT_GT(s1.steps, 0);

  integ.reset(0.0, y0.data());
  const IntegratorStats s_mid = integ.stats();  // nothing counted twice right after the reset
  EXPECT_EQ(s_mid.steps, s1.steps);
  EXPECT_EQ(s_mid.rhs_evals, s1.rhs_evals);
  EXPECT_EQ(s_mid.jac_evals, s1.jac_evals);
  EXPECT_EQ(s_mid.reinits, 1);

  ASSERT_EQ(integ.advance(5.0, y2.data()), 5.0);
  EXPECT_NEAR(y2[0], y1[0], 1e-14);
  EXPECT_NEAR(y2[1], y1[1], 1e-14);
  // Closed form, tolerance as in test 2 (rtol 1e-8, 1.6 periods): 1e-6.
  EXPECT_NEAR(y2[0], std::cos(osc.omega * 5.0), 1e-6);

  const IntegratorStats s2 = integ.stats();
  EXPECT_GE(s2.steps, 2 * s1.steps);
  EXPECT_EQ(s2.steps, 2 * s1.steps);  // identical runs do identical work
  EXPECT_EQ(s2.rhs_evals, 2 * s1.rhs_evals);
  EXPECT_EQ(s2.jac_evals, 2 * s1.jac_evals);
  EXPECT_EQ(s2.error_test_fails, 2 * s1.error_test_fails);
  EXPECT_EQ(s2.nonlin_conv_fails, 2 * s1.nonlin_conv_fails);
  EXPECT_EQ(s2.reinits, 1);

  integ.reset(0.0, y0.data());
  EXPECT_EQ(integ.stats().reinits, 2);
}

TEST(CvodeIntegrator, ResetTwiceReproducesAndAccumulatesBdf) { check_reset_twice(OdeMethod::Bdf); }
TEST(CvodeIntegrator, ResetTwiceReproducesAndAccumulatesAdams) {
  check_reset_twice(OdeMethod::Adams);
}

// Backward integration after a forward run that used a stop time (the wrapper must neutralise
// CVODE's stop time in the new direction). Tolerance as in test 2: 1e-6 relative.
TEST(CvodeIntegrator, BackwardRunAfterForwardRunWithStopTime) {
  Decay d;
  d.k = 1.0;
  CvodeIntegrator integ(1, &decay_rhs, &d, with_method(OdeMethod::Bdf));
  double y = 1.0;
  integ.reset(0.0, &y);
  integ.set_stop_time(1.0);
  ASSERT_EQ(integ.advance(2.0, &y), 1.0);

  const double y2 = std::exp(-2.0);
  integ.reset(2.0, &y2);
  ASSERT_EQ(integ.advance(0.0, &y), 0.0);
  EXPECT_NEAR(y, 1.0, 1e-6);
}

}  // namespace
}  // namespace pkmlab
