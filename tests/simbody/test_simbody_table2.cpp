// Table 2 on the Simbody plant within 1 % of Table 2 on our rigid-body plant, for every metric:
// the paper's experiment (experiments/configs/table2.toml) run through the configuration path
// that `pkmlab table2 --plant simbody` uses (Scenario: make_plant, the controllers' model,
// make_controller, run_tracking).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "experiments/config/simulation.hpp"
#include "experiments/scenario.hpp"
#include "solvers/tracking.hpp"
#include "tests/support/files.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::source_dir;

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Every row of [table2] rows (the paper's four, RIDC with computed bounds, the PD baseline) at
// every factor of [table2] uncertainty_factors (x 0.8 and x 1.2): 12 closed loops per plant, each
// with its forced response; about 5 s in Release.
TEST(Table2OnBothPlants, EveryMetricWithinOnePercent) {
  const TomlTable root = TomlTable::load(source_dir() + "/experiments/configs/table2.toml");
  SimulationConfig cfg = read_simulation_config(root);
  const TomlTable t2 = root.sub("table2");
  const std::vector<std::string> rows = t2.string_list("rows");
  const std::vector<double> factors = t2.number_list("uncertainty_factors");
  cfg.plant = "rigid";
  const Scenario rigid(cfg);
  cfg.plant = "simbody";
  const Scenario simbody(cfg);
  ASSERT_EQ(rigid.plant().name(), "rigid");
  ASSERT_EQ(simbody.plant().name(), "simbody");
  ClosedLoopSimulator sim;
  double worst = 0;
  for (const std::string& key : rows) {
    for (const double factor : factors) {
      const TomlTable sec = root.sub("controllers").sub(key);
      SCOPED_TRACE(sec.string("label", key) + " x" + std::to_string(factor));
      auto run = [&](const Scenario& sc) {
        const auto controller = sc.controller(sec, factor);
        return sc.track(sim, *controller);
      };
      const TrackingOutcome a = run(rigid), b = run(simbody);
      ASSERT_TRUE(a.ok()) << a.failure_message();
      ASSERT_TRUE(b.ok()) << b.failure_message();
      const Table2Metrics &ma = *a.metrics, &mb = *b.metrics;
      ASSERT_EQ(ma.t_s.has_value(), mb.t_s.has_value());
      if (ma.t_s) {
        EXPECT_LE(rel(*mb.t_s, *ma.t_s), 0.01) << *mb.t_s << " s vs " << *ma.t_s << " s";
        worst = std::max(worst, rel(*mb.t_s, *ma.t_s));
      }
      EXPECT_LE(rel(mb.e_max, ma.e_max), 0.01);
      EXPECT_LE(rel(mb.e_tol, ma.e_tol), 0.01);
      EXPECT_LE(rel(mb.edot_max, ma.edot_max), 0.01);
      EXPECT_LE(rel(mb.edot_tol, ma.edot_tol), 0.01);
      worst = std::max({worst, rel(mb.e_max, ma.e_max), rel(mb.e_tol, ma.e_tol),
                        rel(mb.edot_max, ma.edot_max), rel(mb.edot_tol, ma.edot_tol)});
    }
  }
  root.finish();
  RecordProperty("max_relative_difference", testing::sci(worst));  // observed ~1e-5 (PBRC)
}

}  // namespace
}  // namespace pkmlab
