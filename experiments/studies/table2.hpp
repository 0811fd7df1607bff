// The paper's Table 2 (plus the rows beyond it): every [table2] row's controller for every
// uncertainty factor on the scenario's plant; table2.csv, table2.json, table2.md (ours beside the
// paper's), the time series and metrics of each run, run.json.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/control.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/io/files.hpp"
#include "experiments/scenario.hpp"

namespace pkmlab {

class Table2Study {
 public:
  // Reads [table2] and builds every row's controllers from [controllers.<row>] (a bad section is
  // refused before anything runs or is written). Does not finish() the document.
  Table2Study(const TomlTable& root, const SimulationConfig& cfg);

  struct Job {
    std::string key, label;
    double factor = 1.0;
    std::unique_ptr<Controller> controller;
  };
  const std::vector<Job>& jobs() const { return jobs_; }
  const Scenario& scenario() const { return scenario_; }

  // Runs every job and writes the files under `dir` (each file atomically, run.json last).
  // Returns the number of failed closed loops (marked failed in the outputs).
  int run(const std::string& dir, const RunInfo& info) const;

 private:
  Scenario scenario_;
  std::vector<Job> jobs_;
};

}  // namespace pkmlab
