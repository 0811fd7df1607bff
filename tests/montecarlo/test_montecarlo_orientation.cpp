// Monte Carlo on a machine with orientation (the hexapod): the initial rotation error drawn per
// component of the rotation vector and the loop started on it, a payload with its own inertia,
// the rows with the orientation's draws and metrics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/types.hpp"
#include "experiments/config/study.hpp"
#include "experiments/io/trials_csv.hpp"
#include "experiments/studies/montecarlo/study.hpp"
#include "solvers/tracking.hpp"

namespace pkmlab {
namespace {

// The hexapod (a task space with orientation): the initial rotation error is drawn per
// component of the rotation vector and the loop starts on it; a payload carries its own inertia;
// the rows carry the orientation's draws and metrics.
TEST(Study, AnOrientationMachineDrawsItsInitialRotationAndAPayloadWithInertia) {
  const TomlTable root = TomlTable::parse(R"(
[machine]
type = "hexapod"
[study]
name = "h"
trials = 2
seed = 5
controllers = ["pbrc"]
[metrics]
forced_response_lead_s = 3.0
[vary.payload]
distribution = "uniform"
low_kg = 1.0
high_kg = 2.0
radius_of_gyration_mm = 50.0
[vary.initial_orientation]
distribution = "normal"
sigma_deg = 0.5
[controllers.pbrc]
type = "pbrc"
K = 588.0
Lambda = 31.42
d = 3.74
)",
                                          "hexapod_study.toml");
  const StudyConfig cfg = read_study_config(root);
  Study study(root, cfg, 1);
  root.finish();
  // The components' sample moments: zero mean, sigma 0.5 deg each, independent of the position.
  const double sigma = 0.5 * kPi / 180.0;
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const TrialDraw d = study.draw(cfg.seed, k);
    ASSERT_EQ(d.initial_offset.size(), 6);
    EXPECT_EQ(d.initial_offset.head(3).norm(), 0.0);  // no [vary.initial_position]
    for (int i = 0; i < 3; ++i) {
      sum[i] += d.initial_offset(3 + i);
      sq[i] += d.initial_offset(3 + i) * d.initial_offset(3 + i);
    }
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(sum[i] / n), 4.0 * sigma / std::sqrt(n)) << i;
    EXPECT_NEAR(std::sqrt(sq[i] / n), sigma, 0.05 * sigma) << i;
  }
  const TrialDraw d = study.draw(cfg.seed, 1);
  const MachinePtr truth = study.true_machine(d);
  for (const char* I : {"inertia.platform_ixx", "inertia.platform_iyy", "inertia.platform_izz"})
    EXPECT_DOUBLE_EQ(truth->parameters()[I], d.parameters[I] + d.payload_kg * 0.05 * 0.05) << I;
  // The loop starts on the drawn rotation: |e_rot(0)| is the rotation vector's length.
  TrackingOutcome keep;
  const TrialOutcome o = study.run(0, 0, d, &keep);
  ASSERT_TRUE(o.ok) << o.message;
  ASSERT_TRUE(o.metrics->rotation.has_value());
  EXPECT_NEAR(keep.run.samples.front().e.tail(3).norm(), d.initial_offset.tail(3).norm(), 1e-12);
  EXPECT_GE(o.metrics->rotation->e_max_run, d.initial_offset.tail(3).norm() / std::sqrt(3.0));
  const std::string row = trial_csv_row(d, "pbrc", o);
  EXPECT_EQ(std::count(row.begin(), row.end(), ',') + 1,
            static_cast<long>(study.csv_columns().size()));
}

}  // namespace
}  // namespace pkmlab
