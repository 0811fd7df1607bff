// REPORT.md has one section per registered machine (experiments/report/machine.cpp), in the
// registry's order and headed by its label: checked against machine_types() itself, on a results
// tree that gives every registered machine one result file (its inverse dynamics' run.json).
#include <gtest/gtest.h>

#include <cstddef>
#include <deque>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/machines/registry.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/report/report.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

namespace fs = std::filesystem;

// <dir>/<type>/model_validation/forces.csv.run.json, as `pkmlab inverse-dynamics` writes it (the
// members the report reads; no configuration, so no machine to check it against).
void inverse_dynamics_result(const fs::path& dir, const std::string& type) {
  fs::create_directories(dir / type / "model_validation");
  std::ofstream(dir / type / "model_validation" / "forces.csv.run.json")
      << R"({"command": "pkmlab inverse-dynamics", "mass_factor_w": 0.5, "rate_hz": 1000.0,
             "prototype_force_min_N": [-3.0, -2.0, -1.0], "prototype_force_max_N": [-0.5, -0.25, -0.125],
             "static_force_home_prototype_N": -1.5, "static_force_home_model_N": -1.25,
             "deviation_percent_min": -0.75, "deviation_percent_max": 0.5})";
}

// REPORT.md of the results under `dir`; the files it read are no longer the process's inputs
// afterwards (a later test of this executable may write where they were).
std::string report_of(const fs::path& dir) {
  const std::string md = report::assemble(dir.string(), "test");
  clear_inputs();
  return md;
}

// The headings of the second level ("## ..."), in the report's order.
std::vector<std::string> sections(const std::string& md) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while ((at = md.find("\n## ", at)) != std::string::npos) {
    at += 4;
    out.push_back(md.substr(at, md.find('\n', at) - at));
  }
  return out;
}

TEST(ReportMachines, OneSectionPerRegisteredMachineInTheRegistrysOrder) {
  const testing::TempDir dir("report_machines");
  std::vector<std::string> expected;
  for (const MachineType& t : machine_types()) {
    inverse_dynamics_result(dir.path(), t.name);
    expected.push_back(t.label.empty() ? t.name : t.label);
  }
  ASSERT_FALSE(expected.empty());
  const std::string md = report_of(dir.path());
  EXPECT_EQ(sections(md), expected) << md;
  // Each machine's section holds its own results, written by the same function.
  for (const MachineType& t : machine_types())
    EXPECT_NE(
        md.find("`pkmlab inverse-dynamics` wrote `" + t.name + "/model_validation/forces.csv`"),
        std::string::npos)
        << t.name << "\n"
        << md;
}

TEST(ReportMachines, AMachineWithoutResultsHasNoSection) {
  const std::deque<MachineType>& types = machine_types();
  ASSERT_GE(types.size(), 2u);
  const testing::TempDir dir("report_machines_one");
  inverse_dynamics_result(dir.path(), types.back().name);
  const std::string md = report_of(dir.path());
  const std::string label = types.back().label.empty() ? types.back().name : types.back().label;
  EXPECT_EQ(sections(md), std::vector<std::string>{label}) << md;
}

}  // namespace
}  // namespace pkmlab
