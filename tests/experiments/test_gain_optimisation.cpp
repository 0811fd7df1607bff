// The gain optimisation: the constraints at the optimum, an improvement on the paper's IDC
// gains, the explanation when the paper's gains break the limits (PBRC), reproducibility, and
// refused parameters. Small budgets, short forced lead. (The controllers' bandwidth rules
// themselves: tests/core/test_controller_bandwidth.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/controllers/ridc.hpp"
#include "core/machines/prc3/helix.hpp"
#include "experiments/config/controllers.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/studies/gains.hpp"
#include "solvers/optimise.hpp"
#include "tests/support/fixtures.hpp"

namespace pkmlab {
namespace {

// The paper's machine and experiment (every key at its default), with a short forced lead.
SimulationConfig fast_config() {
  SimulationConfig cfg = read_simulation_config(TomlTable::parse("", "fast.toml"));
  cfg.forced_lead_s = 3.0;  // the test loops' transients die within it (rates >= 5 1/s)
  return cfg;
}

// [controllers.<name>] with the keys and values (TOML text) given.
TomlTable section(const std::string& name,
                  const std::vector<std::pair<std::string, std::string>>& keys) {
  std::string text = "[controllers." + name + "]\n";
  for (const auto& [k, v] : keys) text += k + " = " + v + "\n";
  return TomlTable::parse(text, name + ".toml").sub("controllers").sub(name);
}

TomlTable idc_section() {
  return section("idc", {{"type", "\"idc\""}, {"omega_n_hz", "3.0"}, {"zeta", "1.0"}});
}

TomlTable pbrc_section() {
  return section(
      "pbrc",
      {{"type", "\"pbrc\""}, {"K", "150.0"}, {"Lambda", "200.0"}, {"d", "1.17"}, {"eps", "0.5"}});
}

// From the paper's IDC gains, the constrained search ends feasible (bandwidth and force within
// their limits at the optimum, recomputed here from its controller) and better than the paper's.
TEST(GainOptimisation, IdcOptimumIsFeasibleAndImprovesOnThePaper) {
  MachineLimits lim;
  GainStudy study(fast_config(), idc_section(), 0.8,
                  {{"omega_n_hz", 0.5, 6.0, false}, {"zeta", 0.3, 3.0, false}}, GainObjective{},
                  lim);
  EXPECT_TRUE(study.feasible(study.reference()));
  EXPECT_NEAR(study.reference().objective, 1.1, 1e-15);
  EXPECT_NEAR(study.reference().bandwidth_hz.value(), 3.0, 1e-12);
  OptStage local = make_stage("LN_COBYLA", 25, 1e-4, 0.05);
  local.x0 = std::vector<double>{3.0, 1.0};
  OptProblem problem = study.problem();
  const OptResult r = optimise(problem, {make_stage("GN_ORIG_DIRECT_L", 12), local}, 1);
  ASSERT_TRUE(r.feasible);
  const GainEvaluation& best = study.evaluations().at(r.best_index - 1);
  EXPECT_TRUE(best.ok);
  EXPECT_LE(best.peak_force_N, lim.force_limit_N);
  const auto c = study.make(r.x);
  const HelixTrajectory traj(testing::paper_geometry().h0());
  EXPECT_LE(c->bandwidth_hz(BandwidthContext{&traj, 2.0, 11}).value(),
            3.0 * (1 + lim.constraint_tol));
  EXPECT_LT(best.objective, study.reference().objective);
  EXPECT_NE(study.verdict(best).find("improves on the paper's gains"), std::string::npos)
      << study.verdict(best);
  EXPECT_EQ(static_cast<int>(study.evaluations().size()), r.evaluations);
}

// The paper's PBRC gains break the bandwidth limit: the study says so and why, with numbers.
TEST(GainOptimisation, PaperPbrcGainsBreakTheBandwidthAndTheVerdictSaysSo) {
  GainStudy study(fast_config(), pbrc_section(), 0.8,
                  {{"K", 5.0, 500.0, true},
                   {"Lambda", 1.0, 100.0, true},
                   {"d", 0.0, 3.0, false},
                   {"eps", 0.01, 5.0, true}},
                  GainObjective{}, MachineLimits{});
  EXPECT_FALSE(study.feasible(study.reference()));
  EXPECT_GT(study.reference().bandwidth_hz.value(), 3.0);
  // Gains near the constrained optimum: Lambda and K / m near 2 pi 3 Hz, a weak robust term.
  GainEvaluation e = study.evaluate(std::vector<double>{60.0, 18.0, 0.5, 1.7});
  ASSERT_TRUE(study.feasible(e)) << e.bandwidth_hz.value_or(NAN);
  const std::string v = study.verdict(e);
  EXPECT_NE(v.find("violate the machine's limits"), std::string::npos) << v;
  EXPECT_NE(v.find("loop bandwidth"), std::string::npos) << v;
}

TEST(GainOptimisation, SameSeedSameHistory) {
  auto run = [] {
    GainStudy study(fast_config(), idc_section(), 0.8,
                    {{"omega_n_hz", 0.5, 6.0, false}, {"zeta", 0.3, 3.0, false}}, GainObjective{},
                    MachineLimits{});
    OptProblem p = study.problem();
    return optimise(p, {make_stage("GN_ORIG_DIRECT_L", 8), make_stage("LN_COBYLA", 8)}, 5);
  };
  const OptResult a = run(), b = run();
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t k = 0; k < a.history.size(); ++k) {
    EXPECT_EQ(a.history[k].x, b.history[k].x);
    EXPECT_EQ(a.history[k].objective, b.history[k].objective);
    EXPECT_EQ(a.history[k].constraints, b.history[k].constraints);
  }
}

// The parameters reach the controller exactly (the TOML round trip of the section), and the
// paper's values of keys that a section leaves to a preset are read back from the controller.
TEST(GainOptimisation, ParametersReachTheControllerExactly) {
  const TomlTable ridc = section("ridc1", {{"type", "\"ridc\""},
                                           {"bounds", "\"paper1\""},
                                           {"eps", "0.2"},
                                           {"omega_n_hz", "3.0"},
                                           {"zeta", "1.0"}});
  const std::vector<GainParameter> params = {{"omega_n_hz", 0.5, 6.0, false},
                                             {"zeta", 0.3, 3.0, false},
                                             {"M_M", 0.01, 3.0, true},
                                             {"eps", 0.01, 2.0, true}};
  GainStudy study(fast_config(), ridc, 0.8, params, GainObjective{}, MachineLimits{});
  ASSERT_TRUE(study.reference_values()[2].has_value());
  EXPECT_EQ(*study.reference_values()[2], RidcBounds::paper(1).M_M);
  const std::vector<double> x = {2.718281828459045, 0.7071067811865476, 0.1234567890123, 0.0314159};
  const auto c = study.make(x);
  const ControllerSpec spec = read_controller(ridc);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto v = spec.effective(*c, params[i].key);  // what the built controller uses
    ASSERT_TRUE(v.has_value()) << params[i].key;
    EXPECT_NEAR(*v, x[i], 1e-15 * x[i]) << params[i].key;
  }
}

TEST(GainOptimisation, UnknownParameterKeyIsRefusedByName) {
  try {
    GainStudy study(fast_config(), pbrc_section(), 0.8, {{"Lamda", 1.0, 100.0, true}},
                    GainObjective{}, MachineLimits{});
    FAIL() << "no exception";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'controllers.pbrc.Lamda' cannot be optimised"), std::string::npos) << what;
    EXPECT_NE(what.find("pbrc"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace pkmlab
