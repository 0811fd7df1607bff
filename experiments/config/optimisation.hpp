// Configuration and result files of the NLopt studies (validate-model, optimise-w-control,
// optimise-gains): stages read from TOML, the evaluation history as CSV, results as JSON.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiments/config/toml.hpp"
#include "experiments/io/files.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

// One NLopt stage from a TOML section; absent keys keep `def`'s values:
//   algorithm = "LN_COBYLA"     NLopt's name, or "none" to skip the stage (returns nullopt)
//   max_evaluations = 100       hard budget, in [1, 1000000]
//   xtol_abs = 1e-10            in normalised coordinates (each box mapped to [0, 1]); >= 0
//   xtol_rel, ftol_abs, ftol_rel   >= 0 (0: not used)
//   initial_step = 0.01         local algorithms' first step, fraction of the box, in [0, 1]
// An unknown or gradient-based algorithm, or one that cannot handle the problem's constraints,
// is refused at the 'algorithm' field with the algorithms that would do.
std::optional<OptStage> read_stage(const TomlTable& sec, const OptStage& def, bool constrained);

// [<sec>.global] then [<sec>.local] (either may be "none", not both).
std::vector<OptStage> read_global_local(const TomlTable& sec, const OptStage& global_def,
                                        const OptStage& local_def, bool constrained);

// "seed" of a section: an integer in [0, 2^53], recorded in run.json and given to nlopt::srand.
std::uint64_t read_seed(const TomlTable& sec, std::uint64_t def);

// "GN_DIRECT_L + LN_COBYLA"
std::string algorithms_text(const std::vector<OptStage>& stages);

// The result of one optimisation for a JSON file: the best point by parameter name, the
// objective, feasibility, the algorithm, every stage (algorithm, budget, evaluations, stopping
// reason), the total number of evaluations and the stopping reason of the last stage.
nlohmann::json optimisation_json(const OptProblem& problem, const std::vector<OptStage>& stages,
                                 const OptResult& result);

// Extra per-evaluation columns of a history file (aligned with result.history; nullopt = empty).
struct HistoryColumn {
  std::string name;
  std::vector<std::optional<double>> values;
};
// A text column (a closed loop's status and failure reason), written after the numbers.
struct HistoryText {
  std::string name;
  std::vector<std::string> values;
};

// evaluation, stage, <parameters>, objective, <constraints>, feasible (1/0),
// best_feasible_objective (empty before the first feasible point), <extra columns>; atomically.
void write_history_csv(const std::string& path, const OptProblem& problem, const OptResult& result,
                       const std::vector<HistoryColumn>& extra = {},
                       const std::vector<HistoryText>& text = {});

// The provenance members of run.json ({"pkmlab_version", "command", "config", "seed"}), to embed
// in a result file that shares its directory with other runs' results.
nlohmann::json provenance_json(const RunInfo& info);

}  // namespace pkmlab
