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
#include "experiments/config.hpp"
#include "experiments/study_config.hpp"
#include "solvers/closed_loop.hpp"
#include "solvers/tracking.hpp"

namespace pkmlab {

// The machine of one trial, as drawn.
struct TrialDraw {
  std::int64_t trial = 0;
  Masses masses;                // true m_p (without the payload), m_s, m_l (kg)
  double payload_kg = 0;        // on the platform (true plant only)
  double leg_com_fraction = 0;  // prototype leg centre of mass c
  double leg_inertia = 0;       // kg m^2: the prototype's, scaled with m_l, times (1 + error)
  Vec3 initial_offset_m = Vec3::Zero();
  std::uint64_t noise_key = 0;
  // 100 ((m_p + payload + 3 m_s + 3 m_l)_true / (m_p + 3 m_s + 3 m_l)_controller - 1): the error
  // of the total moving mass the controllers' model assumes.
  double moving_mass_error_percent = 0;
};

// One controller's closed loop on one trial's machine.
struct TrialOutcome {
  bool ok = false;
  std::string reason;     // "" when ok; cvode, unreachable, singular, fk_not_converged, error,
                          // invalid_parameters (the drawn machine is not physical), metrics
  std::string failed_in;  // "" when ok; machine, run, forced_response, metrics
  std::string message;    // the failure's full message
  double failure_t = 0;   // s
  std::optional<Table2Metrics> metrics;
  double peak_force_N = 0;
  SimulationStats run, forced;
};

class Study {
 public:
  // Builds, on the calling thread, the geometry, the trajectory and `workers` sets of the study's
  // controllers (one set per worker thread, with one ClosedLoopSimulator each) from the
  // [controllers.X] sections of `root`. Throws ConfigError for a bad controller section, or a
  // robust-design box whose corners the controller refuses.
  Study(const TomlTable& root, StudyConfig config, int workers);
  ~Study();

  const StudyConfig& config() const { return cfg_; }
  int workers() const { return static_cast<int>(workers_.size()); }
  const Geometry& geometry() const { return geom_; }
  const Trajectory& trajectory() const { return *traj_; }

  // Trial k of the study seeded by `seed`: a pure function of (seed, k) and the study file.
  TrialDraw draw(std::uint64_t seed, std::int64_t k) const;
  // The true plant of a draw; throws ParameterError for a machine that is not physical.
  std::unique_ptr<Plant> true_plant(const TrialDraw& d) const;
  // The simulation options of a draw (initial offset, noise).
  SimulationOptions options(const TrialDraw& d) const;

  // Controller c (index into config().controllers) on worker w. `keep` receives the whole
  // tracking outcome (time series) when not null.
  TrialOutcome run(int w, std::size_t c, const TrialDraw& d, TrackingOutcome* keep = nullptr);
  // The CSV rows of trial k (one per controller, in the study's order), "\n"-terminated.
  std::string csv_rows(int w, std::uint64_t seed, std::int64_t k);

  // Replaces controller c on every worker by one built from its section with `names` set to
  // `values` (robust design). Throws ConfigError for a value the controller refuses.
  void override_controller(std::size_t c, const std::vector<std::string>& names,
                           const std::vector<double>& values);
  // Restores the controllers of the study file.
  void reset_controllers();

 private:
  std::unique_ptr<Controller> build(std::size_t c, const std::vector<std::string>& names,
                                    const std::vector<double>& values) const;

  StudyConfig cfg_;
  TomlTable root_;
  Geometry geom_;
  std::unique_ptr<Trajectory> traj_;
  ControllerModel model_;
  struct Worker;
  std::vector<std::unique_ptr<Worker>> workers_;
};

// The columns of trials.csv.
const std::vector<std::string>& trial_csv_columns();
// The header line ("trial,controller,...\n").
std::string trial_csv_header();
// One CSV row (without the newline).
std::string trial_csv_row(const TrialDraw& d, const std::string& controller_key,
                          const TrialOutcome& o);

}  // namespace pkmlab
