// REPORT.md's benchmark section (experiments/report/bench.cpp): the speed targets scaled by the
// ratio of this machine's right-hand side to the one they were set on (0.50 us), checked against
// the ratio worked out by hand for a Google Benchmark JSON written here.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "experiments/report/report.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

std::string section(const testing::TempDir& dir, const std::string& benchmarks) {
  std::filesystem::create_directories(dir.path() / "bench");
  std::ofstream(dir.file("bench/bench.json"))
      << R"({"context": {"host_name": "h", "num_cpus": 2, "mhz_per_cpu": 2000,
             "date": "2026-12-20"}, "benchmarks": [)"
      << benchmarks << "]}";
  std::ostringstream md;
  report::bench(md, dir.path());
  return md.str();
}

TEST(ReportBench, TargetsScaleWithThisMachinesRightHandSide) {
  const testing::TempDir dir("report_bench");
  // One right-hand side in 1250 ns: 2.5 times the 500 ns of the targets' machine.
  const std::string md = section(dir, R"j(
      {"name": "BM_RightHandSide/0", "run_name": "BM_RightHandSide/0", "run_type": "iteration",
       "real_time": 1250.0, "time_unit": "ns", "label": "IDC"},
      {"name": "BM_Table2Run/0/0/repeats:5_median", "run_name": "BM_Table2Run/0/0",
       "run_type": "aggregate", "aggregate_name": "median", "real_time": 0.9,
       "time_unit": "ms", "rhs_evals": 305, "steps": 173, "label": "IDC (errors)"})j");
  EXPECT_NE(md.find("took 500 ns; here it takes 1250 ns"), std::string::npos) << md;
  // 0.3, 0.8 and 0.5 ms times 2.5; 1000 loops/s over 2.5.
  EXPECT_NE(md.find("(2.50) they are: IDC 0.75 ms, PBRC 2.00 ms, RIDC(1) 1.25 ms, 400 closed"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `BM_Table2Run/0/0` | IDC (errors) | 0.9 ms | 305 | 173 |"),
            std::string::npos)
      << md;
}

TEST(ReportBench, NoScaledTargetsWithoutTheRightHandSideBenchmark) {
  const testing::TempDir dir("report_bench_none");
  const std::string md = section(dir, R"j(
      {"name": "BM_MonteCarloTrials/1", "run_name": "BM_MonteCarloTrials/1",
       "run_type": "iteration", "real_time": 400.0, "time_unit": "ms",
       "closed_loops_per_s_per_core": 180.0})j");
  EXPECT_NE(md.find("## Benchmarks"), std::string::npos);
  EXPECT_EQ(md.find("Scaled"), std::string::npos) << md;
  EXPECT_NE(md.find("| 180.0 |"), std::string::npos) << md;
}

}  // namespace
}  // namespace pkmlab
