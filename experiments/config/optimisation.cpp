#include "experiments/config/optimisation.hpp"

#include <fmt/core.h>

#include <cmath>

namespace pkmlab {

std::optional<OptStage> read_stage(const TomlTable& sec, const OptStage& def, bool constrained) {
  OptStage s = def;
  s.algorithm = sec.string("algorithm", def.algorithm);
  if (s.algorithm == "none") {
    // Read the other keys anyway: a misspelt or mistyped one is still an error.
    sec.integer_in("max_evaluations", 1, 1000000, 1);
    for (const char* k : {"xtol_abs", "xtol_rel", "ftol_abs", "ftol_rel"}) sec.non_negative(k, 0.0);
    sec.number_in("initial_step", 0.0, 1.0, 0.0);
    return std::nullopt;
  }
  const std::string problem = algorithm_problem(s.algorithm, constrained);
  if (!problem.empty()) throw sec.error("algorithm", problem + ", or \"none\"");
  s.max_evaluations =
      static_cast<int>(sec.integer_in("max_evaluations", 1, 1000000, def.max_evaluations));
  s.xtol_abs = sec.non_negative("xtol_abs", def.xtol_abs);
  s.xtol_rel = sec.non_negative("xtol_rel", def.xtol_rel);
  s.ftol_abs = sec.non_negative("ftol_abs", def.ftol_abs);
  s.ftol_rel = sec.non_negative("ftol_rel", def.ftol_rel);
  s.initial_step = sec.number_in("initial_step", 0.0, 1.0, def.initial_step);
  return s;
}

std::vector<OptStage> read_global_local(const TomlTable& sec, const OptStage& global_def,
                                        const OptStage& local_def, bool constrained) {
  std::vector<OptStage> out;
  if (auto g = read_stage(sec.sub("global"), global_def, constrained)) out.push_back(*g);
  if (auto l = read_stage(sec.sub("local"), local_def, constrained)) out.push_back(*l);
  if (out.empty())
    throw sec.sub("local").error("algorithm",
                                 "the global and the local stage are both \"none\": at least one "
                                 "must run");
  return out;
}

std::uint64_t read_seed(const TomlTable& sec, std::uint64_t def) {
  return static_cast<std::uint64_t>(
      sec.integer_in("seed", 0, std::int64_t{1} << 53, static_cast<std::int64_t>(def)));
}

std::string algorithms_text(const std::vector<OptStage>& stages) {
  std::string s;
  for (const OptStage& st : stages) s += (s.empty() ? "" : " + ") + st.algorithm;
  return s;
}

nlohmann::json optimisation_json(const OptProblem& problem, const std::vector<OptStage>& stages,
                                 const OptResult& result) {
  nlohmann::json x = nlohmann::json::object();
  for (std::size_t i = 0; i < problem.parameters.size(); ++i)
    x[problem.parameters[i].name] = result.x[i];
  nlohmann::json bounds = nlohmann::json::object();
  for (const OptParameter& p : problem.parameters)
    bounds[p.name] = {
        {"lower", p.lower}, {"upper", p.upper}, {"scale", p.log_scale ? "log" : "linear"}};
  nlohmann::json st = nlohmann::json::array();
  for (std::size_t k = 0; k < result.stages.size(); ++k) {
    const OptStageResult& r = result.stages[k];
    nlohmann::json j = {{"algorithm", r.algorithm},
                        {"max_evaluations", stages[k].max_evaluations},
                        {"evaluations", r.evaluations},
                        {"stopping_reason", r.stopping_reason}};
    if (stages[k].xtol_abs > 0) j["xtol_abs"] = stages[k].xtol_abs;
    if (stages[k].xtol_rel > 0) j["xtol_rel"] = stages[k].xtol_rel;
    if (stages[k].ftol_abs > 0) j["ftol_abs"] = stages[k].ftol_abs;
    if (stages[k].ftol_rel > 0) j["ftol_rel"] = stages[k].ftol_rel;
    if (stages[k].initial_step > 0) j["initial_step"] = stages[k].initial_step;
    if (r.best_index) {
      const OptEvaluation& b = result.history[*r.best_index - 1];
      j["best_objective"] = b.objective;
      j["best_feasible"] = b.feasible;
    }
    st.push_back(j);
  }
  nlohmann::json c = nlohmann::json::object();
  for (std::size_t j = 0; j < problem.constraint_names.size(); ++j)
    c[problem.constraint_names[j]] = result.constraints[j];
  return {{"x", x},
          {"bounds", bounds},
          {"objective", result.objective},
          {"constraints", c},
          {"feasible", result.feasible},
          {"best_evaluation", result.best_index},
          {"algorithm", algorithms_text(stages)},
          {"stages", st},
          {"evaluations", result.evaluations},
          {"stopping_reason", result.stages.empty() ? "" : result.stages.back().stopping_reason}};
}

void write_history_csv(const std::string& path, const OptProblem& problem, const OptResult& result,
                       const std::vector<HistoryColumn>& extra,
                       const std::vector<HistoryText>& text) {
  for (const HistoryColumn& c : extra)
    if (c.values.size() != result.history.size())
      throw Error(fmt::format("history '{}': column '{}' has {} values for {} evaluations", path,
                              c.name, c.values.size(), result.history.size()));
  for (const HistoryText& c : text)
    if (c.values.size() != result.history.size())
      throw Error(fmt::format("history '{}': column '{}' has {} values for {} evaluations", path,
                              c.name, c.values.size(), result.history.size()));
  AtomicFile file(path);
  CsvWriter csv(file);
  std::vector<std::string> header = {"evaluation", "stage"};
  for (const OptParameter& p : problem.parameters) header.push_back(p.name);
  header.push_back("objective");
  for (const std::string& c : problem.constraint_names) header.push_back(c);
  header.push_back("feasible");
  header.push_back("best_feasible_objective");
  for (const HistoryColumn& c : extra) header.push_back(c.name);
  for (const HistoryText& c : text) header.push_back(c.name);
  csv.header(header);
  std::vector<std::optional<double>> row;
  std::vector<std::string> cells;
  for (std::size_t k = 0; k < result.history.size(); ++k) {
    const OptEvaluation& e = result.history[k];
    row.clear();
    row.push_back(e.index);
    row.push_back(e.stage + 1);
    for (double v : e.x) row.push_back(v);
    row.push_back(e.objective);
    for (double v : e.constraints) row.push_back(v);
    row.push_back(e.feasible ? 1.0 : 0.0);
    row.push_back(e.best_feasible);
    for (const HistoryColumn& c : extra) row.push_back(c.values[k]);
    cells.clear();
    for (const HistoryText& c : text) cells.push_back(c.values[k]);
    csv.row(row, cells);
  }
  file.commit();
}

nlohmann::json provenance_json(const RunInfo& info) {
  nlohmann::json j = {{"pkmlab_version", pkmlab_version()},
                      {"command", info.command},
                      {"config", {{"file", info.config_file}, {"text", info.config_text}}}};
  if (info.seed) j["seed"] = *info.seed;
  return j;
}

}  // namespace pkmlab
