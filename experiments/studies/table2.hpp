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
#include "experiments/studies/convergence.hpp"

namespace pkmlab {

class Table2Study {
 public:
  // Reads [table2] and builds every row's controllers from [controllers.<row>] (a bad section is
  // refused before anything runs or is written). Does not finish() the document.
  Table2Study(const TomlTable& root, const SimulationConfig& cfg);
  // The same with the rows and the uncertainty factors given (keys of [controllers.*]) instead
  // of read from [table2] (the effects study's, experiments/studies/effects.hpp).
  Table2Study(const TomlTable& root, const SimulationConfig& cfg,
              const std::vector<std::string>& rows, const std::vector<double>& factors);

  struct Job {
    std::string key, label;
    double factor = 1.0;
    std::unique_ptr<Controller> controller;
  };
  const std::vector<Job>& jobs() const { return jobs_; }
  const Scenario& scenario() const { return scenario_; }

  // Runs every job and writes the files under `dir` (each file atomically, run.json last).
  // Returns the number of failed closed loops (marked failed in the outputs). With `outcomes`,
  // also every job's outcome, in the order of jobs(). With the plant's actuator force limit on,
  // table2.csv has a column saturated_s (the time the run spent saturated).
  // With `convergence`, every job is run again at the tighter tolerance
  // (experiments/studies/convergence.hpp): each metrics/*.json and table2.json row gains its
  // "convergence", and convergence.json and convergence.md list them.
  int run(const std::string& dir, const RunInfo& info,
          std::vector<TrackingOutcome>* outcomes = nullptr,
          const ConvergenceLimits* convergence = nullptr) const;

 private:
  void add_rows(const TomlTable& root, const std::vector<std::string>& rows,
                const std::vector<double>& factors);
  Scenario scenario_;
  std::vector<Job> jobs_;
};

}  // namespace pkmlab
