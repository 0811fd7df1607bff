// A small, safe wrapper around NLopt's derivative-free algorithms.
//
//   OptProblem p;
//   p.parameters = {{"w", 0.0, 1.0}};
//   p.evaluate = [&](const std::vector<double>& x) { return OptValues{f(x[0]), {}}; };
//   OptResult r = optimise(p, {{.algorithm = "GN_DIRECT_L", .max_evaluations = 60},
//                              {.algorithm = "LN_COBYLA", .max_evaluations = 100,
//                               .xtol_abs = 1e-10}}, seed);
//
// What it adds to NLopt:
// - stages run in sequence (e.g. a bounded global search, then a local refinement), each local
//   stage started from the best point found so far;
// - the search runs in normalised coordinates u in [0, 1]^n (each parameter's box, optionally
//   on a log scale), so one tolerance and one initial step fit parameters of any unit;
// - one evaluation returns the objective and every constraint value (one closed-loop run gives
//   both): NLopt's separate objective and constraint calls at the same point share it;
// - every evaluation is recorded (parameters, objective, constraints, feasibility, best so far);
// - the result is the best feasible evaluation seen (not NLopt's last iterate);
// - an exception thrown by the objective stops the run and is rethrown as an OptimisationError
//   with its reason, the stage and the point (NLopt alone would report a bare "nlopt failure");
//   a non-finite objective or constraint value is refused the same way;
// - max_evaluations is a hard budget (NLopt's original DIRECT may overshoot it otherwise);
// - the stopping reason as text ("xtol_reached", "maxeval_reached", "roundoff_limited", ...);
// - the random seed is set before every stage (nlopt::srand), so stochastic algorithms repeat.
//   NLopt's generator is process-global: do not run two optimisations at once.
#pragma once

#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.hpp"

namespace pkmlab {

// The objective (or a constraint) failed, or NLopt failed. cause() is the objective's own
// exception when there was one (std::rethrow_exception(cause()) gives its original type).
class OptimisationError : public Error {
 public:
  OptimisationError(const std::string& what, std::exception_ptr cause = nullptr)
      : Error(what), cause_(std::move(cause)) {}
  const std::exception_ptr& cause() const { return cause_; }

 private:
  std::exception_ptr cause_;
};

struct OptParameter {
  std::string name;
  double lower = 0.0, upper = 1.0;  // finite, lower < upper
  bool log_scale = false;           // search log(x) uniformly (needs lower > 0)
};

// What one evaluation returns.
struct OptValues {
  double objective = 0.0;
  std::vector<double> constraints;  // c_j(x) <= 0 is feasible; one per constraint name
};

struct OptProblem {
  std::vector<OptParameter> parameters;
  std::vector<std::string> constraint_names;
  double constraint_tol = 0.0;  // c_j <= constraint_tol counts as feasible
  // Called with x in physical units, inside the bounds. May throw.
  std::function<OptValues(const std::vector<double>& x)> evaluate;
};

struct OptStage {
  std::string algorithm;      // NLopt's name without the prefix: "GN_DIRECT_L", "LN_COBYLA", ...
  int max_evaluations = 100;  // hard budget of this stage, >= 1
  double xtol_abs = 0.0;      // stop when a step changes every u_i by less (normalised units)
  double xtol_rel = 0.0;
  double ftol_abs = 0.0;
  double ftol_rel = 0.0;
  double initial_step = 0.0;              // local algorithms' first step in u (0: NLopt's default)
  std::optional<std::vector<double>> x0;  // physical start; default: best so far, else centre
};

inline OptStage make_stage(std::string algorithm, int max_evaluations, double xtol_abs = 0.0,
                           double initial_step = 0.0) {
  OptStage s;
  s.algorithm = std::move(algorithm);
  s.max_evaluations = max_evaluations;
  s.xtol_abs = xtol_abs;
  s.initial_step = initial_step;
  return s;
}

struct OptEvaluation {
  int index = 0;  // 1, 2, ... over the whole optimisation
  int stage = 0;  // 0-based index into the stages
  std::vector<double> x;
  double objective = 0.0;
  std::vector<double> constraints;
  bool feasible = true;
  std::optional<double> best_feasible;  // best feasible objective up to and including this one
};

struct OptStageResult {
  std::string algorithm;
  int evaluations = 0;
  std::string stopping_reason;    // see stopping_reason_text(); "maxeval_reached" also when the
                                  // wrapper's hard budget stopped the stage
  int nlopt_code = 0;             // nlopt::result (negative for roundoff_limited / forced_stop)
  std::optional<int> best_index;  // history index of the stage's best evaluation
};

struct OptResult {
  std::vector<double> x;  // the best feasible evaluation (the least infeasible if none is)
  double objective = 0.0;
  std::vector<double> constraints;
  bool feasible = false;
  int best_index = 0;  // its history index (1-based)
  int evaluations = 0;
  std::vector<OptStageResult> stages;
  std::vector<OptEvaluation> history;
};

// Runs the stages in order. Throws pkmlab::Error for a problem or a stage that cannot run (bad
// bounds, an unknown algorithm, a gradient-based one, constraints with an algorithm that cannot
// handle them, a start outside the box), and OptimisationError when the objective fails or NLopt
// fails.
OptResult optimise(const OptProblem& problem, const std::vector<OptStage>& stages,
                   std::uint64_t seed);

// The algorithms optimise() accepts (all derivative-free and bound-constrained).
const std::vector<std::string>& derivative_free_algorithms();
bool algorithm_known(const std::string& name);
bool algorithm_supports_constraints(const std::string& name);  // nonlinear inequalities
bool algorithm_is_global(const std::string& name);             // GN_*: ignores x0
bool algorithm_is_stochastic(const std::string& name);         // uses the seed
// The reason optimise() would refuse `name` ("" if none), e.g. for a configuration message.
std::string algorithm_problem(const std::string& name, bool has_constraints);

// nlopt::result as text: "success", "stopval_reached", "ftol_reached", "xtol_reached",
// "maxeval_reached", "maxtime_reached", "roundoff_limited", "forced_stop", "failure", ...
std::string stopping_reason_text(int nlopt_code);

}  // namespace pkmlab
