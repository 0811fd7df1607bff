// Golden regression test, in the style of the SUNDIALS examples' expected-output files: the
// program's own results for two studies are compared with a checked-in file
// (tests/regression/expected/table2_w.json) that the program itself generated. It guards
// against unintended changes of the results (a refactoring, a new compiler, a changed default),
// not against their being wrong: the other tests check them against independent computations.
//
//   Table 2:  experiments/configs/table2.toml through Table2Study (the calls of `pkmlab table2`),
//             every row and uncertainty factor: t_s, e_max, e_tol, edot_max, edot_tol as written
//             to table2.json (s, mm, mm/s);
//   w*:       the validation study's common w for both criteria (studies/validation.hpp:
//             ValidationMotion + optimise_common_w) with the settings and NLopt stages of
//             experiments/configs/model_validation.toml: w* and its objective (percent).
//
// Tolerances (stated here and in the file, which must agree): t_s within one output sample
// (1e-3 s); positions 1e-6 mm (1e-9 m) absolute; velocities 1e-4 mm/s (1e-7 m/s) absolute; w*
// 1e-6 absolute; objectives 1e-6 relative. They are far below anything physical and far above
// the run-to-run noise of a deterministic program (zero on one machine; the last bits of libm
// and of the compiler's contractions elsewhere).
//
// The rule for speed work (issue 22): a change may move these results within the integrator's
// accuracy. The file also holds Table 2 computed at rtol 1e-12, atol 1e-14 (`reference`), and
// every row of the configured run must lie within the reference tolerances of it: t_s one output
// sample, positions 1e-4 mm (0.1 um), velocities 1e-3 mm/s, about 50 and 20 times the largest
// distances of the configured run (rtol 1e-8) from the reference when they were set (1.9e-6 mm,
// 4.4e-5 mm/s; the test prints them). A speed change regenerates the golden values, says per file
// what moved and by how much, and keeps every row within these of the reference.
//
// To regenerate after an intended change: PKMLAB_REGENERATE_GOLDEN=1 ctest --test-dir <build>
// -R regression writes table2_w.candidate.json into the test's working directory (the build's
// tests/regression/) and prints its path; review the differences the test reports, then copy
// the candidate over tests/regression/expected/table2_w.json.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "experiments/config/machine.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/io/files.hpp"
#include "experiments/studies/table2.hpp"
#include "experiments/studies/validation.hpp"
#include "experiments/studies/validation_study.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

using nlohmann::json;

// The tolerances of this test; the expected file states the same (checked).
const json kTolerances = {{"t_s_s", 1e-3},
                          {"position_mm", 1e-6},
                          {"velocity_mm_s", 1e-4},
                          {"w", 1e-6},
                          {"objective_relative", 1e-6}};

// The reference run's integrator tolerances and the distances allowed from it.
constexpr double kReferenceRtol = 1e-12, kReferenceAtol = 1e-14;
const json kReferenceTolerances = {{"t_s_s", 1e-3}, {"position_mm", 1e-4}, {"velocity_mm_s", 1e-3}};

constexpr const char* kExpected = "tests/regression/expected/table2_w.json";
constexpr const char* kTable2Config = "experiments/configs/table2.toml";
constexpr const char* kValidationConfig = "experiments/configs/model_validation.toml";

std::string utc_date() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// Table 2 as `pkmlab table2` computes and writes it: Table2Study::run into a fresh directory,
// table2.json read back. One row per (controller, factor), in the study's order.
json table2_rows(bool reference = false) {
  const std::string file = testing::source_dir() + "/" + kTable2Config;
  const TomlTable root = TomlTable::load(file);
  SimulationConfig cfg = read_simulation_config(root);
  if (reference) {
    cfg.sim.integrator.rtol = kReferenceRtol;
    cfg.sim.integrator.atol = kReferenceAtol;
    cfg.sim.max_steps_per_second *= 100.0;
  }
  const Table2Study study(root, cfg);
  root.finish();
  const testing::TempDir dir("golden_table2");
  const int failures = study.run(dir.path().string(), RunInfo{"test_golden", file, "", {}, {}});
  EXPECT_EQ(failures, 0);
  const json written = json::parse(testing::slurp(dir.file("table2.json")));
  json rows = json::array();
  for (const json& j : written) {
    json r = {{"key", j.at("key")},
              {"controller", j.at("controller")},
              {"uncertainty_factor", j.at("uncertainty_factor")},
              {"status", j.at("status")}};
    for (const char* k : {"t_s", "e_max_mm", "e_tol_mm", "edot_max_mm_s", "edot_tol_mm_s"})
      r[k] = j.contains(k) ? j.at(k) : json(nullptr);
    rows.push_back(r);
  }
  return rows;
}

// The validation study's w* for both criteria (the common w): its settings and stages, its
// machine, the machine's default trajectory.
json w_optimisation() {
  const std::string file = testing::source_dir() + "/" + kValidationConfig;
  const TomlTable root = TomlTable::load(file);
  const MachineConfig mc = read_machine_config(root);
  const ValidationSettings set = read_validation_settings(root);
  root.finish();
  const auto traj = mc.machine->default_trajectory();
  const ValidationMotion motion(mc.machine, *traj, set.rate_hz, set.scale);
  json out = json::object();
  for (const WCriterion c : {WCriterion::MaxAbs, WCriterion::Rms}) {
    const OptResult r = optimise_common_w(motion, *mc.machine, c, set.common[static_cast<int>(c)]);
    out[criterion_name(c)] = {{"w", r.x.at(0)}, {"objective_percent", r.objective}};
  }
  return out;
}

json candidate(const json& rows, const json& w, const json& reference) {
  const std::string date = utc_date();
  const std::string version = pkmlab_version();
#ifdef NDEBUG
  const std::string build = "optimised (NDEBUG)";
#else
  const std::string build = "debug";
#endif
  const std::string note =
      "Golden regression file generated by pkmlab itself: written by "
      "tests/regression/test_golden.cpp on " +
      date + " (pkmlab " + version + ", " + build +
      " build) with the command PKMLAB_REGENERATE_GOLDEN=1 ctest --test-dir <build> -R "
      "regression. It holds the program's own output, not independent reference values: it "
      "guards against unintended changes of these results, not against their being wrong. After "
      "an intended change, regenerate it the same way, review the differences the test reports, "
      "and copy <build>/tests/regression/table2_w.candidate.json over "
      "tests/regression/expected/table2_w.json.";
  return {{"note", note},
          {"generated",
           {{"by", "tests/regression/test_golden.cpp"},
            {"command", "PKMLAB_REGENERATE_GOLDEN=1 ctest --test-dir <build> -R regression"},
            {"date_utc", date},
            {"pkmlab_version", version},
            {"build", build}}},
          {"tolerances", kTolerances},
          {"table2", {{"config", kTable2Config}, {"units", "s, mm, mm/s"}, {"rows", rows}}},
          {"reference",
           {{"what",
             "table2 at a tight tolerance: the configured run's rows must lie within "
             "reference_tolerances of these"},
            {"rtol", kReferenceRtol},
            {"atol", kReferenceAtol},
            {"rows", reference}}},
          {"reference_tolerances", kReferenceTolerances},
          {"w_optimisation",
           {{"config", kValidationConfig},
            {"what", "common w for the three legs; objective in percent"},
            {"criteria", w}}}};
}

// |a - b| <= tol for two numbers (or both null), with a message naming the quantity.
void expect_close(const json& got, const json& want, double tol, const std::string& what) {
  if (want.is_null() || got.is_null()) {
    EXPECT_EQ(got.is_null(), want.is_null()) << what << ": got " << got << ", expected " << want;
    return;
  }
  const double g = got.get<double>(), w = want.get<double>();
  EXPECT_LE(std::abs(g - w), tol) << what << ": got " << g << ", expected " << w << " (diff "
                                  << g - w << ", tolerance " << tol << ")";
}

TEST(Golden, Table2AndWOptimisationMatchTheExpectedFile) {
  const json rows = table2_rows();
  const json w = w_optimisation();
  const json reference_now = table2_rows(true);
  const json now = candidate(rows, w, reference_now);
  if (const char* env = std::getenv("PKMLAB_REGENERATE_GOLDEN"); env && std::string(env) == "1") {
    const std::filesystem::path out = std::filesystem::current_path() / "table2_w.candidate.json";
    std::ofstream(out) << now.dump(2) << "\n";
    std::cout << "wrote the candidate golden file " << out.string() << "\n";
    RecordProperty("candidate", out.string());
  }

  const std::string path = testing::source_dir() + "/" + kExpected;
  ASSERT_TRUE(std::filesystem::exists(path))
      << path << " is missing: run with PKMLAB_REGENERATE_GOLDEN=1 and copy the candidate";
  const json expected = json::parse(testing::slurp(path));
  ASSERT_TRUE(expected.contains("note"));
  EXPECT_NE(expected.at("note").get<std::string>().find("generated by pkmlab itself"),
            std::string::npos);
  ASSERT_EQ(expected.at("tolerances"), kTolerances)
      << "the file's tolerances differ from the test's";
  const double tol_t = kTolerances["t_s_s"], tol_p = kTolerances["position_mm"],
               tol_v = kTolerances["velocity_mm_s"], tol_w = kTolerances["w"],
               tol_obj = kTolerances["objective_relative"];

  // Table 2: the same rows in the same order, every metric within its tolerance.
  const json& want_rows = expected.at("table2").at("rows");
  ASSERT_EQ(rows.size(), want_rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const json &g = rows[i], &e = want_rows[i];
    const std::string what = e.at("key").get<std::string>() + " x" +
                             std::to_string(e.at("uncertainty_factor").get<double>());
    ASSERT_EQ(g.at("key"), e.at("key"));
    ASSERT_EQ(g.at("uncertainty_factor"), e.at("uncertainty_factor"));
    EXPECT_EQ(g.at("controller"), e.at("controller")) << what;
    EXPECT_EQ(g.at("status"), e.at("status")) << what;
    // One output sample (+ rounding of k / rate).
    expect_close(g.at("t_s"), e.at("t_s"), tol_t * (1 + 1e-9), what + " t_s (s)");
    expect_close(g.at("e_max_mm"), e.at("e_max_mm"), tol_p, what + " e_max (mm)");
    expect_close(g.at("e_tol_mm"), e.at("e_tol_mm"), tol_p, what + " e_tol (mm)");
    expect_close(g.at("edot_max_mm_s"), e.at("edot_max_mm_s"), tol_v, what + " edot_max (mm/s)");
    expect_close(g.at("edot_tol_mm_s"), e.at("edot_tol_mm_s"), tol_v, what + " edot_tol (mm/s)");
  }

  // The rule for speed work: every row within the reference tolerances of the tight run.
  ASSERT_TRUE(expected.contains("reference")) << "the file has no reference run";
  ASSERT_EQ(expected.at("reference_tolerances"), kReferenceTolerances)
      << "the file's reference tolerances differ from the test's";
  const json& ref = expected.at("reference").at("rows");
  ASSERT_EQ(ref.size(), rows.size());
  double far_p = 0, far_v = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const json &g = rows[i], &r = ref[i];
    ASSERT_EQ(g.at("key"), r.at("key"));
    const std::string what = r.at("key").get<std::string>() + " x" +
                             std::to_string(r.at("uncertainty_factor").get<double>()) +
                             " against the reference";
    expect_close(g.at("t_s"), r.at("t_s"), double(kReferenceTolerances["t_s_s"]) * (1 + 1e-9),
                 what + " t_s (s)");
    for (const char* k : {"e_max_mm", "e_tol_mm"}) {
      expect_close(g.at(k), r.at(k), kReferenceTolerances["position_mm"], what + " " + k);
      if (g.at(k).is_number() && r.at(k).is_number())
        far_p = std::max(far_p, std::abs(g.at(k).get<double>() - r.at(k).get<double>()));
    }
    for (const char* k : {"edot_max_mm_s", "edot_tol_mm_s"}) {
      expect_close(g.at(k), r.at(k), kReferenceTolerances["velocity_mm_s"], what + " " + k);
      if (g.at(k).is_number() && r.at(k).is_number())
        far_v = std::max(far_v, std::abs(g.at(k).get<double>() - r.at(k).get<double>()));
    }
    // The stored reference is what the tight run computes now (to the golden tolerances).
    const json& rn = reference_now[i];
    expect_close(rn.at("e_max_mm"), r.at("e_max_mm"), tol_p, what + " (recomputed) e_max");
    expect_close(rn.at("edot_max_mm_s"), r.at("edot_max_mm_s"), tol_v,
                 what + " (recomputed) edot_max");
  }
  std::cout << "largest distance from the rtol 1e-12 reference: " << far_p << " mm, " << far_v
            << " mm/s\n";
  RecordProperty("reference_distance_mm", std::to_string(far_p));
  RecordProperty("reference_distance_mm_s", std::to_string(far_v));

  // w*: both criteria.
  const json& want_w = expected.at("w_optimisation").at("criteria");
  ASSERT_EQ(want_w.size(), w.size());
  for (const auto& [name, e] : want_w.items()) {
    ASSERT_TRUE(w.contains(name)) << name;
    const json& g = w.at(name);
    expect_close(g.at("w"), e.at("w"), tol_w, "w* (" + name + ")");
    expect_close(g.at("objective_percent"), e.at("objective_percent"),
                 tol_obj * std::abs(e.at("objective_percent").get<double>()),
                 "objective at w* (" + name + ", percent)");
  }
}

}  // namespace
}  // namespace pkmlab
