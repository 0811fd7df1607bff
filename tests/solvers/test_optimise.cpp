// The NLopt wrapper: optima against closed forms, constraints, the history, the stopping
// reasons, reproducibility, and errors that keep their reason.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "solvers/optimise.hpp"
#include "tests/support/expect.hpp"

namespace pkmlab {
namespace {

OptStage stage(const std::string& algorithm, int max_evaluations, double xtol_abs = 0.0) {
  OptStage s;
  s.algorithm = algorithm;
  s.max_evaluations = max_evaluations;
  s.xtol_abs = xtol_abs;
  return s;
}

// A smooth 1-D objective with two local minima: BOBYQA from the wrong side stops in the local
// one; DIRECT then BOBYQA finds the global one, (x - 0.7)^2 (x + 0.6)^2 + 0.1 x at its root of
// the derivative near 0.68 (found here by bisection of the derivative, independently).
TEST(Optimise, GlobalThenLocalFindsTheGlobalMinimumOfASmoothFunction) {
  auto f = [](double x) { return std::pow(x - 0.7, 2) * std::pow(x + 0.6, 2) - 0.1 * x; };
  auto df = [](double x) {
    return 2 * (x - 0.7) * std::pow(x + 0.6, 2) + 2 * std::pow(x - 0.7, 2) * (x + 0.6) - 0.1;
  };
  double lo = 0.5, hi = 0.9;  // df(lo) < 0 < df(hi)
  for (int k = 0; k < 200; ++k) (df(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  const double x_star = 0.5 * (lo + hi);

  OptProblem p;
  p.parameters = {{"x", -1.0, 1.0}};
  p.evaluate = [&](const std::vector<double>& x) { return OptValues{f(x[0]), {}}; };
  const OptResult r = optimise(p, {stage("GN_DIRECT_L", 40), stage("LN_BOBYQA", 100, 1e-12)}, 1);
  EXPECT_NEAR(r.x[0], x_star, 1e-7);
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[0].stopping_reason, "maxeval_reached");
  EXPECT_EQ(r.stages[0].evaluations, 40);
  EXPECT_EQ(r.stages[1].stopping_reason, "xtol_reached");
  EXPECT_EQ(r.evaluations, static_cast<int>(r.history.size()));
  EXPECT_EQ(r.evaluations, r.stages[0].evaluations + r.stages[1].evaluations);

  // BOBYQA alone from the left stops in the other basin: the global stage is needed.
  OptStage local = stage("LN_BOBYQA", 100, 1e-12);
  local.x0 = std::vector<double>{-0.9};
  const OptResult l = optimise(p, {local}, 1);
  EXPECT_LT(l.x[0], 0.0);
  EXPECT_GT(l.objective, r.objective);
}

// A minimax (non-smooth) objective, max_k |a_k + b_k w|, whose minimum is where two lines cross:
// found exactly by enumerating the crossings (a closed form).
TEST(Optimise, DirectThenCobylaSolvesAMinimax) {
  const std::vector<double> a = {0.3, -0.9, 0.25, 1.2}, b = {-1.0, 1.5, -0.2, -1.9};
  auto g = [&](double w) {
    double m = 0;
    for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] + b[k] * w));
    return m;
  };
  double best_w = 0, best = g(0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < a.size(); ++j)
      for (double sj : {-1.0, 1.0}) {  // a_i + b_i w = sj (a_j + b_j w)
        const double den = b[i] - sj * b[j];
        if (i == j || den == 0) continue;
        const double w = (sj * a[j] - a[i]) / den;
        if (w >= 0 && w <= 1 && g(w) < best) best = g(w), best_w = w;
      }
  OptProblem p;
  p.parameters = {{"w", 0.0, 1.0}};
  p.evaluate = [&](const std::vector<double>& x) { return OptValues{g(x[0]), {}}; };
  OptStage polish = stage("LN_COBYLA", 200, 1e-12);
  polish.initial_step = 0.01;
  const OptResult r = optimise(p, {stage("GN_DIRECT_L", 40), polish}, 7);
  EXPECT_NEAR(r.x[0], best_w, 1e-9);
  EXPECT_NEAR(r.objective, best, 1e-9);
}

// min (x - 2)^2 + (y - 1)^2 subject to x + y <= 2 and x^2 <= 2.5 over [-3, 3]^2: the optimum is
// the projection of (2, 1) on the line, (1.5, 0.5), where the first constraint is active.
TEST(Optimise, ConstrainedOptimumRespectsTheConstraints) {
  OptProblem p;
  p.parameters = {{"x", -3.0, 3.0}, {"y", -3.0, 3.0}};
  p.constraint_names = {"sum", "square"};
  p.evaluate = [](const std::vector<double>& v) {
    return OptValues{std::pow(v[0] - 2, 2) + std::pow(v[1] - 1, 2),
                     {v[0] + v[1] - 2, v[0] * v[0] - 2.5}};
  };
  OptStage polish = stage("LN_COBYLA", 300, 1e-10);
  polish.initial_step = 0.02;
  const OptResult r = optimise(p, {stage("GN_ORIG_DIRECT_L", 150), polish}, 3);
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(r.x[0], 1.5, 1e-6);
  EXPECT_NEAR(r.x[1], 0.5, 1e-6);
  EXPECT_LE(r.constraints[0], 0.0);
  EXPECT_LE(r.constraints[1], 0.0);
  // Infeasible evaluations happened and are marked; the best-so-far ignores them.
  bool saw_infeasible = false;
  for (const OptEvaluation& e : r.history) {
    const bool feas = e.constraints[0] <= 0 && e.constraints[1] <= 0;
    EXPECT_EQ(e.feasible, feas) << "evaluation " << e.index;
    saw_infeasible |= !feas;
  }
  EXPECT_TRUE(saw_infeasible);
  // The unconstrained optimum (2, 1) was never reported as the result.
  EXPECT_GT(r.objective, 0.4);
}

TEST(Optimise, HistoryIsCompleteAndBestSoFarIsMonotone) {
  OptProblem p;
  p.parameters = {{"a", 0.0, 2.0}, {"b", 0.1, 10.0, true}};
  int calls = 0;
  p.evaluate = [&](const std::vector<double>& x) {
    ++calls;
    EXPECT_GE(x[0], 0.0);
    EXPECT_LE(x[0], 2.0);
    EXPECT_GE(x[1], 0.1);
    EXPECT_LE(x[1], 10.0);
    return OptValues{std::pow(x[0] - 1.3, 2) + std::pow(std::log(x[1]), 2), {}};
  };
  const OptResult r = optimise(p, {stage("GN_DIRECT_L", 30), stage("LN_NELDERMEAD", 50)}, 1);
  EXPECT_EQ(calls, r.evaluations);
  ASSERT_EQ(static_cast<int>(r.history.size()), r.evaluations);
  double prev = INFINITY;
  for (std::size_t k = 0; k < r.history.size(); ++k) {
    const OptEvaluation& e = r.history[k];
    EXPECT_EQ(e.index, static_cast<int>(k) + 1);
    ASSERT_TRUE(e.best_feasible.has_value());
    EXPECT_LE(*e.best_feasible, prev);
    EXPECT_LE(*e.best_feasible, e.objective);
    prev = *e.best_feasible;
  }
  EXPECT_EQ(r.history.front().stage, 0);
  EXPECT_EQ(r.history.back().stage, 1);
  EXPECT_EQ(r.objective, prev);
  EXPECT_EQ(r.history[r.best_index - 1].objective, r.objective);
  EXPECT_NEAR(r.x[1], 1.0, 1e-2);  // the log-scaled parameter
}

// A stochastic algorithm repeats exactly with the same seed.
TEST(Optimise, SameSeedSameResult) {
  OptProblem p;
  p.parameters = {{"x", -2.0, 2.0}, {"y", -2.0, 2.0}};
  p.evaluate = [](const std::vector<double>& v) {
    return OptValues{std::pow(v[0] - 0.3, 2) + std::pow(v[1] + 0.4, 2) + std::sin(5 * v[0]), {}};
  };
  const OptResult a = optimise(p, {stage("GN_CRS2_LM", 60)}, 42);
  const OptResult b = optimise(p, {stage("GN_CRS2_LM", 60)}, 42);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t k = 0; k < a.history.size(); ++k) {
    EXPECT_EQ(a.history[k].x, b.history[k].x);
    EXPECT_EQ(a.history[k].objective, b.history[k].objective);
  }
  const OptResult c = optimise(p, {stage("GN_CRS2_LM", 60)}, 43);
  bool differs = false;
  for (std::size_t k = 0; k < std::min(a.history.size(), c.history.size()); ++k)
    differs |= a.history[k].x != c.history[k].x;
  EXPECT_TRUE(differs) << "the seed has no effect";
}

TEST(Optimise, ExceptionInTheObjectiveKeepsItsReason) {
  OptProblem p;
  p.parameters = {{"K", 1.0, 5.0}};
  int calls = 0;
  p.evaluate = [&](const std::vector<double>&) -> OptValues {
    if (++calls == 4) throw ParameterError("pbrc.K", 4.5, "the closed loop diverged");
    return OptValues{1.0 * calls, {}};
  };
  try {
    optimise(p, {stage("GN_DIRECT_L", 20)}, 1);
    FAIL() << "no exception";
  } catch (const OptimisationError& e) {
    const std::string what = e.what();
    testing::expect_parts(what,
                          {"the closed loop diverged", "pbrc.K", "evaluation 4", "GN_DIRECT_L"});
    EXPECT_EQ(what.find("nlopt failure"), std::string::npos) << what;
    ASSERT_TRUE(e.cause());
    EXPECT_THROW(std::rethrow_exception(e.cause()), ParameterError);
  }
  EXPECT_EQ(calls, 4);  // stopped at once
}

TEST(Optimise, NonFiniteValuesAreRefusedWithThePoint) {
  OptProblem p;
  p.parameters = {{"w", 0.0, 1.0}};
  p.constraint_names = {"force"};
  p.evaluate = [](const std::vector<double>& x) {
    return OptValues{x[0], {x[0] > 0.6 ? NAN : -1.0}};
  };
  testing::expect_parts(testing::what_thrown<OptimisationError>(
                            [&] { optimise(p, {stage("GN_ORIG_DIRECT_L", 50)}, 1); }),
                        {"constraint 'force' is nan"});
  p.constraint_names.clear();
  p.evaluate = [](const std::vector<double>& x) { return OptValues{std::log(x[0] - 0.5), {}}; };
  EXPECT_THROW(optimise(p, {stage("GN_DIRECT_L", 50)}, 1), OptimisationError);
}

TEST(Optimise, BadProblemsAndStagesAreRefusedWithAReason) {
  OptProblem p;
  p.parameters = {{"omega_n_hz", 3.0, 1.0}};
  p.evaluate = [](const std::vector<double>& x) { return OptValues{x[0], {}}; };
  auto message = [&](const std::vector<OptStage>& stages) {
    try {
      optimise(p, stages, 1);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({stage("LN_COBYLA", 10)}).find("omega_n_hz"), std::string::npos);
  p.parameters = {{"K", 0.0, 10.0, true}};
  EXPECT_NE(message({stage("LN_COBYLA", 10)}).find("positive lower bound"), std::string::npos);
  p.parameters = {{"K", 1.0, 10.0}};
  EXPECT_NE(message({stage("GN_FOO", 10)}).find("unknown algorithm 'GN_FOO'"), std::string::npos);
  EXPECT_NE(message({stage("LD_LBFGS", 10)}).find("needs gradients"), std::string::npos);
  EXPECT_NE(message({stage("LN_COBYLA", 0)}).find("max_evaluations"), std::string::npos);
  OptStage s = stage("LN_COBYLA", 10);
  s.x0 = std::vector<double>{11.0};
  EXPECT_NE(message({s}).find("outside"), std::string::npos);
  p.constraint_names = {"peak_force"};
  const std::string m = message({stage("GN_DIRECT_L", 10)});
  EXPECT_NE(m.find("does not handle nonlinear inequality constraints"), std::string::npos) << m;
  EXPECT_NE(m.find("GN_ORIG_DIRECT_L"), std::string::npos) << m;
  EXPECT_EQ(algorithm_problem("LN_COBYLA", true), "");
}

TEST(Optimise, HardBudgetAndInfeasibleOnlyRuns) {
  OptProblem p;
  p.parameters = {{"x", 0.0, 1.0}, {"y", 0.0, 1.0}};
  p.constraint_names = {"never"};
  p.evaluate = [](const std::vector<double>& v) {
    return OptValues{v[0] + v[1], {1.0 + v[0]}};  // infeasible everywhere: least violation wins
  };
  const OptResult r = optimise(p, {stage("GN_ORIG_DIRECT_L", 25)}, 1);
  EXPECT_LE(r.evaluations, 25);
  EXPECT_FALSE(r.feasible);
  for (const OptEvaluation& e : r.history) {
    EXPECT_FALSE(e.best_feasible.has_value());
    EXPECT_GE(e.x[0], r.x[0]);
  }
}

}  // namespace
}  // namespace pkmlab
