// The CVODE wrapper on failing problems: exceptions from the right-hand side come back as
// themselves, blow-ups, work limits and non-finite derivatives become typed errors.
#include <cvode/cvode.h>  // CV_RHSFUNC_FAIL, CV_TOO_MUCH_WORK
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"
#include "solvers/cvode_integrator.hpp"
#include "tests/solvers/cvode_problems.hpp"

namespace pkmlab {
namespace {

using namespace cvode_test;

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
    expect_unit_decay_after_reset(integ, 1.0, 1e-6);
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

}  // namespace
}  // namespace pkmlab
