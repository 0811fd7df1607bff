// trials.csv of a Monte-Carlo study: one row per trial and controller, in trial order. The one
// place that knows the format: the columns, the row writer, the reader, and the scan of an
// interrupted file's valid prefix (--resume).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/parameters.hpp"
#include "experiments/studies/montecarlo/trial.hpp"

namespace pkmlab {

// The columns for a machine's parameters: trial, controller, status, reason, failed_in,
// failure_t_s, the drawable masses, payload_kg, moving_mass_error_percent, the other drawable
// parameters, the initial errors, the metrics and the solver statistics. With orientation (the
// hexapod) the initial rotation error follows the position's (x0_error_rx_mrad, .._ry_mrad,
// .._rz_mrad: the rotation vector's components, world frame) and the rotations' metrics
// (kRotationCsvColumns) the translations'.
// With effects on (config/effects.hpp), the drawn effects' values follow the initial errors
// (trial_effect_columns) and saturated_s (the time an actuator spent saturated) ends the row when
// the plant limits its force, then (sampled-data control) the margin's margin_radius,
// margin_frequency_hz: columns that exist only when their effect is on.
std::vector<std::string> trial_csv_columns(const ParameterSpecs& specs,
                                           const std::vector<std::string>& effect_columns = {},
                                           bool saturation = false, bool sampled = false,
                                           bool orientation = false);
// The drawn effects' cells of one trial (column name, value), in this order: friction_coulomb,
// passive_friction_coulomb, actuator_bandwidth_hz, mode_frequency_hz, mode_damping_ratio,
// encoder_resolution (joint units per count), delay_periods; each only when it is drawn. The
// names do not depend on the trial.
std::vector<std::pair<const char*, double>> trial_effect_cells(const EffectDraws& draws,
                                                               const EffectsConfig& e);
// The cells of a trial's draw (the drawn masses, payload_kg, moving_mass_error_percent, the other
// drawn parameters, the initial errors, the drawn effects), as the row writes them from column 7
// on: a kept row of a resumed study must hold exactly these for its (seed, trial).
std::vector<std::string> trial_csv_draw_cells(const TrialDraw& d);
// The header line ("trial,controller,...\n").
std::string trial_csv_header(const std::vector<std::string>& columns);
// One row (without the newline): doubles as the shortest round-trip text, empty cells where a
// value does not exist (the metrics of a failed trial).
std::string trial_csv_row(const TrialDraw& d, const std::string& controller_key,
                          const TrialOutcome& o);

// The complete trials at the start of an existing trials.csv and the byte offset after them.
// Rows must come in order (trial 0 controller 0, trial 0 controller 1, ...). A killed run can
// leave only a partial last line (or an incomplete last trial): both are dropped. Anything else
// (another header, a malformed row followed by more rows) is refused (Error naming the file and
// the line).
struct TrialsCsvPrefix {
  std::int64_t trials = 0;
  std::size_t bytes = 0;  // 0: the header itself is missing or partial
};
// `check` (when given) sees each complete row of the prefix (trial, line, cells) and throws to
// refuse it.
using RowCheck =
    std::function<void(std::int64_t trial, std::size_t line, const std::vector<std::string>&)>;
TrialsCsvPrefix scan_trials_csv(const std::filesystem::path& path,
                                const std::vector<std::string>& columns,
                                const std::vector<std::string>& controller_keys,
                                const RowCheck& check = {});

// The rows of a trials.csv as cells, with the column index.
struct TrialTable {
  std::filesystem::path path;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& name) const;  // throws Error for an unknown column
  // The cell as a finite number (Error naming the file, the row and the cell otherwise).
  double number(std::size_t row, std::size_t col) const;
};
// The whole file: the header must be `columns`, every row must have as many cells.
TrialTable read_trials_csv(const std::filesystem::path& path,
                           const std::vector<std::string>& columns);
// Rows without a header (e.g. one trial's rows as they come from a worker); `origin` names them
// in messages.
TrialTable parse_trial_rows(const std::string& rows, const std::vector<std::string>& columns,
                            const std::filesystem::path& origin);

// The whole file as text (Error naming the path).
std::string read_text_file(const std::filesystem::path& path);

}  // namespace pkmlab
