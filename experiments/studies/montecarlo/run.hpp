// `pkmlab montecarlo`: a Monte-Carlo study of the closed loops from a TOML study file
// (experiments/config/study.hpp), run and written under its output folder.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace pkmlab {

struct MonteCarloOptions {
  std::string config = "experiments/configs/montecarlo_default.toml";
  std::optional<std::int64_t> trials;  // overrides study.trials
  std::optional<std::int64_t> seed;    // overrides study.seed
  std::optional<int> jobs;             // worker threads per process (default: all cores)
  bool resume = false;                 // continue the trials.csv of an interrupted run
  std::string out_dir;                 // default results/<machine>/montecarlo/<study.name>
  bool bench = false;                  // time the trials, write nothing
  std::optional<std::int64_t> replay;  // run trial K alone, print it, write its time series
  std::optional<std::int64_t> stop_after_trials;  // hidden: stop as a killed run would (exit 4)
  bool no_robust_design = false;
  bool no_figures = false;
  // Run the first N trials' loops again at the tighter tolerance (studies/convergence.hpp):
  // convergence.json, convergence.md.
  std::optional<std::int64_t> convergence_trials;
};

// How far the trials are, on the root (e.g. a progress bar on a terminal).
class Progress {
 public:
  virtual ~Progress() = default;
  virtual void start(std::int64_t /*first*/, std::int64_t /*total*/) {}
  virtual void update(std::int64_t /*done since start*/) {}
  virtual void finish(std::int64_t /*done since start*/) {}
};

// Under mpirun/srun the trials are split over the ranks (rank 0 writes); an error of the set-up
// is reported by the root, a later failure of one rank ends them all. Exit 0; 4 when stopped by
// --stop-after-trials.
int run_montecarlo_study(const MonteCarloOptions& opt, const std::string& command_line,
                         Progress& progress);

}  // namespace pkmlab
