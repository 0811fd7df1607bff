// The gain optimisation: the bandwidth rules against closed forms, the constraints at the
// optimum, an improvement on the paper's IDC gains, the explanation when the paper's gains break
// the limits (PBRC), reproducibility, and refused parameters. Small budgets, short forced lead.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/controllers/ridc.hpp"
#include "core/machines/prc3/simplified_model.hpp"
#include "experiments/studies/gains.hpp"
#include "solvers/optimise.hpp"
#include "tests/core/fixtures.hpp"

namespace pkmlab {
namespace {

SimulationConfig fast_config() {
  SimulationConfig cfg;
  cfg.forced_lead_s = 3.0;  // the test loops' transients die within it (rates >= 5 1/s)
  return cfg;
}

GainStudy::Section idc_section() {
  return {{"type", "\"idc\""}, {"omega_n_hz", "3.0"}, {"zeta", "1.0"}};
}

GainStudy::Section pbrc_section() {
  return {{"type", "\"pbrc\""}, {"K", "150.0"}, {"Lambda", "200.0"}, {"d", "1.17"}, {"eps", "0.5"}};
}

ControllerModel nominal(const Geometry& g) {
  ControllerModel cm;
  cm.geom = &g;
  cm.model.masses = Masses{}.scaled(0.8);
  return cm;
}

// IDC: omega_n for zeta <= 1 (the paper's rule), the faster real pole above.
TEST(GainOptimisation, IdcBandwidthIsItsFastestPole) {
  const Geometry g = testing::paper_geometry();
  const HelixTrajectory traj(g.h0());
  const ControllerModel cm = nominal(g);
  for (double zeta : {0.3, 0.7, 1.0, 2.0}) {
    IdcGains gains;
    gains.omega_n = 2 * kPi * 2.5;
    gains.zeta = zeta;
    const InverseDynamicsController c(cm, gains);
    const double expected = zeta <= 1 ? 2.5 : 2.5 * (zeta + std::sqrt(zeta * zeta - 1.0));
    EXPECT_NEAR(loop_bandwidth_hz(c, cm, traj, 2.0, 11), expected, 1e-12) << "zeta " << zeta;
  }
}

// PBRC without its robust term (d = 0): the poles are -Lambda and those of M^-1 (C + K); C is
// small along Eq. 21, so the bandwidth is max(Lambda, K / min_t lambda_min(M)) to within a few
// percent (M from the controller's model, computed here on its own).
TEST(GainOptimisation, PbrcBandwidthWithoutRobustTermIsLambdaOrKOverM) {
  const Geometry g = testing::paper_geometry();
  const HelixTrajectory traj(g.h0());
  const ControllerModel cm = nominal(g);
  double m_min = INFINITY;
  for (int k = 0; k <= 100; ++k) {
    const TrajectoryPoint pt = traj.sample(0.02 * k);
    KinematicState s;
    compute_kinematics(g, pt.p, s);
    TaskSpaceDynamics d;
    task_space_dynamics(g, cm.model, s, pt.v, d);
    m_min = std::min(m_min, Eigen::SelfAdjointEigenSolver<Mat3>(d.M).eigenvalues().minCoeff());
  }
  for (const auto& [K, L] :
       {std::pair{60.0, 10.0}, std::pair{300.0, 15.0}, std::pair{20.0, 30.0}}) {
    PbrcParams p;
    p.K = K;
    p.Lambda = L;
    p.d = 0.0;
    const PassivityBasedRobustController c(cm, p);
    const double expected = std::max(L, K / m_min) / (2 * kPi);
    EXPECT_NEAR(loop_bandwidth_hz(c, cm, traj, 2.0, 101) / expected, 1.0, 0.03)
        << "K " << K << ", Lambda " << L;
  }
  // The robust term in its boundary layer adds gain: the paper's d = 1.17, eps = 0.5 raise it.
  PbrcParams p;
  p.Lambda = 10.0;
  const double with_d = loop_bandwidth_hz(PassivityBasedRobustController(cm, p), cm, traj, 2.0, 51);
  p.d = 0.0;
  EXPECT_GT(with_d, loop_bandwidth_hz(PassivityBasedRobustController(cm, p), cm, traj, 2.0, 51));
}

// From the paper's IDC gains, the constrained search ends feasible (bandwidth and force within
// their limits at the optimum, recomputed here from its controller) and better than the paper's.
TEST(GainOptimisation, IdcOptimumIsFeasibleAndImprovesOnThePaper) {
  MachineLimits lim;
  GainStudy study(fast_config(), idc_section(), "controllers.idc", 0.8,
                  {{"omega_n_hz", 0.5, 6.0, false}, {"zeta", 0.3, 3.0, false}}, GainObjective{},
                  lim);
  EXPECT_TRUE(study.feasible(study.reference()));
  EXPECT_NEAR(study.reference().objective, 1.1, 1e-15);
  EXPECT_NEAR(study.reference().bandwidth_hz, 3.0, 1e-12);
  OptStage local = make_stage("LN_COBYLA", 25, 1e-4, 0.05);
  local.x0 = std::vector<double>{3.0, 1.0};
  OptProblem problem = study.problem();
  const OptResult r = optimise(problem, {make_stage("GN_ORIG_DIRECT_L", 12), local}, 1);
  ASSERT_TRUE(r.feasible);
  const GainEvaluation& best = study.evaluations().at(r.best_index - 1);
  EXPECT_TRUE(best.ok);
  EXPECT_LE(best.peak_force_N, lim.force_limit_N);
  const auto c = study.make(r.x);
  const Geometry g = testing::paper_geometry();
  const HelixTrajectory traj(g.h0());
  EXPECT_LE(loop_bandwidth_hz(*c, nominal(g), traj, 2.0, 11), 3.0 * (1 + lim.constraint_tol));
  EXPECT_LT(best.objective, study.reference().objective);
  EXPECT_NE(study.verdict(best).find("improves on the paper's gains"), std::string::npos)
      << study.verdict(best);
  EXPECT_EQ(static_cast<int>(study.evaluations().size()), r.evaluations);
}

// The paper's PBRC gains break the bandwidth limit: the study says so and why, with numbers.
TEST(GainOptimisation, PaperPbrcGainsBreakTheBandwidthAndTheVerdictSaysSo) {
  GainStudy study(fast_config(), pbrc_section(), "controllers.pbrc", 0.8,
                  {{"K", 5.0, 500.0, true},
                   {"Lambda", 1.0, 100.0, true},
                   {"d", 0.0, 3.0, false},
                   {"eps", 0.01, 5.0, true}},
                  GainObjective{}, MachineLimits{});
  EXPECT_FALSE(study.feasible(study.reference()));
  EXPECT_GT(study.reference().bandwidth_hz, 3.0);
  // Gains near the constrained optimum: Lambda and K / m near 2 pi 3 Hz, a weak robust term.
  GainEvaluation e = study.evaluate(std::vector<double>{60.0, 18.0, 0.5, 1.7});
  ASSERT_TRUE(study.feasible(e)) << e.bandwidth_hz;
  const std::string v = study.verdict(e);
  EXPECT_NE(v.find("violate the machine's limits"), std::string::npos) << v;
  EXPECT_NE(v.find("loop bandwidth"), std::string::npos) << v;
}

TEST(GainOptimisation, SameSeedSameHistory) {
  auto run = [] {
    GainStudy study(fast_config(), idc_section(), "controllers.idc", 0.8,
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
  const GainStudy::Section ridc = {{"type", "\"ridc\""},
                                   {"bounds", "\"paper1\""},
                                   {"eps", "0.2"},
                                   {"omega_n_hz", "3.0"},
                                   {"zeta", "1.0"}};
  const std::vector<GainParameter> params = {{"omega_n_hz", 0.5, 6.0, false},
                                             {"zeta", 0.3, 3.0, false},
                                             {"M_M", 0.01, 3.0, true},
                                             {"eps", 0.01, 2.0, true}};
  GainStudy study(fast_config(), ridc, "controllers.ridc1", 0.8, params, GainObjective{},
                  MachineLimits{});
  ASSERT_TRUE(study.reference_values()[2].has_value());
  EXPECT_EQ(*study.reference_values()[2], RidcBounds::paper(1).M_M);
  const std::vector<double> x = {2.718281828459045, 0.7071067811865476, 0.1234567890123, 0.0314159};
  const auto c = study.make(x);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto v = controller_parameter(*c, params[i].key);
    ASSERT_TRUE(v.has_value()) << params[i].key;
    EXPECT_NEAR(*v, x[i], 1e-15 * x[i]) << params[i].key;
  }
}

TEST(GainOptimisation, UnknownParameterKeyIsRefusedByName) {
  try {
    GainStudy study(fast_config(), pbrc_section(), "controllers.pbrc", 0.8,
                    {{"Lamda", 1.0, 100.0, true}}, GainObjective{}, MachineLimits{});
    FAIL() << "no exception";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'Lamda' cannot be optimised"), std::string::npos) << what;
    EXPECT_NE(what.find("pbrc"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace pkmlab
