// The pieces of pkmlab workspace-w (docs/MODEL.md section 8.4) that need no closed loop: the
// controller's model cases (every mass x one factor, or one factor per mass drawn from a
// counter-based stream), the minimiser of the static error, affine in w, and the place of w*
// (interior or on a bound of [0, 1]) with the reason, in words generated from the numbers.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/machine.hpp"
#include "core/random_streams.hpp"

namespace pkmlab {

// The stream purpose of the per-mass factor draws (trial_rng(seed, draw, purpose)): apart from
// the machines' (1-15), the studies' (4, 7, 8), the effects' (101-107) and identification's.
inline constexpr std::uint64_t kStreamWorkspaceMassFactors =
    random_stream("workspace_w.mass_factors");

// One controller model: each Mass and Inertia parameter of the true machine times its factor.
struct ModelCase {
  std::string key;    // "x1", "x0.8", "draw1"
  std::string label;  // "masses x 1 (exact)", "draw 1: m_p x 1.07, ..."
  bool uniform = true;
  double factor = 1.0;                                  // uniform cases: every mass x factor
  std::vector<std::pair<std::string, double>> factors;  // per parameter (every case)
};

// The uniform cases (`factors`) then `draws` cases whose factors are drawn uniformly in
// [1 - spread, 1 + spread]: one per Mass parameter and per Inertia parameter that does not scale
// with a mass (those take their mass's), from trial_rng(seed, draw, kStreamWorkspaceMassFactors)
// in the order of the machine's parameter specs. Derived (NaN) parameters keep their value.
std::vector<ModelCase> make_model_cases(const Machine& truth, const std::vector<double>& factors,
                                        int draws, double spread, std::uint64_t seed);
// The true machine with the case's factors applied.
MachinePtr case_model(const Machine& truth, const ModelCase& c);

// The minimiser over every real w of max_i |a_i + b_i w| (a convex, piecewise-linear function):
// where the static error e(w) = a + b w is smallest in the e_max sense. `value` its minimum.
// With b = 0 the minimiser is w = 0 (the function is constant).
struct AffineMinimum {
  double w = 0, value = 0;
};
AffineMinimum minimise_affine_max_abs(const Vec3& a, const Vec3& b);

// Where w* lies in [0, 1], with e_max's slope there from the grid (mm per unit w): at a bound,
// the slope of the first (last) grid step; interior: the slopes on either side.
enum class OptimumPlace { Interior, LowerBound, UpperBound };
struct OptimumClass {
  OptimumPlace place = OptimumPlace::Interior;
  double slope_low = 0, slope_high = 0;  // e_max's slope over the first and the last grid step
};
// `w_star` within `tol` of 0 or 1 is on that bound. Throws Error for fewer than two grid points
// or sizes that differ.
OptimumClass classify_optimum(const std::vector<double>& grid, const std::vector<double>& e_mm,
                              double w_star, double tol);
const char* place_name(OptimumPlace p);  // "interior", "lower bound (w = 0)", "upper bound (w = 1)"

// A sentence for the place of w* and the reason, generated from the numbers: the slope of e_max
// at the bound, and where the static error's minimiser (the hold's, affine in w) lies, inside or
// outside [0, 1].
std::string optimum_reason(const OptimumClass& c, double w_star, double static_minimiser);

}  // namespace pkmlab
