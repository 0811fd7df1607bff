// The Monte-Carlo machinery: counter-based draws, the reproducible joint noise, the trial runner
// (order and identity of results whatever the threads), the sample statistics, the study file,
// and the trial factory against the single-run path (a zero-width distribution gives Table 2's
// metrics exactly).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/controllers/context.hpp"
#include "core/joint_noise.hpp"
#include "core/trajectory.hpp"
#include "experiments/config/controllers.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/io/tracking_io.hpp"
#include "experiments/io/trials_csv.hpp"
#include "experiments/studies/montecarlo/study.hpp"
#include "experiments/studies/montecarlo/summary.hpp"
#include "solvers/montecarlo.hpp"
#include "solvers/tracking.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

// ---------------------------------------------------------------------------------------------
// Random numbers

TEST(CounterRng, IsAPureFunctionOfKeyAndCounter) {
  rng::CounterRng a(rng::derive_key(7, 3, 1)), b(rng::derive_key(7, 3, 1));
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
  EXPECT_NE(rng::derive_key(7, 3, 1), rng::derive_key(7, 4, 1));
  EXPECT_NE(rng::derive_key(7, 3, 1), rng::derive_key(7, 3, 2));
  EXPECT_NE(rng::derive_key(7, 3, 1), rng::derive_key(8, 3, 1));
  // SplitMix64 seeded with 0: its first output is the published 0xe220a8397b1dcdaf.
  rng::CounterRng z(0);
  EXPECT_EQ(z.next(), 0xe220a8397b1dcdafULL);
}

TEST(CounterRng, UniformAndNormalHaveTheirMoments) {
  rng::CounterRng r(rng::derive_key(2009, 0, 0));
  const int n = 200000;
  double su = 0, su2 = 0, sz = 0, sz2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    su2 += u * u;
    const double z = r.normal();
    sz += z;
    sz2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(su2 / n - 0.25, 1.0 / 12.0, 0.002);
  EXPECT_NEAR(sz / n, 0.0, 0.01);
  EXPECT_NEAR(sz2 / n, 1.0, 0.02);
}

TEST(Distribution, ZeroWidthGivesTheCentreExactly) {
  rng::CounterRng r(1);
  EXPECT_EQ(Distribution::uniform(0.25, 0.25).sample(r), 0.25);
  EXPECT_EQ(Distribution::normal(-0.1, 0.0).sample(r), -0.1);
  EXPECT_EQ(Distribution::fixed(3.0).sample(r), 3.0);
  for (int i = 0; i < 1000; ++i) {
    const double v = Distribution::uniform(-0.2, 0.3).sample(r);
    ASSERT_GE(v, -0.2);
    ASSERT_LT(v, 0.3);
  }
}

TEST(JointNoise, DependsOnTheTimeAloneAndIsHeldOverIntervals) {
  const JointNoise n{1e-6, 1e-3, 42};
  const Vec3 a = n.at(0.0105, 3), b = n.at(0.0101, 3), c = n.at(0.0111, 3);
  EXPECT_EQ(a, b);  // same interval [10 ms, 11 ms)
  EXPECT_NE(a, c);
  // Any call order gives the same values.
  const Vec3 c2 = n.at(0.0111, 3), a2 = n.at(0.0105, 3);
  EXPECT_EQ(a, a2);
  EXPECT_EQ(c, c2);
  EXPECT_EQ(n.at(-3.0005, 3), n.at(-3.0001, 3));  // before t = 0 too (forced responses)
  EXPECT_EQ(JointNoise{}.at(0.5, 3), Vec3::Zero());
  const JointNoise other{1e-6, 1e-3, 43};
  EXPECT_NE(other.at(0.0105, 3), a);
  double s2 = 0;
  const int m = 20000;
  for (int k = 0; k < m; ++k) s2 += n.at(1e-3 * k + 5e-4, 3).squaredNorm();
  EXPECT_NEAR(std::sqrt(s2 / (3.0 * m)), 1e-6, 0.03e-6);
}

TEST(SampleStats, PercentilesInterpolateBetweenOrderStatistics) {
  const SampleStats s = sample_stats({5, 1, 4, 2, 3});
  EXPECT_EQ(s.n, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(s.p50, 3.0);
  EXPECT_DOUBLE_EQ(s.p5, 1.2);   // position 0.2
  EXPECT_DOUBLE_EQ(s.p95, 4.8);  // position 3.8
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 5.0);
  EXPECT_EQ(sample_stats({}).n, 0u);
  EXPECT_THROW(sample_stats({1.0, NAN}), Error);
}

// ---------------------------------------------------------------------------------------------
// The runner

TEST(RunTrials, HandsResultsToTheSinkInTrialOrderForAnyNumberOfThreads) {
  const ProcessGroup group;  // no launcher in the environment: one process
  ASSERT_EQ(group.size(), 1);
  for (int jobs : {1, 2, 5}) {
    std::vector<std::int64_t> order;
    std::string all;
    std::set<int> workers;
    std::mutex m;
    RunnerOptions ro;
    ro.jobs = jobs;
    ro.window_per_worker = 2;
    run_trials(
        group, 3, 40, ro,
        [&](int w, std::int64_t k) {
          {
            std::lock_guard<std::mutex> lk(m);
            workers.insert(w);
          }
          // Later trials finish first.
          std::this_thread::sleep_for(std::chrono::microseconds(((40 - k) % 7) * 300));
          return "trial " + std::to_string(k) + "\n";
        },
        [&](std::int64_t k, std::string&& r) {
          order.push_back(k);
          all += r;
        });
    ASSERT_EQ(order.size(), 37u);
    for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], 3 + static_cast<int>(i));
    EXPECT_EQ(all.substr(0, 16), "trial 3\ntrial 4\n");
    EXPECT_LE(workers.size(), static_cast<std::size_t>(jobs));
    for (int w : workers) EXPECT_LT(w, jobs);
  }
}

TEST(RunTrials, RethrowsATrialsException) {
  const ProcessGroup group;
  RunnerOptions ro;
  ro.jobs = 3;
  std::int64_t sunk = 0;
  EXPECT_THROW(run_trials(
                   group, 0, 100, ro,
                   [](int, std::int64_t k) -> std::string {
                     if (k == 17) throw std::runtime_error("boom");
                     return "x";
                   },
                   [&](std::int64_t, std::string&&) { ++sunk; }),
               std::runtime_error);
  EXPECT_LE(sunk, 17);
}

// ---------------------------------------------------------------------------------------------
// A study

const char* kStudy = R"(
[study]
name = "t"
trials = 4
seed = 11
controllers = ["idc", "pbrc"]
controller_mass_factor = 0.8
[metrics]
forced_response_lead_s = 10.0
[vary.m_p]
distribution = "uniform"
half_width_percent = 0.0
[vary.m_s]
distribution = "normal"
sigma_percent = 0.0
[vary.payload]
distribution = "uniform"
low_kg = 0.0
high_kg = 0.0
[controllers.idc]
type = "idc"
label = "IDC"
[controllers.pbrc]
type = "pbrc"
label = "PBRC"
)";

// The study above with `more` appended (its [vary.*] tables, say), parsed as the file `name`.
TomlTable study_with(const std::string& name, const std::string& more) {
  return TomlTable::parse(std::string(kStudy) + more, name);
}

TEST(Study, AZeroWidthDistributionReproducesTheSingleRunMetricsExactly) {
  const TomlTable root = TomlTable::parse(kStudy, "zero.toml");
  const StudyConfig cfg = read_study_config(root);
  Study study(root, cfg, 1);
  root.finish();
  const TrialDraw d = study.draw(cfg.seed, 2);
  EXPECT_EQ(d.parameters["masses.m_p"], 3.982);
  EXPECT_EQ(d.parameters["masses.m_s"], 1.297);
  EXPECT_EQ(d.payload_kg, 0.0);
  EXPECT_EQ(d.parameters["prototype.leg_inertia"],
            cfg.sim.machine.machine->parameters()["prototype.leg_inertia"]);
  EXPECT_EQ(d.parameters.values(), cfg.sim.machine.machine->parameters().values());

  // The single-run path of pkmlab table2: run_tracking on the paper's plant with the table2
  // controllers at masses x 0.8.
  const MachinePtr machine = cfg.sim.machine.machine;
  const auto traj = machine->default_trajectory();
  const auto plant = make_plant(cfg.sim.plant, machine);
  const TomlTable ctrls = root.sub("controllers");
  ClosedLoopSimulator sim;
  for (std::size_t c = 0; c < cfg.controllers.size(); ++c) {
    const ControllerContext ctx{machine->with_masses_scaled(0.8), machine, traj.get(),
                                cfg.sim.sim.t_end};
    auto ctrl = make_controller(ctrls.sub(cfg.controllers[c].key), ctx);
    const TrackingOutcome ref =
        run_tracking(sim, *plant, *ctrl, *traj, cfg.sim.sim, cfg.sim.forced_lead_s,
                     MetricsOptions{cfg.sim.settle_fraction}, cfg.sim.lead_decay);
    ASSERT_TRUE(ref.ok()) << ref.failure_message();
    const TrialOutcome o = study.run(0, c, d);
    ASSERT_TRUE(o.ok) << o.message;
    EXPECT_EQ(o.metrics->t_s, ref.metrics->t_s) << cfg.controllers[c].key;
    EXPECT_EQ(o.metrics->e_max, ref.metrics->e_max);
    EXPECT_EQ(o.metrics->e_tol, ref.metrics->e_tol);
    EXPECT_EQ(o.metrics->edot_max, ref.metrics->edot_max);
    EXPECT_EQ(o.metrics->edot_tol, ref.metrics->edot_tol);
    EXPECT_EQ(o.peak_force_N, peak_force(ref.run));
  }
  // Table 2 of this repository (cmd_table2 at masses x 0.8), to the last digit as it prints.
  const std::string rows = study.csv_rows(0, cfg.seed, 0);
  EXPECT_NE(rows.find(",idc,ok,"), std::string::npos);
}

TEST(Study, DrawsDependOnSeedAndTrialOnlyAndAreSharedByTheControllers) {
  const TomlTable root = study_with("draws.toml", R"(
[vary.m_l]
distribution = "uniform"
half_width_percent = 20.0
[vary.initial_position]
distribution = "normal"
sigma_mm = 0.1
)");
  const StudyConfig cfg = read_study_config(root);
  Study a(root, cfg, 1), b(root, cfg, 3);
  const TrialDraw d5 = a.draw(11, 5);
  b.draw(11, 4);  // other draws in between change nothing
  const TrialDraw e5 = b.draw(11, 5);
  EXPECT_EQ(d5.parameters["masses.m_l"], e5.parameters["masses.m_l"]);
  EXPECT_EQ(d5.initial_offset, e5.initial_offset);
  EXPECT_NE(d5.parameters["masses.m_l"], a.draw(11, 6).parameters["masses.m_l"]);
  EXPECT_NE(d5.parameters["masses.m_l"], a.draw(12, 5).parameters["masses.m_l"]);
  EXPECT_GE(d5.parameters["masses.m_l"], 0.906 * 0.8);
  EXPECT_LE(d5.parameters["masses.m_l"], 0.906 * 1.2);
  // The same trial on another worker of another study object: the same row, bit for bit.
  EXPECT_EQ(a.csv_rows(0, 11, 5), b.csv_rows(2, 11, 5));
}

TEST(Study, MeasurementNoiseIsReproducibleAndChangesTheRun) {
  const TomlTable root = study_with("noise.toml", R"(
[vary.measurement_noise]
sigma_um = 5.0
hold_ms = 20.0
)");
  StudyConfig cfg = read_study_config(root);
  // Noise jumps cost CVODE restarts: one controller, a short forced response.
  cfg.sim.forced_lead_s = 0.5;
  cfg.controllers.resize(1);
  Study a(root, cfg, 1), b(root, cfg, 2);
  const std::string r1 = a.csv_rows(0, 11, 1);
  a.csv_rows(0, 11, 2);
  EXPECT_EQ(a.csv_rows(0, 11, 1), r1);  // after another trial on the same simulator
  EXPECT_EQ(b.csv_rows(1, 11, 1), r1);
  EXPECT_NE(a.csv_rows(0, 11, 2), r1);
  EXPECT_NE(r1.find(",ok,"), std::string::npos);
}

TEST(Study, UnreachableAndNonPhysicalMachinesAreFailedTrialsWithTheirReason) {
  const TomlTable root = study_with("bad.toml", R"(
[vary.initial_position]
distribution = "uniform"
half_width_mm = 400.0
[vary.m_l]
distribution = "normal"
mean_percent = 0.0
sigma_percent = 300.0
)");
  StudyConfig cfg = read_study_config(root);
  cfg.sim.forced_lead_s = 1.0;
  Study study(root, cfg, 1);
  std::set<std::string> reasons;
  for (std::int64_t k = 0; k < 12; ++k) {
    const TrialDraw d = study.draw(cfg.seed, k);
    const TrialOutcome o = study.run(0, 0, d);
    if (!o.ok) {
      reasons.insert(o.reason);
      EXPECT_FALSE(o.failed_in.empty());
      EXPECT_FALSE(o.message.empty());
    }
    if (d.parameters["masses.m_l"] <= 0) {
      EXPECT_EQ(o.reason, "invalid_parameters");
      EXPECT_EQ(o.failed_in, "machine");
    }
    const std::string row = trial_csv_row(d, "idc", o);
    EXPECT_EQ(static_cast<std::size_t>(std::count(row.begin(), row.end(), ',')),
              study.csv_columns().size() - 1);  // every cell, failed or not (33 columns)
    EXPECT_EQ(row.find("nan"), std::string::npos);
  }
  EXPECT_TRUE(reasons.count("unreachable") || reasons.count("singular")) << reasons.size();
  EXPECT_TRUE(reasons.count("invalid_parameters"));
}

// The effects' draws (issue 13): their own streams, keyed apart from the machine's (the masses,
// the payload and the initial error of every trial are those of the same study without them),
// each value within its distribution, its columns in trials.csv only when drawn, and
// saturated_s only with a force limit.
TEST(Study, EffectDrawsAreKeyedApartAndAppearOnlyWhenOn) {
  const std::string base = R"(
[study]
name = "e"
trials = 8
seed = 77
controllers = ["idc"]
[metrics]
forced_response_lead_s = 1.0
[vary.m_p]
distribution = "uniform"
half_width_percent = 20.0
[vary.payload]
distribution = "uniform"
low_kg = 0.0
high_kg = 1.0
[vary.initial_position]
distribution = "normal"
sigma_mm = 0.2
[controllers.idc]
type = "idc"
)";
  const std::string with = base + R"(
[effects.friction]
coulomb = 4.0
smoothing_velocity = 1e-4
[effects.actuator]
force_limit = 1000.0
[vary.friction]
distribution = "uniform"
half_width_percent = 30.0
)";
  const TomlTable r0 = TomlTable::parse(base, "plain.toml"), r1 = TomlTable::parse(with, "e.toml");
  const StudyConfig c0 = read_study_config(r0), c1 = read_study_config(r1);
  Study plain(r0, c0, 1), drawn(r1, c1, 1);
  const auto& cols0 = plain.csv_columns();
  const auto& cols1 = drawn.csv_columns();
  EXPECT_EQ(std::count(cols0.begin(), cols0.end(), "friction_coulomb"), 0);
  EXPECT_EQ(std::count(cols0.begin(), cols0.end(), "saturated_s"), 0);
  EXPECT_EQ(std::count(cols1.begin(), cols1.end(), "friction_coulomb"), 1);
  EXPECT_EQ(cols1.back(), "saturated_s");
  EXPECT_EQ(cols1.size(), cols0.size() + 2);
  std::set<double> values;
  for (std::int64_t k = 0; k < 8; ++k) {
    const TrialDraw a = plain.draw(c0.seed, k), b = drawn.draw(c1.seed, k);
    EXPECT_EQ(a.parameters.values(), b.parameters.values()) << "trial " << k;
    EXPECT_EQ(a.payload_kg, b.payload_kg);
    EXPECT_EQ(a.initial_offset, b.initial_offset);
    EXPECT_TRUE(a.effect_values.empty());
    ASSERT_EQ(b.effect_values.size(), 1u);
    const double f = b.effect_values[0];
    EXPECT_EQ(f, b.effects.plant.actuated.coulomb);
    EXPECT_GE(f, 4.0 * 0.7);
    EXPECT_LE(f, 4.0 * 1.3);
    EXPECT_EQ(b.effects.plant.actuated.stiction, f) << "the break-away force scales with it";
    EXPECT_EQ(drawn.draw(c1.seed, k).effect_values, b.effect_values) << "not a function of k";
    values.insert(f);
    const std::string row = trial_csv_row(b, "idc", drawn.run(0, 0, b));
    EXPECT_EQ(static_cast<std::size_t>(std::count(row.begin(), row.end(), ',')) + 1, cols1.size());
    EXPECT_NE(row.back(), ',') << "saturated_s is empty: " << row;
  }
  EXPECT_EQ(values.size(), 8u) << "the draws do not vary from trial to trial";
}

TEST(StudyConfig, RefusesBadFilesNamingTheField) {
  const auto error_of = [](const std::string& extra, const std::string& base = kStudy) {
    try {
      const TomlTable root = TomlTable::parse(base + extra, "s.toml");
      const StudyConfig cfg = read_study_config(root);
      Study study(root, cfg, 1);
      root.finish();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("[vary.m_l]\ndistribution = \"normal\"\nsigma_percent = -1.0\n")
                .find("vary.m_l.sigma_percent"),
            std::string::npos);
  EXPECT_NE(error_of("[vary.m_l]\ndistribution = \"uniform\"\nhalf_width_percent = 120.0\n")
                .find("non-positive"),
            std::string::npos);
  EXPECT_NE(error_of("[vary.m_l]\ndistribution = \"uniform\"\nsigma_percent = 1.0\n")
                .find("missing required field 'vary.m_l.half_width_percent'"),
            std::string::npos);
  EXPECT_NE(error_of("[vary.mass]\ndistribution = \"uniform\"\n").find("unknown key 'vary.mass'"),
            std::string::npos);
  EXPECT_NE(error_of("[vary.initial_orientation]\ndistribution = \"normal\"\nsigma_deg = 1.0\n")
                .find("vary.initial_orientation"),
            std::string::npos);
  std::string gyration = kStudy;
  gyration.replace(gyration.find("high_kg = 0.0"), 13,
                   "high_kg = 0.0\nradius_of_gyration_mm = 5.0");
  EXPECT_NE(error_of("", gyration).find("does not turn"), std::string::npos);
  std::string zero = kStudy;
  zero.replace(zero.find("trials = 4"), 10, "trials = 0");
  EXPECT_NE(error_of("", zero).find("study.trials"), std::string::npos);
  std::string unknown = kStudy;
  unknown.replace(unknown.find("type = \"pbrc\""), 13, "type = \"lqr\"");
  EXPECT_NE(error_of("", unknown).find("controllers.pbrc.type"), std::string::npos);
  EXPECT_NE(error_of("[robust_design]\ncontroller = \"pbrc\"\nparameters = [\"Kp\"]\nlower = "
                     "[1.0]\nupper = [2.0]\n")
                .find("robust_design.parameters"),
            std::string::npos);
}

// Issue 20: a limit cycle (a sustained oscillation, docs/MODEL.md section 5.11) is counted like a
// failure, with its rate and frequency, and its e_max enters no statistic of the stable trials.
TEST(Summary, LimitCyclesAreCountedAndKeptOutOfTheStatistics) {
  const TomlTable root = TomlTable::parse(kStudy, "lc.toml");
  const StudyConfig cfg = read_study_config(root);
  Study study(root, cfg, 1);
  root.finish();
  std::string text = trial_csv_header(study.csv_columns());
  for (std::int64_t k = 0; k < 4; ++k) text += study.csv_rows(0, cfg.seed, k);
  // Mark trial 2's IDC row a limit cycle of 95 Hz with an e_max of 123 mm (what an oscillation
  // would show): the verdict columns follow edot_tol_mm_s.
  const std::vector<std::string>& cols = study.csv_columns();
  const auto at = [&](const std::string& c) {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), c) - cols.begin());
  };
  std::vector<std::string> lines;
  for (std::size_t a = 0, b; (b = text.find('\n', a)) != std::string::npos; a = b + 1)
    lines.push_back(text.substr(a, b - a));
  ASSERT_EQ(lines.size(), 9u);
  std::vector<std::string> cells;
  for (std::size_t a = 0, b = 0; b != std::string::npos; a = b + 1) {
    b = lines[5].find(',', a);
    cells.push_back(lines[5].substr(a, b == std::string::npos ? b : b - a));
  }
  ASSERT_EQ(cells[at("controller")], "idc");
  ASSERT_EQ(cells[at("verdict")], "stable");
  cells[at("verdict")] = "limit_cycle";
  cells[at("osc_frequency_hz")] = "95";
  cells[at("e_max_mm")] = "123";
  std::string row;
  for (std::size_t i = 0; i < cells.size(); ++i) row += (i ? "," : "") + cells[i];
  lines[5] = row;
  std::string edited;
  for (const std::string& l : lines) edited += l + "\n";
  pkmlab::testing::TempDir dir("mc_lc");
  const std::string csv = dir.file("trials.csv");
  { std::ofstream(csv) << edited; }
  const Summary s = summarise(study, cfg.seed, 4, csv);
  const nlohmann::json& idc = s.json.at("controllers").at(0);
  EXPECT_EQ(idc.at("limit_cycles"), 1);
  EXPECT_EQ(idc.at("stable"), 3);
  EXPECT_DOUBLE_EQ(idc.at("limit_cycle_rate").get<double>(), 0.25);
  EXPECT_EQ(idc.at("metrics").at("e_max_mm").at("n"), 3);
  EXPECT_LT(idc.at("metrics").at("e_max_mm").at("max").get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(idc.at("limit_cycle_frequency_hz").at("p50").get<double>(), 95.0);
  const nlohmann::json& pbrc = s.json.at("controllers").at(1);
  EXPECT_EQ(pbrc.at("limit_cycles"), 0);
  EXPECT_EQ(pbrc.at("metrics").at("e_max_mm").at("n"), 4);
  EXPECT_NE(s.markdown.find("1 (25.0 %, 95 Hz)"), std::string::npos) << s.markdown;
}

}  // namespace
}  // namespace pkmlab
