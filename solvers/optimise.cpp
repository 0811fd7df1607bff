#include "solvers/optimise.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <new>
#include <nlopt.hpp>
#include <stdexcept>
#include <unordered_set>

namespace pkmlab {

namespace {

struct AlgorithmInfo {
  const char* name;
  nlopt::algorithm algorithm;
  bool global;
  bool constraints;
  bool stochastic;
};

// NLopt 2.7's derivative-free, bound-constrained algorithms that run without a subsidiary
// optimiser. Constraints: only the original DIRECT (infeasible points are "undefined"), ISRES and
// COBYLA handle nonlinear inequalities.
constexpr AlgorithmInfo kAlgorithms[] = {
    {"GN_DIRECT", nlopt::GN_DIRECT, true, false, false},
    {"GN_DIRECT_L", nlopt::GN_DIRECT_L, true, false, false},
    {"GN_DIRECT_L_RAND", nlopt::GN_DIRECT_L_RAND, true, false, true},
    {"GN_ORIG_DIRECT", nlopt::GN_ORIG_DIRECT, true, true, false},
    {"GN_ORIG_DIRECT_L", nlopt::GN_ORIG_DIRECT_L, true, true, false},
    {"GN_CRS2_LM", nlopt::GN_CRS2_LM, true, false, true},
    {"GN_ISRES", nlopt::GN_ISRES, true, true, true},
    {"GN_ESCH", nlopt::GN_ESCH, true, false, true},
    {"LN_COBYLA", nlopt::LN_COBYLA, false, true, false},
    {"LN_BOBYQA", nlopt::LN_BOBYQA, false, false, false},
    {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD, false, false, false},
    {"LN_SBPLX", nlopt::LN_SBPLX, false, false, false},
};

const AlgorithmInfo* find_algorithm(const std::string& name) {
  for (const AlgorithmInfo& a : kAlgorithms)
    if (name == a.name) return &a;
  return nullptr;
}

std::string shortest(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string vec_text(const std::vector<double>& x) {
  std::string s = "[";
  for (std::size_t i = 0; i < x.size(); ++i) s += (i ? ", " : "") + shortest(x[i]);
  return s + "]";
}

std::string list_text(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// The map between a parameter's physical value and its normalised coordinate u in [0, 1].
double to_physical(const OptParameter& p, double u) {
  u = std::clamp(u, 0.0, 1.0);
  const double x = p.log_scale ? std::exp(std::log(p.lower) + u * std::log(p.upper / p.lower))
                               : p.lower + u * (p.upper - p.lower);
  return std::clamp(x, p.lower, p.upper);
}

double to_unit(const OptParameter& p, double x) {
  const double u = p.log_scale ? std::log(x / p.lower) / std::log(p.upper / p.lower)
                               : (x - p.lower) / (p.upper - p.lower);
  return std::clamp(u, 0.0, 1.0);
}

void validate_problem(const OptProblem& p) {
  if (p.parameters.empty()) throw Error("optimise: the problem has no parameters");
  if (!p.evaluate) throw Error("optimise: the problem has no evaluate function");
  std::unordered_set<std::string> names;
  for (const OptParameter& q : p.parameters) {
    const std::string who = "optimise: parameter '" + q.name + "'";
    if (q.name.empty()) throw Error("optimise: a parameter has no name");
    if (!names.insert(q.name).second) throw Error(who + " appears twice");
    if (!std::isfinite(q.lower) || !std::isfinite(q.upper))
      throw Error(who + ": bounds [" + shortest(q.lower) + ", " + shortest(q.upper) +
                  "] must be finite");
    if (!(q.lower < q.upper))
      throw Error(who + ": lower bound " + shortest(q.lower) + " must be below the upper bound " +
                  shortest(q.upper));
    if (q.log_scale && !(q.lower > 0.0))
      throw Error(who + ": a log scale needs a positive lower bound, got " + shortest(q.lower));
  }
  for (const std::string& c : p.constraint_names)
    if (c.empty()) throw Error("optimise: a constraint has no name");
  if (!(std::isfinite(p.constraint_tol) && p.constraint_tol >= 0.0))
    throw Error("optimise: constraint_tol = " + shortest(p.constraint_tol) +
                " must be finite and >= 0");
}

void validate_stage(const OptProblem& p, const OptStage& s, std::size_t k) {
  const std::string who = "optimise: stage " + std::to_string(k + 1) + " (" + s.algorithm + ")";
  const std::string problem = algorithm_problem(s.algorithm, !p.constraint_names.empty());
  if (!problem.empty()) throw Error(who + ": " + problem);
  if (s.max_evaluations < 1)
    throw Error(who + ": max_evaluations = " + std::to_string(s.max_evaluations) +
                " must be at least 1");
  const std::pair<const char*, double> tols[] = {{"xtol_abs", s.xtol_abs},
                                                 {"xtol_rel", s.xtol_rel},
                                                 {"ftol_abs", s.ftol_abs},
                                                 {"ftol_rel", s.ftol_rel}};
  for (const auto& [name, v] : tols)
    if (!(std::isfinite(v) && v >= 0.0))
      throw Error(who + ": " + name + " = " + shortest(v) + " must be finite and >= 0");
  if (!(s.initial_step >= 0.0 && s.initial_step <= 1.0))
    throw Error(who + ": initial_step = " + shortest(s.initial_step) +
                " must lie in [0, 1] (a fraction of each parameter's range)");
  if (s.x0) {
    if (s.x0->size() != p.parameters.size())
      throw Error(who + ": x0 has " + std::to_string(s.x0->size()) + " values for " +
                  std::to_string(p.parameters.size()) + " parameters");
    for (std::size_t i = 0; i < s.x0->size(); ++i) {
      const OptParameter& q = p.parameters[i];
      const double v = (*s.x0)[i];
      if (!(v >= q.lower && v <= q.upper))
        throw Error(who + ": x0 " + q.name + " = " + shortest(v) + " lies outside [" +
                    shortest(q.lower) + ", " + shortest(q.upper) + "]");
    }
  }
}

// The state the NLopt callbacks share during one stage.
struct StageRun {
  const OptProblem* problem = nullptr;
  std::vector<OptEvaluation>* history = nullptr;
  int stage = 0;
  int evaluations = 0;
  int budget = 0;
  double constraint_tol = 0.0;
  std::optional<double>* best_feasible = nullptr;
  bool budget_hit = false;
  std::exception_ptr error;  // the objective's exception, or a refused value
  std::string error_text;
  std::vector<double> x;  // scratch, physical units
  std::vector<double> last_u;
  OptValues last;
  bool has_last = false;
};

const OptValues& values_at(StageRun& r, unsigned n, const double* u) {
  if (r.error || r.budget_hit) throw nlopt::forced_stop();
  if (r.has_last && std::equal(u, u + n, r.last_u.begin())) return r.last;
  if (r.evaluations >= r.budget) {
    r.budget_hit = true;
    throw nlopt::forced_stop();
  }
  const std::vector<OptParameter>& params = r.problem->parameters;
  for (unsigned i = 0; i < n; ++i) r.x[i] = to_physical(params[i], u[i]);
  const int index = static_cast<int>(r.history->size()) + 1;
  const std::string where =
      "evaluation " + std::to_string(index) + " at " + vec_text(r.x) + " failed: ";
  OptValues v;
  try {
    v = r.problem->evaluate(r.x);
  } catch (const std::exception& e) {
    r.error = std::current_exception();
    r.error_text = where + e.what();
    throw nlopt::forced_stop();
  } catch (...) {
    r.error = std::current_exception();
    r.error_text = where + "unknown exception";
    throw nlopt::forced_stop();
  }
  std::string bad;
  if (!std::isfinite(v.objective)) bad = "the objective is " + shortest(v.objective);
  if (v.constraints.size() != r.problem->constraint_names.size())
    bad = "it returned " + std::to_string(v.constraints.size()) + " constraint values for " +
          std::to_string(r.problem->constraint_names.size()) + " constraints (" +
          list_text(r.problem->constraint_names) + ")";
  for (std::size_t j = 0; bad.empty() && j < v.constraints.size(); ++j)
    if (!std::isfinite(v.constraints[j]))
      bad = "constraint '" + r.problem->constraint_names[j] + "' is " + shortest(v.constraints[j]);
  if (!bad.empty()) {
    r.error_text = where + bad;
    r.error = std::make_exception_ptr(Error(r.error_text));
    throw nlopt::forced_stop();
  }
  ++r.evaluations;
  OptEvaluation ev;
  ev.index = index;
  ev.stage = r.stage;
  ev.x = r.x;
  ev.objective = v.objective;
  ev.constraints = v.constraints;
  ev.feasible = std::all_of(v.constraints.begin(), v.constraints.end(),
                            [&](double c) { return c <= r.constraint_tol; });
  if (ev.feasible && (!*r.best_feasible || v.objective < **r.best_feasible))
    *r.best_feasible = v.objective;
  ev.best_feasible = *r.best_feasible;
  r.history->push_back(std::move(ev));
  r.last_u.assign(u, u + n);
  r.last = std::move(v);
  r.has_last = true;
  return r.last;
}

// NLopt callbacks. Exceptions leaving them are caught by nlopt.hpp, which stops the run; the
// reason is kept in StageRun.
double objective_cb(unsigned n, const double* u, double* /*grad*/, void* data) {
  return values_at(*static_cast<StageRun*>(data), n, u).objective;
}

void constraints_cb(unsigned m, double* result, unsigned n, const double* u, double* /*grad*/,
                    void* data) {
  const OptValues& v = values_at(*static_cast<StageRun*>(data), n, u);
  std::copy(v.constraints.begin(), v.constraints.begin() + m, result);
}

double violation(const OptEvaluation& e, double tol) {
  double s = 0.0;
  for (double c : e.constraints) s += std::max(0.0, c - tol);
  return s;
}

// Index (0-based) of the best evaluation among history[from, to): feasible first by objective,
// otherwise the least violation. Ties go to the earlier evaluation.
std::optional<std::size_t> best_of(const std::vector<OptEvaluation>& h, std::size_t from,
                                   std::size_t to, double tol) {
  std::optional<std::size_t> best;
  for (std::size_t k = from; k < to; ++k) {
    if (!best) {
      best = k;
      continue;
    }
    const OptEvaluation& a = h[k];
    const OptEvaluation& b = h[*best];
    if (a.feasible != b.feasible) {
      if (a.feasible) best = k;
    } else if (a.feasible) {
      if (a.objective < b.objective) best = k;
    } else {
      const double va = violation(a, tol), vb = violation(b, tol);
      if (va < vb || (va == vb && a.objective < b.objective)) best = k;
    }
  }
  return best;
}

}  // namespace

const std::vector<std::string>& derivative_free_algorithms() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const AlgorithmInfo& a : kAlgorithms) v.emplace_back(a.name);
    return v;
  }();
  return names;
}

bool algorithm_known(const std::string& name) { return find_algorithm(name) != nullptr; }

bool algorithm_supports_constraints(const std::string& name) {
  const AlgorithmInfo* a = find_algorithm(name);
  return a && a->constraints;
}

bool algorithm_is_global(const std::string& name) {
  const AlgorithmInfo* a = find_algorithm(name);
  return a && a->global;
}

bool algorithm_is_stochastic(const std::string& name) {
  const AlgorithmInfo* a = find_algorithm(name);
  return a && a->stochastic;
}

std::string algorithm_problem(const std::string& name, bool has_constraints) {
  if (!algorithm_known(name)) {
    const nlopt_algorithm a = nlopt_algorithm_from_string(name.c_str());
    if (static_cast<int>(a) >= 0 && (name.size() > 1 && name[1] == 'D'))
      return "'" + name + "' needs gradients, which these objectives do not provide; use one of " +
             list_text(derivative_free_algorithms());
    return "unknown algorithm '" + name + "'; use one of " +
           list_text(derivative_free_algorithms());
  }
  if (has_constraints && !algorithm_supports_constraints(name)) {
    std::vector<std::string> ok;
    for (const AlgorithmInfo& a : kAlgorithms)
      if (a.constraints) ok.emplace_back(a.name);
    return "'" + name + "' does not handle nonlinear inequality constraints; use one of " +
           list_text(ok);
  }
  return "";
}

std::string stopping_reason_text(int code) {
  switch (code) {
    case NLOPT_SUCCESS:
      return "success";
    case NLOPT_STOPVAL_REACHED:
      return "stopval_reached";
    case NLOPT_FTOL_REACHED:
      return "ftol_reached";
    case NLOPT_XTOL_REACHED:
      return "xtol_reached";
    case NLOPT_MAXEVAL_REACHED:
      return "maxeval_reached";
    case NLOPT_MAXTIME_REACHED:
      return "maxtime_reached";
    case NLOPT_FAILURE:
      return "failure";
    case NLOPT_INVALID_ARGS:
      return "invalid_args";
    case NLOPT_OUT_OF_MEMORY:
      return "out_of_memory";
    case NLOPT_ROUNDOFF_LIMITED:
      return "roundoff_limited";
    case NLOPT_FORCED_STOP:
      return "forced_stop";
    default:
      return "nlopt_result_" + std::to_string(code);
  }
}

OptResult optimise(const OptProblem& problem, const std::vector<OptStage>& stages,
                   std::uint64_t seed) {
  validate_problem(problem);
  if (stages.empty()) throw Error("optimise: no stages");
  for (std::size_t k = 0; k < stages.size(); ++k) validate_stage(problem, stages[k], k);

  const std::size_t n = problem.parameters.size();
  const std::size_t m = problem.constraint_names.size();
  OptResult result;
  std::optional<double> best_feasible;
  const double tol = problem.constraint_tol;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const OptStage& st = stages[k];
    const AlgorithmInfo& info = *find_algorithm(st.algorithm);
    const std::string who = "optimise: stage " + std::to_string(k + 1) + " (" + st.algorithm + ")";

    // Start: x0, else the best point so far, else the centre of the box.
    std::vector<double> u(n, 0.5);
    if (st.x0) {
      for (std::size_t i = 0; i < n; ++i) u[i] = to_unit(problem.parameters[i], (*st.x0)[i]);
    } else if (const auto b = best_of(result.history, 0, result.history.size(), tol)) {
      for (std::size_t i = 0; i < n; ++i)
        u[i] = to_unit(problem.parameters[i], result.history[*b].x[i]);
    }

    StageRun run;
    run.problem = &problem;
    run.history = &result.history;
    run.stage = static_cast<int>(k);
    run.budget = st.max_evaluations;
    run.constraint_tol = tol;
    run.best_feasible = &best_feasible;
    run.x.assign(n, 0.0);
    const std::size_t first = result.history.size();

    nlopt::srand(static_cast<unsigned long>(seed));
    nlopt::opt opt(info.algorithm, static_cast<unsigned>(n));
    int code = 0;
    try {
      opt.set_lower_bounds(0.0);
      opt.set_upper_bounds(1.0);
      opt.set_min_objective(&objective_cb, &run);
      if (m > 0) opt.add_inequality_mconstraint(&constraints_cb, &run, std::vector<double>(m, tol));
      opt.set_maxeval(st.max_evaluations);
      if (st.xtol_abs > 0) opt.set_xtol_abs(st.xtol_abs);
      if (st.xtol_rel > 0) opt.set_xtol_rel(st.xtol_rel);
      if (st.ftol_abs > 0) opt.set_ftol_abs(st.ftol_abs);
      if (st.ftol_rel > 0) opt.set_ftol_rel(st.ftol_rel);
      if (st.initial_step > 0 && !info.global) opt.set_initial_step(st.initial_step);
    } catch (const std::exception& e) {
      throw Error(who + ": NLopt refused the settings: " + e.what());
    }
    double f = 0.0;
    try {
      code = static_cast<int>(opt.optimize(u, f));
    } catch (const nlopt::roundoff_limited&) {
      code = NLOPT_ROUNDOFF_LIMITED;  // x holds NLopt's best; ours comes from the history
    } catch (const nlopt::forced_stop&) {
      if (run.error) throw OptimisationError(who + ": " + run.error_text, run.error);
      code = run.budget_hit ? NLOPT_MAXEVAL_REACHED : NLOPT_FORCED_STOP;
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::invalid_argument& e) {
      throw Error(who + ": NLopt refused the problem: " + e.what());
    } catch (const std::exception& e) {
      if (run.error) throw OptimisationError(who + ": " + run.error_text, run.error);
      throw OptimisationError(who + ": NLopt failed: " + e.what());
    }
    if (run.error) throw OptimisationError(who + ": " + run.error_text, run.error);

    OptStageResult sr;
    sr.algorithm = st.algorithm;
    sr.evaluations = run.evaluations;
    sr.nlopt_code = code;
    sr.stopping_reason = stopping_reason_text(code);
    if (const auto b = best_of(result.history, first, result.history.size(), tol))
      sr.best_index = static_cast<int>(*b) + 1;
    result.stages.push_back(sr);
  }
  const auto best = best_of(result.history, 0, result.history.size(), tol);
  if (!best) throw OptimisationError("optimise: no evaluation was made");
  const OptEvaluation& b = result.history[*best];
  result.x = b.x;
  result.objective = b.objective;
  result.constraints = b.constraints;
  result.feasible = b.feasible;
  result.best_index = b.index;
  result.evaluations = static_cast<int>(result.history.size());
  return result;
}

}  // namespace pkmlab
