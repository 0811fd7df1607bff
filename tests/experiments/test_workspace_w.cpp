// pkmlab workspace-w (experiments/studies/workspace_w*.hpp): the controller model cases, the
// static error's minimiser and the place of w* on constructed cases; the static part's
// affinity in w and its limit case on closed loops; the configuration reader.
#include <gtest/gtest.h>

#include <string>

#include "core/trajectories/hold.hpp"
#include "experiments/config/controllers.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/scenario.hpp"
#include "experiments/studies/workspace_w.hpp"
#include "experiments/studies/workspace_w_analysis.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

using testing::source_dir;

TEST(WorkspaceWAnalysis, AffineMinimiserMatchesAScan) {
  const Vec3 a(1.0, -1.0, 0.2), b(-1.0, 3.0, 0.1);
  const AffineMinimum m = minimise_affine_max_abs(a, b);
  // |1 - w| = |3 w - 1| at w = 1/2, where both are 1/2 (and |0.2 + 0.1 w| = 0.25 below).
  EXPECT_NEAR(m.w, 0.5, 1e-12);
  EXPECT_NEAR(m.value, 0.5, 1e-12);
  for (int k = -300; k <= 300; ++k) {
    const double w = 0.01 * k;
    EXPECT_GE((a + b * w).cwiseAbs().maxCoeff(), m.value - 1e-12) << w;
  }
  // One component: its zero, wherever it lies (here outside [0, 1]).
  const AffineMinimum one = minimise_affine_max_abs(Vec3(1.9, 0, 0), Vec3(-1.0, 0, 0));
  EXPECT_NEAR(one.w, 1.9, 1e-12);
  EXPECT_NEAR(one.value, 0.0, 1e-12);
  // Constant: w = 0.
  const AffineMinimum flat = minimise_affine_max_abs(Vec3(0.3, -0.1, 0), Vec3::Zero());
  EXPECT_EQ(flat.w, 0.0);
  EXPECT_NEAR(flat.value, 0.3, 1e-15);
}

TEST(WorkspaceWAnalysis, ClassifiesInteriorAndBounds) {
  std::vector<double> grid, bowl, rising, falling;
  for (int j = 0; j <= 10; ++j) {
    const double w = 0.1 * j;
    grid.push_back(w);
    bowl.push_back((w - 0.4) * (w - 0.4));
    rising.push_back(1.0 + 2.0 * w);
    falling.push_back(2.0 - w);
  }
  const OptimumClass in = classify_optimum(grid, bowl, 0.4, 1e-3);
  EXPECT_EQ(in.place, OptimumPlace::Interior);
  EXPECT_LT(in.slope_low, 0.0);
  EXPECT_GT(in.slope_high, 0.0);
  const OptimumClass lo = classify_optimum(grid, rising, 0.0, 1e-3);
  EXPECT_EQ(lo.place, OptimumPlace::LowerBound);
  EXPECT_NEAR(lo.slope_low, 2.0, 1e-12);
  const OptimumClass hi = classify_optimum(grid, falling, 1.0 - 1e-4, 1e-3);
  EXPECT_EQ(hi.place, OptimumPlace::UpperBound);
  EXPECT_NEAR(hi.slope_high, -1.0, 1e-12);
  // The reasons follow the numbers.
  const std::string r = optimum_reason(hi, 1.0, 1.9);
  EXPECT_NE(r.find("upper bound"), std::string::npos) << r;
  EXPECT_NE(r.find("still falls"), std::string::npos) << r;
  EXPECT_NE(r.find("1.900 lies outside [0, 1]"), std::string::npos) << r;
  const std::string ri = optimum_reason(in, 0.4, 0.45);
  EXPECT_NE(ri.find("interior"), std::string::npos) << ri;
  EXPECT_NE(ri.find("0.450 lies inside [0, 1]"), std::string::npos) << ri;
  EXPECT_THROW(classify_optimum({0.0}, {1.0}, 0.0, 1e-3), Error);
}

TEST(WorkspaceWAnalysis, ModelCasesDrawBothDirectionsDeterministically) {
  const MachineConfig mc = parse_machine_config("[machine]\ntype = \"delta\"\n", "delta");
  const Machine& m = *mc.machine;
  const std::vector<ModelCase> cases = make_model_cases(m, {1.0, 0.8}, 12, 0.2, 7);
  ASSERT_EQ(cases.size(), 14u);
  EXPECT_TRUE(cases[0].uniform);
  EXPECT_EQ(cases[0].key, "x1");
  EXPECT_EQ(case_model(m, cases[0])->parameters().values(), m.parameters().values());
  bool above = false, below = false;
  for (std::size_t k = 2; k < cases.size(); ++k) {
    const ModelCase& c = cases[k];
    EXPECT_FALSE(c.uniform);
    double f_arm = 0;
    for (const auto& [name, f] : c.factors) {
      EXPECT_GE(f, 0.8);
      EXPECT_LT(f, 1.2);
      above = above || f > 1.0;
      below = below || f < 1.0;
      if (name == "masses.m_arm") f_arm = f;
    }
    for (const auto& [name, f] : c.factors)  // the arm's inertia scales with its mass
      if (name == "arm.inertia") {
        EXPECT_EQ(f, f_arm);
      }
    const MachinePtr model = case_model(m, c);
    EXPECT_NE(model->parameters()["masses.m_platform"], m.parameters()["masses.m_platform"]);
  }
  EXPECT_TRUE(above && below);
  const std::vector<ModelCase> again = make_model_cases(m, {1.0, 0.8}, 12, 0.2, 7);
  for (std::size_t k = 0; k < cases.size(); ++k) EXPECT_EQ(again[k].factors, cases[k].factors);
  const std::vector<ModelCase> other = make_model_cases(m, {}, 1, 0.2, 8);
  EXPECT_NE(other[0].factors, cases[2].factors);
}

// The equilibrium error (m) of PBRC holding `p` with its model's masses x factor at w.
Vec3 hold_error(const std::string& plant, const Vec3& offset, double factor, double w) {
  const TomlTable root = TomlTable::parse(
      "[simulation]\nplant = \"" + plant +
          "\"\nt_end = 0.5\n[metrics]\nforced_response_lead_s = 10.0\nforced_response_decay = "
          "1e-6\n[controller]\ntype = \"pbrc\"\nK = 150.0\nLambda = 200.0\nd = 1.17\neps = 0.5\n",
      "hold");
  const SimulationConfig cfg = read_simulation_config(root);
  const Scenario sc(cfg,
                    std::make_unique<HoldTrajectory>(cfg.machine.machine->home() + offset, 0.5));
  ControllerContext c = sc.context(factor);
  c.model = c.model->with_parameter("model.mass_factor_w", w);
  const auto ctl =
      build_controller(root.sub("controller"), read_controller(root.sub("controller")), c);
  ClosedLoopSimulator sim;
  const TrackingOutcome o = sc.track(sim, *ctl);
  EXPECT_TRUE(o.ok()) << o.failure_message();
  return o.forced->samples.back().e;
}

TEST(WorkspaceWStatic, HoldErrorIsAffineInW) {
  // The 3-PRC's prototype, masses exact and x 0.8: the hold at w = 1/2 against the midpoint.
  for (double factor : {1.0, 0.8}) {
    const Vec3 off(0.04, -0.02, 0.0);
    const Vec3 e0 = hold_error("rigid", off, factor, 0.0),
               e1 = hold_error("rigid", off, factor, 1.0);
    const Vec3 eh = hold_error("rigid", off, factor, 0.5);
    const double span = (e1 - e0).cwiseAbs().maxCoeff();
    EXPECT_GT(span, 1e-7) << factor;
    EXPECT_LT((eh - 0.5 * (e0 + e1)).cwiseAbs().maxCoeff(), 1e-3 * span) << factor;
  }
}

TEST(WorkspaceWStatic, VanishesAtTheTrueWOnTheSimplifiedPlant) {
  // The simplified plant is the model at its own w (0.58): with the masses exact, the hold's
  // error vanishes there, and the affine fit from w = 0 and 1 puts its minimiser there.
  const Vec3 off(-0.04, -0.02, 0.0);
  const Vec3 e0 = hold_error("simplified", off, 1.0, 0.0);
  const Vec3 e1 = hold_error("simplified", off, 1.0, 1.0);
  const Vec3 et = hold_error("simplified", off, 1.0, 0.58);
  EXPECT_LT(et.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT((e1 - e0).cwiseAbs().maxCoeff(), 1e-6);
  const AffineMinimum m = minimise_affine_max_abs(e0, e1 - e0);
  EXPECT_NEAR(m.w, 0.58, 1e-3);
}

TEST(WorkspaceWConfig, ReadsTheShippedFilesAndNamesBadKeys) {
  for (const char* f : {"workspace_w", "delta_workspace_w"}) {
    const TomlTable root =
        TomlTable::load(source_dir() + "/experiments/configs/" + std::string(f) + ".toml");
    const WorkspaceWConfig c = read_workspace_w_config(root);
    EXPECT_EQ(c.factors.front(), 1.0) << f;  // the primary case: masses exact
    EXPECT_GT(c.draws, 0) << f;
    EXPECT_EQ(c.circles.size() % c.speeds.size(), 0u) << f;
    EXPECT_GE(c.speeds.size(), 2u) << f;
  }
  const std::string base =
      "[controller]\ntype = \"pbrc\"\n[workspace]\nspeeds_m_s = [0.1]\noffsets_y = [-0.02]\n";
  const auto refused = [&](const std::string& extra, const std::string& key) {
    try {
      (void)read_workspace_w_config(TomlTable::parse(base + extra, "w"));
      ADD_FAILURE() << "accepted: " << extra;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused("[cases]\nfactors = [1.0, -0.5]\n", "cases.factors");
  refused("[cases]\nspread = 1.5\n", "cases.spread");
  refused("[cases]\nbogus = 1\n", "cases.bogus");
  refused("[cases]\nfactors = []\n", "cases.factors");
  refused("[fig15]\npoints = 1\n", "fig15.points");
  EXPECT_NO_THROW((void)read_workspace_w_config(TomlTable::parse(base, "w")));
  // A circle that leaves the workspace names the radius.
  try {
    (void)read_workspace_w_config(TomlTable::parse(
        "[controller]\ntype = \"pbrc\"\n[workspace]\nspeeds_m_s = [0.1]\nradius_m = 0.5\n", "w"));
    ADD_FAILURE() << "a 0.5 m circle accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("radius_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pkmlab
