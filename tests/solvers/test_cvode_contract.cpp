// The CVODE wrapper's API contract: no heap allocation while integrating, invalid use refused,
// moves, the maximum step, and changing the right-hand side.
#include <cvode/cvode.h>  // CV_ILL_INPUT
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <utility>

#include "core/errors.hpp"
#include "solvers/cvode_integrator.hpp"
#include "tests/solvers/cvode_problems.hpp"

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

using namespace cvode_test;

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
