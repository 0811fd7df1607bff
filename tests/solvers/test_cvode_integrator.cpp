// Tests of the CVODE wrapper against closed-form solutions. Every tolerance is stated and
// justified beside its check.
#include <cvode/cvode.h>  // CV_TOO_MUCH_WORK, CV_BAD_T, CV_ILL_INPUT
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/errors.hpp"
#include "solvers/cvode_integrator.hpp"

// Counts the C++ heap allocations of this test program (replaceable global operator new), to
// check that advance()/step() allocate nothing once the integrator is set up.
namespace {
std::atomic<long> g_allocations{0};
// Not inlined: g++ 12 otherwise flags free() inlined into a new-expression's cleanup
// (-Wmismatched-new-delete), although this operator new does allocate with malloc.
[[gnu::noinline]] void release(void* p) noexcept { std::free(p); }
}  // namespace
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t /*size*/) noexcept { release(p); }

namespace pkmlab {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// ---- problems ------------------------------------------------------------------------------

// x'' = -omega^2 x as x' = v, v' = -omega^2 x; x(0) = 1, v(0) = 0:
// x = cos(omega t), v = -omega sin(omega t).
struct Oscillator {
  double omega = 2.0;
};
void oscillator_rhs(void* ctx, double /*t*/, const double* y, double* ydot) {
  const double w = static_cast<const Oscillator*>(ctx)->omega;
  ydot[0] = y[1];
  ydot[1] = -w * w * y[0];
}

// y' = -k y, y(t0) = y0: y = y0 exp(-k (t - t0)). Records the largest t at which it was evaluated.
struct Decay {
  double k = 3.0;
  double t_max = -kInf;
  long calls = 0;
};
void decay_rhs(void* ctx, double t, const double* y, double* ydot) {
  auto* d = static_cast<Decay*>(ctx);
  d->t_max = std::max(d->t_max, t);
  ++d->calls;
  ydot[0] = -d->k * y[0];
}

// y' = y^2, y(0) = 1: y = 1 / (1 - t), which blows up at t = 1.
void blowup_rhs(void* /*ctx*/, double /*t*/, const double* y, double* ydot) {
  ydot[0] = y[0] * y[0];
}

struct CustomError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Decays like y' = -y, but throws on its (throw_at)-th call (0-based).
struct Thrower {
  long throw_at = 0;
  bool kinematics = false;  // throw pkmlab::KinematicsError instead of CustomError
  long calls = 0;
};
void throwing_rhs(void* ctx, double /*t*/, const double* y, double* ydot) {
  auto* th = static_cast<Thrower*>(ctx);
  if (th->calls++ == th->throw_at) {
    if (th->kinematics) {
      throw KinematicsError(KinematicsError::Kind::Singular, "leg 2 singular (test)");
    }
    throw CustomError("custom failure on call " + std::to_string(th->throw_at));
  }
  ydot[0] = -y[0];
}

// y' = -y until t = 0.5, then a non-finite derivative (NaN or +inf).
struct NonFinite {
  double bad = std::numeric_limits<double>::quiet_NaN();
};
void nonfinite_rhs(void* ctx, double t, const double* y, double* ydot) {
  ydot[0] = t < 0.5 ? -y[0] : static_cast<const NonFinite*>(ctx)->bad;
}

IntegratorOptions with_method(OdeMethod m, double rtol = 1e-8, double atol = 1e-10) {
  IntegratorOptions o;
  o.method = m;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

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
  integ.reset(0.0, &y0);
  EXPECT_EQ(integ.advance(2.0, &y), 2.0);
  EXPECT_NEAR(y, std::exp(-2.0), 1e-7);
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

// ---- 5. exceptions from the right-hand side -------------------------------------------------

// The exception comes back with its type and message, whichever CVODE code path called the
// right-hand side (initial evaluation, initial-step estimate, Newton/fixed-point iteration,
// difference-quotient Jacobian), and the integrator stays usable after a reset.
void check_rhs_exception(OdeMethod method) {
  for (long throw_at : {0L, 1L, 2L, 3L, 4L, 5L, 7L, 10L, 25L, 60L}) {
    SCOPED_TRACE("throw on call " + std::to_string(throw_at));
    Thrower th;
    th.throw_at = throw_at;
    CvodeIntegrator integ(1, &throwing_rhs, &th, with_method(method));
    const double y0 = 1.0;
    integ.reset(0.0, &y0);
    double y = -1.0;
    try {
      integ.advance(10.0, &y);
      ADD_FAILURE() << "advance did not throw";
    } catch (const CustomError& e) {
      EXPECT_EQ(std::string(e.what()), "custom failure on call " + std::to_string(throw_at));
    } catch (...) {
      ADD_FAILURE() << "advance threw another type than CustomError";
    }
    EXPECT_EQ(y, -1.0);                 // output untouched on failure
    EXPECT_EQ(th.calls, throw_at + 1);  // never called again after it threw

    // Reusable: the same object integrates again (closed form, tolerance as in test 2).
    th.throw_at = -1;
    integ.reset(0.0, &y0);
    EXPECT_EQ(integ.advance(1.0, &y), 1.0);
    EXPECT_NEAR(y, std::exp(-1.0), 1e-6);
  }
}

TEST(CvodeIntegrator, RhsExceptionRethrownUnchangedBdf) { check_rhs_exception(OdeMethod::Bdf); }
TEST(CvodeIntegrator, RhsExceptionRethrownUnchangedAdams) { check_rhs_exception(OdeMethod::Adams); }

TEST(CvodeIntegrator, KinematicsErrorArrivesAsItself) {
  Thrower th;
  th.throw_at = 20;
  th.kinematics = true;
  CvodeIntegrator integ(1, &throwing_rhs, &th, with_method(OdeMethod::Bdf));
  const double y0 = 1.0;
  integ.reset(0.0, &y0);
  double y = 0.0;
  try {
    integ.step(10.0, &y);
    for (int i = 0; i < 1000; ++i) integ.step(10.0, &y);
    ADD_FAILURE() << "step did not throw";
  } catch (const CvodeError&) {
    ADD_FAILURE() << "the KinematicsError was wrapped in a CvodeError";
  } catch (const KinematicsError& e) {
    EXPECT_EQ(e.kind(), KinematicsError::Kind::Singular);
    EXPECT_EQ(std::string(e.what()), "leg 2 singular (test)");
  }
}

// ---- 6. failing problems ------------------------------------------------------------------

// y' = y^2 from y(0) = 1 toward t = 2: the solution blows up at t = 1, so CVODE must fail there.
// Tolerance on the failure time: |t - 1| < 1e-3. With rtol 1e-8 the step size shrinks with
// 1 - t, and CVODE gives up only when y becomes huge (y^2 overflows: a non-finite derivative) or
// the steps become too many, within far less than 1e-3 of the pole (measured: 1 - t = 4.7e-7
// BDF, 2.7e-7 Adams); failing before t = 0.999 would mean it gave up while y < 1000, a bug.
TEST(CvodeIntegrator, BlowUpThrowsCvodeErrorNearPole) {
  for (OdeMethod method : {OdeMethod::Bdf, OdeMethod::Adams}) {
    SCOPED_TRACE(method == OdeMethod::Bdf ? "BDF" : "Adams");
    CvodeIntegrator integ(1, &blowup_rhs, nullptr, with_method(method));
    const double y0 = 1.0;
    integ.reset(0.0, &y0);
    double y = 0.0;
    testing::internal::CaptureStderr();
    try {
      integ.advance(2.0, &y);
      ADD_FAILURE() << "advance through the pole did not throw";
    } catch (const CvodeError& e) {
      const std::string msg = e.what();
      EXPECT_LT(e.flag(), 0);
      EXPECT_TRUE(contains(msg, "CV_")) << msg;
      EXPECT_TRUE(contains(msg, "(flag " + std::to_string(e.flag()) + ")")) << msg;
      EXPECT_TRUE(contains(msg, "|y|_inf")) << msg;
      EXPECT_TRUE(contains(msg, "CVODE: ")) << msg;  // CVODE's own message is included
      EXPECT_NEAR(e.t(), 1.0, 1e-3) << msg;
      EXPECT_EQ(integ.current_time(), e.t());
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");  // CVODE printed nothing
  }
}

TEST(CvodeIntegrator, MaxStepsGivesTooMuchWork) {
  Oscillator osc;
  IntegratorOptions opt = with_method(OdeMethod::Bdf);
  opt.max_steps = 10;
  CvodeIntegrator integ(2, &oscillator_rhs, &osc, opt);
  const std::array<double, 2> y0{1.0, 0.0};
  integ.reset(0.0, y0.data());
  std::array<double, 2> y{};
  double t_fail = 0.0;
  try {
    integ.advance(10.0, y.data());
    ADD_FAILURE() << "10 steps reached t = 10";
  } catch (const CvodeError& e) {
    EXPECT_EQ(e.flag(), CV_TOO_MUCH_WORK);
    EXPECT_TRUE(contains(e.what(), "CV_TOO_MUCH_WORK")) << e.what();
    EXPECT_GT(e.t(), 0.0);
    EXPECT_LT(e.t(), 10.0);
    t_fail = e.t();
  }
  EXPECT_EQ(integ.stats().steps, 10);
  // CV_TOO_MUCH_WORK is recoverable: the next call goes on from where CVODE stopped.
  EXPECT_THROW(integ.advance(10.0, y.data()), CvodeError);
  EXPECT_GT(integ.current_time(), t_fail);
  EXPECT_EQ(integ.stats().steps, 20);
}

// ---- 7. non-finite derivative -------------------------------------------------------------

TEST(CvodeIntegrator, NonFiniteDerivativeThrows) {
  for (OdeMethod method : {OdeMethod::Bdf, OdeMethod::Adams}) {
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), kInf}) {
      SCOPED_TRACE(std::string(method == OdeMethod::Bdf ? "BDF" : "Adams") +
                   " ydot = " + std::to_string(bad));
      NonFinite nf;
      nf.bad = bad;
      CvodeIntegrator integ(1, &nonfinite_rhs, &nf, with_method(method));
      const double y0 = 1.0;
      integ.reset(0.0, &y0);
      double y = 0.0;
      try {
        integ.advance(1.0, &y);
        ADD_FAILURE() << "a non-finite derivative did not throw";
      } catch (const CvodeError& e) {
        EXPECT_TRUE(contains(e.what(), "non-finite")) << e.what();
        EXPECT_TRUE(contains(e.what(), "CV_RHSFUNC_FAIL")) << e.what();
        EXPECT_EQ(e.flag(), CV_RHSFUNC_FAIL);  // for both methods, whatever CVODE returned
        EXPECT_LE(e.t(), 0.5);  // CVODE stays at the last good step, before the bad region
      }
    }
  }
}

// ---- API contract -------------------------------------------------------------------------

// After set-up, integrating allocates nothing on the C++ heap (CVODE itself allocates only in
// CVodeInit and when the solvers are attached).
TEST(CvodeIntegrator, NoHeapAllocationWhileIntegrating) {
  for (OdeMethod method : {OdeMethod::Bdf, OdeMethod::Adams}) {
    Oscillator osc;
    const long at_start = g_allocations.load();
    CvodeIntegrator integ(2, &oscillator_rhs, &osc, with_method(method));
    EXPECT_GT(g_allocations.load(), at_start);  // the counter sees the wrapper's own set-up
    const std::array<double, 2> y0{1.0, 0.0};
    std::array<double, 2> y{};
    integ.reset(0.0, y0.data());
    integ.advance(0.1, y.data());
    const long before = g_allocations.load();
    for (int i = 2; i <= 50; ++i) integ.advance(0.1 * i, y.data());
    integ.set_stop_time(6.0);
    for (int i = 0; i < 50; ++i) integ.step(10.0, y.data());
    integ.dense_output(integ.current_time(), y.data());
    const IntegratorStats s = integ.stats();
    integ.reset(0.0, y0.data());
    integ.advance(1.0, y.data());
    const long after = g_allocations.load();
    EXPECT_EQ(after - before, 0) << (method == OdeMethod::Bdf ? "BDF" : "Adams");
    EXPECT_GT(s.steps, 50);
  }
}

TEST(CvodeIntegrator, InvalidUseThrowsCvodeError) {
  Decay d;
  EXPECT_THROW(CvodeIntegrator(0, &decay_rhs, &d), CvodeError);
  EXPECT_THROW(CvodeIntegrator(1, nullptr, &d), CvodeError);
  IntegratorOptions bad_tol;
  bad_tol.rtol = -1.0;
  EXPECT_THROW(CvodeIntegrator(1, &decay_rhs, &d, bad_tol), CvodeError);

  IntegratorOptions bad_order;
  bad_order.max_order = 99;  // BDF allows at most 5: CVODE rejects it
  try {
    CvodeIntegrator integ(1, &decay_rhs, &d, bad_order);
    ADD_FAILURE() << "max_order 99 accepted";
  } catch (const CvodeError& e) {
    EXPECT_EQ(e.flag(), CV_ILL_INPUT);
    EXPECT_TRUE(contains(e.what(), "CVodeSetMaxOrd")) << e.what();
    EXPECT_TRUE(contains(e.what(), "CV_ILL_INPUT")) << e.what();
  }

  CvodeIntegrator integ(1, &decay_rhs, &d);
  double y = 0.0;
  EXPECT_THROW(integ.advance(1.0, &y), CvodeError);  // before reset()
  EXPECT_THROW(integ.set_stop_time(1.0), CvodeError);
  EXPECT_TRUE(std::isnan(integ.current_time()));
  const double y0 = 1.0;
  integ.reset(0.0, &y0);
  EXPECT_THROW(integ.advance(1.0, nullptr), CvodeError);
  EXPECT_THROW(integ.advance(std::numeric_limits<double>::quiet_NaN(), &y), CvodeError);
  const double bad_y0 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(integ.reset(0.0, &bad_y0), CvodeError);
  EXPECT_EQ(integ.size(), 1);
}

// The integrator moves with its state (CVODE's user-data pointer stays valid).
// Tolerance as in test 2: 1e-6 relative.
TEST(CvodeIntegrator, MoveKeepsIntegrating) {
  Decay d;
  d.k = 1.0;
  CvodeIntegrator a(1, &decay_rhs, &d);
  const double y0 = 1.0;
  a.reset(0.0, &y0);
  double y = 0.0;
  ASSERT_EQ(a.advance(1.0, &y), 1.0);

  CvodeIntegrator b(std::move(a));
  EXPECT_EQ(b.advance(2.0, &y), 2.0);
  EXPECT_NEAR(y, std::exp(-2.0), 1e-6 * std::exp(-2.0));
  EXPECT_EQ(a.size(), 0);                        // NOLINT(bugprone-use-after-move)
  EXPECT_THROW(a.advance(3.0, &y), CvodeError);  // NOLINT(bugprone-use-after-move)

  Decay d2;
  CvodeIntegrator c(1, &decay_rhs, &d2);
  c = std::move(b);
  EXPECT_EQ(c.advance(3.0, &y), 3.0);
  EXPECT_NEAR(y, std::exp(-3.0), 1e-6 * std::exp(-3.0));
}

// max_step and set_max_step bound every step: at least T / h_max steps (the unlimited run of
// this problem takes about 90).
TEST(CvodeIntegrator, MaxStepIsHonoured) {
  Decay d;
  IntegratorOptions opt;
  opt.max_step = 0.001;
  CvodeIntegrator integ(1, &decay_rhs, &d, opt);
  const double y0 = 1.0;
  integ.reset(0.0, &y0);
  double y = 0.0;
  integ.advance(1.0, &y);
  const long bounded = integ.stats().steps;
  EXPECT_GE(bounded, 1000);

  integ.set_max_step(0.0);  // unlimited
  integ.reset(0.0, &y0);
  integ.advance(1.0, &y);
  const long unlimited = integ.stats().steps - bounded;
  EXPECT_LT(unlimited, 500);

  integ.set_max_step(0.002);  // kept across reset
  const long before = integ.stats().steps;
  integ.reset(0.0, &y0);
  integ.advance(1.0, &y);
  EXPECT_GE(integ.stats().steps - before, 500);
}

// set_rhs changes the problem between runs. Tolerance as in test 2: 1e-6 relative.
TEST(CvodeIntegrator, SetRhsChangesProblem) {
  Decay fast;
  fast.k = 5.0;
  Decay slow;
  slow.k = 0.5;
  CvodeIntegrator integ(1, &decay_rhs, &fast);
  const double y0 = 1.0;
  double y = 0.0;
  integ.reset(0.0, &y0);
  integ.advance(1.0, &y);
  EXPECT_NEAR(y, std::exp(-5.0), 1e-6 * std::exp(-5.0));
  integ.set_rhs(&decay_rhs, &slow);
  integ.reset(0.0, &y0);
  integ.advance(1.0, &y);
  EXPECT_NEAR(y, std::exp(-0.5), 1e-6 * std::exp(-0.5));
  EXPECT_GT(slow.calls, 0);
  EXPECT_THROW(integ.set_rhs(nullptr, nullptr), CvodeError);
}

}  // namespace
}  // namespace pkmlab
