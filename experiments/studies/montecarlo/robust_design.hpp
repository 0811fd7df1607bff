// The robust design of one controller's gains in a Monte-Carlo study: the 95th percentile of
// e_max over a common-random-number design sample, minimised by NLopt (solvers/optimise.hpp)
// under an optional constraint on the 95th percentile of the peak actuator force, then checked
// on the study's own trials (out of sample).
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "experiments/studies/montecarlo/study.hpp"
#include "solvers/montecarlo.hpp"
#include "solvers/process_group.hpp"

namespace pkmlab {

struct RobustOutcome {
  nlohmann::json json;   // robust_design.json
  std::string markdown;  // its section of summary.md
};

// Collective over `group`; the result is complete on the root. `trials_csv` holds the study's
// trials (the configured gains' results, read for the comparison).
RobustOutcome robust_design(const ProcessGroup& group, Study& study, const RunnerOptions& ro,
                            std::uint64_t seed, std::int64_t study_trials,
                            const std::filesystem::path& trials_csv, bool verbose);

}  // namespace pkmlab
