// The summary of a Monte-Carlo study from its trials.csv: per controller the failures by reason
// and the sample statistics of every metric over the trials that did not fail (summary.json,
// summary.md), and the samples for the figures.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/plots/montecarlo.hpp"
#include "experiments/studies/montecarlo/study.hpp"
#include "solvers/montecarlo.hpp"

namespace pkmlab {

struct Summary {
  nlohmann::json json;
  std::string markdown;
  // Per controller: e_max (mm) of the ok trials with their trial's mass error and payload.
  std::vector<ControllerSample> emax, vs_mass, vs_payload;
};

// Reads `csv` (every trial of the study, in order); throws Error for a file that does not hold
// exactly trials x controllers rows of the study's columns.
Summary summarise(const Study& study, std::uint64_t seed, std::int64_t trials,
                  const std::filesystem::path& csv);

// {"n", "mean", "std", "min", "p5", "p50", "p95", "max"}
nlohmann::json stats_json(const SampleStats& s);
// A number with 4 significant digits, for the markdown tables.
std::string g4(double v);

}  // namespace pkmlab
