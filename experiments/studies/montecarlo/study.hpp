// A Monte-Carlo study of the closed loop: the trial factory (trial k's machine from (seed, k)
// alone), the closed loops of one trial, and the per-trial CSV rows (trials.csv).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/control.hpp"
#include "core/plant.hpp"
#include "core/trajectory.hpp"
#include "experiments/config/study.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/scenario.hpp"
#include "experiments/studies/convergence.hpp"
#include "experiments/studies/montecarlo/trial.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/tracking.hpp"

namespace pkmlab {

class Study {
 public:
  // Builds, on the calling thread, the scenario (machine, trajectory), the study's controllers
  // from the [controllers.X] sections of `root` (const: shared by the workers) and one
  // simulator per worker. Throws ConfigError for a bad controller section, or a robust-design
  // box whose corners the controller refuses.
  Study(const TomlTable& root, StudyConfig config, int workers);
  ~Study();

  const StudyConfig& config() const { return cfg_; }
  int workers() const { return static_cast<int>(workers_.size()); }
  const Scenario& scenario() const { return scenario_; }
  const Machine& machine() const { return *scenario_.machine(); }

  // Trial k of the study seeded by `seed`: a pure function of (seed, k) and the study file.
  TrialDraw draw(std::uint64_t seed, std::int64_t k) const;
  MachinePtr true_machine(const TrialDraw& d) const;  // the drawn parameters and payload
  // The simulation options of a draw (initial offset, noise).
  SimulationOptions options(const TrialDraw& d) const;

  // Controller c (index into config().controllers) on worker w. `keep` receives the whole
  // tracking outcome (time series) when not null. `options`: the simulation options instead of
  // options(d) (the convergence check's tighter ones).
  TrialOutcome run(int w, std::size_t c, const TrialDraw& d, TrackingOutcome* keep = nullptr,
                   const SimulationOptions* options = nullptr);
  // Controller c on draw d at the configured tolerance and at the tighter one.
  ConvergenceResult check_convergence(int w, std::size_t c, const TrialDraw& d,
                                      const ConvergenceLimits& limits);
  // The CSV rows of trial k (one per controller, in the study's order), "\n"-terminated.
  std::string csv_rows(int w, std::uint64_t seed, std::int64_t k);

  // Replaces controller c by one built from its section with `names` set to `values` (robust
  // design). Throws ConfigError for a value the controller refuses.
  void override_controller(std::size_t c, const std::vector<std::string>& names,
                           const std::vector<double>& values);
  // Restores the controllers of the study file.
  void reset_controllers();

  // The columns of trials.csv (io/trials_csv.hpp).
  const std::vector<std::string>& csv_columns() const { return columns_; }

 private:
  // Controller c with the gains `names` set to `values`; a value the controller refuses is
  // reported at the configuration's field `field` (the box's lower or upper list, or the
  // parameters).
  std::unique_ptr<Controller> build(std::size_t c, const std::vector<std::string>& names,
                                    const std::vector<double>& values,
                                    const char* field = "robust_design.parameters") const;

  StudyConfig cfg_;
  TomlTable root_;
  Scenario scenario_;
  MachinePtr model_;  // the controllers' model
  std::vector<ControllerSpec> specs_;
  std::vector<std::shared_ptr<const Controller>> controllers_;
  std::vector<std::string> columns_;
  struct Worker;
  std::vector<std::unique_ptr<Worker>> workers_;
};

}  // namespace pkmlab
