// Issue 22, the convergence check (experiments/studies/convergence.hpp) on outcomes written out
// here: changes within every limit are converged; a change beyond one (1 um, 1 % or 0.01 mm/s,
// one output sample) is metrics_moved; a limit cycle at either tolerance is not converged
// whatever its figures; a loop settled at one tolerance only is named so, and no infinity or
// NaN reaches the summary, convergence.md or convergence.json.
#include <gtest/gtest.h>

#include <string>

#include "experiments/studies/convergence.hpp"

namespace pkmlab {
namespace {

TrackingOutcome outcome(double e_max, double edot_max, std::optional<double> t_s,
                        Verdict v = Verdict::Stable) {
  TrackingOutcome o;
  o.run.ok = true;
  o.forced.emplace();
  o.forced->ok = true;
  Table2Metrics m;
  m.e_max = e_max;
  m.e_tol = 2.0 * e_max;
  m.edot_max = edot_max;
  m.edot_tol = 2.0 * edot_max;
  m.t_s = t_s;
  o.metrics = m;
  o.stability.verdict = v;
  return o;
}

const ConvergenceLimits kLimits;
constexpr double kRate = 1000.0;  // output samples per second

TEST(Convergence, WithinEveryLimitIsConverged) {
  // 0.4 um (e_tol 0.8 um), 0.9 % of edot, one sample of t_s.
  const auto r = compare_convergence(outcome(5e-3, 0.04, 0.300),
                                     outcome(5e-3 + 4e-7, 0.04 * 1.009, 0.301), kRate, kLimits);
  EXPECT_TRUE(r.converged) << r.summary;
  EXPECT_EQ(r.status, "converged");
  ASSERT_EQ(r.changes.size(), 5u);
  for (const MetricChange& c : r.changes) EXPECT_TRUE(c.within) << c.name;
}

TEST(Convergence, EachLimitExceededAloneMovesTheMetrics) {
  struct Case {
    const char* name;
    TrackingOutcome tight;
  };
  const Case cases[] = {
      {"e_max by 1.2 um", outcome(5e-3 + 1.2e-6, 0.04, 0.300)},
      {"edot by 1.1 %", outcome(5e-3, 0.04 * 1.011, 0.300)},
      {"t_s by two samples", outcome(5e-3, 0.04, 0.302)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto r = compare_convergence(outcome(5e-3, 0.04, 0.300), c.tight, kRate, kLimits);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.status, "metrics_moved") << r.summary;
  }
  // The floor: a slow loop's edot of 0.3 mm/s (edot_tol 0.6 mm/s) may move by 1.5 %, within
  // 0.01 mm/s.
  const auto slow = compare_convergence(outcome(5e-3, 3e-4, 0.3), outcome(5e-3, 3e-4 + 4.5e-6, 0.3),
                                        kRate, kLimits);
  EXPECT_TRUE(slow.converged) << slow.summary;
}

TEST(Convergence, ALimitCycleIsNotConvergedWhateverItsFigures) {
  const auto r =
      compare_convergence(outcome(5e-3, 0.04, std::nullopt, Verdict::LimitCycle),
                          outcome(5e-3, 0.04, std::nullopt, Verdict::LimitCycle), kRate, kLimits);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, "limit_cycle");
  const auto once = compare_convergence(
      outcome(5e-3, 0.04, 0.3), outcome(5e-3, 0.04, 0.3, Verdict::LimitCycle), kRate, kLimits);
  EXPECT_EQ(once.status, "limit_cycle");
}

TEST(Convergence, SettledAtOneToleranceOnlyIsNamedWithoutInfinityOrNaN) {
  const auto r = compare_convergence(outcome(5e-3, 0.04, 1.915), outcome(5e-3, 0.04, std::nullopt),
                                     kRate, kLimits);
  EXPECT_EQ(r.status, "metrics_moved");
  EXPECT_NE(r.summary.find("settled at one tolerance only"), std::string::npos) << r.summary;
  const std::vector<ConvergenceRow> rows{
      {"PBRC", "1.2", nlohmann::json{{"uncertainty_factor", 1.2}}, r}};
  const std::string md = convergence_markdown(rows, "factor", SimulationOptions{}, kLimits);
  const std::string js = convergence_rows_json(rows).dump();
  for (const std::string& text : {r.summary, md, js}) {
    EXPECT_EQ(text.find("inf"), std::string::npos) << text;
    EXPECT_EQ(text.find("nan"), std::string::npos) << text;
  }
  EXPECT_NE(md.find("1.915 s"), std::string::npos) << md;
}

}  // namespace
}  // namespace pkmlab
