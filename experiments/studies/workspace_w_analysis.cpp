// The closed-loop-free parts of pkmlab workspace-w (workspace_w_analysis.hpp).
#include "experiments/studies/workspace_w_analysis.hpp"

#include <fmt/core.h>

#include <cmath>
#include <limits>

#include "core/errors.hpp"
#include "experiments/io/files.hpp"
#include "solvers/montecarlo.hpp"

namespace pkmlab {

std::vector<ModelCase> make_model_cases(const Machine& truth, const std::vector<double>& factors,
                                        int draws, double spread, std::uint64_t seed) {
  const ParameterSet& p = truth.parameters();
  const ParameterSpecs& specs = p.specs();
  const auto scaled = [](const ParameterSpec& s) {
    return s.kind == ParameterKind::Mass || s.kind == ParameterKind::Inertia;
  };
  std::vector<ModelCase> out;
  for (double f : factors) {
    ModelCase c;
    c.key = fmt::format("x{}", format_double(f));
    c.label = fmt::format("masses x {}{}", format_double(f), f == 1.0 ? " (exact)" : "");
    c.factor = f;
    for (std::size_t i = 0; i < specs.size(); ++i)
      if (scaled(specs[i])) c.factors.emplace_back(specs[i].name, f);
    out.push_back(std::move(c));
  }
  for (int k = 0; k < draws; ++k) {
    rng::CounterRng r = trial_rng(seed, k, kStreamWorkspaceMassFactors);
    ModelCase c;
    c.key = fmt::format("draw{}", k + 1);
    c.uniform = false;
    c.factor = std::numeric_limits<double>::quiet_NaN();
    std::string parts;
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const ParameterSpec& s = specs[i];
      if (!scaled(s) || s.kind == ParameterKind::Inertia) continue;
      const double f = r.uniform(1.0 - spread, 1.0 + spread);
      c.factors.emplace_back(s.name, f);
      if (p.at(i) != 0.0)  // a zero mass is zero in every case: not named
        parts += fmt::format("{}{} x {:.3f}", parts.empty() ? "" : ", ", s.name, f);
    }
    // Inertias: their mass's factor, or a draw of their own (after the masses, spec order).
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const ParameterSpec& s = specs[i];
      if (s.kind != ParameterKind::Inertia) continue;
      double f = 0;
      bool found = false;
      for (const auto& [name, value] : c.factors)
        if (name == s.scales_with) f = value, found = true;
      if (!found) {
        f = r.uniform(1.0 - spread, 1.0 + spread);
        if (p.at(i) != 0.0) parts += fmt::format(", {} x {:.3f}", s.name, f);
      }
      c.factors.emplace_back(s.name, f);
    }
    c.label = fmt::format("draw {}: {}", k + 1, parts);
    out.push_back(std::move(c));
  }
  return out;
}

MachinePtr case_model(const Machine& truth, const ModelCase& c) {
  if (c.uniform) return truth.with_masses_scaled(c.factor);
  ParameterSet p = truth.parameters();
  for (const auto& [name, f] : c.factors) {
    const std::size_t i = p.index(name);
    if (!is_derived(p.at(i))) p.set(i, p.at(i) * f);
  }
  return truth.with_parameters(p);
}

AffineMinimum minimise_affine_max_abs(const Vec3& a, const Vec3& b) {
  const auto f = [&](double w) { return (a + b * w).cwiseAbs().maxCoeff(); };
  std::vector<double> cand;
  for (int i = 0; i < 3; ++i) {
    if (b(i) != 0.0) cand.push_back(-a(i) / b(i));
    for (int j = i + 1; j < 3; ++j)
      for (double s : {1.0, -1.0}) {
        const double den = b(i) - s * b(j);
        if (den != 0.0) cand.push_back(-(a(i) - s * a(j)) / den);
      }
  }
  AffineMinimum best{0.0, f(0.0)};
  if (cand.empty()) return best;
  best = {cand.front(), f(cand.front())};
  for (double w : cand)
    if (f(w) < best.value) best = {w, f(w)};
  return best;
}

OptimumClass classify_optimum(const std::vector<double>& grid, const std::vector<double>& e_mm,
                              double w_star, double tol) {
  if (grid.size() < 2 || grid.size() != e_mm.size())
    throw Error("classify_optimum: needs two or more grid points and one e_max per point");
  const std::size_t n = grid.size();
  OptimumClass c;
  c.slope_low = (e_mm[1] - e_mm[0]) / (grid[1] - grid[0]);
  c.slope_high = (e_mm[n - 1] - e_mm[n - 2]) / (grid[n - 1] - grid[n - 2]);
  if (w_star <= grid.front() + tol)
    c.place = OptimumPlace::LowerBound;
  else if (w_star >= grid.back() - tol)
    c.place = OptimumPlace::UpperBound;
  return c;
}

const char* place_name(OptimumPlace p) {
  switch (p) {
    case OptimumPlace::LowerBound:
      return "lower bound (w = 0)";
    case OptimumPlace::UpperBound:
      return "upper bound (w = 1)";
    default:
      return "interior";
  }
}

std::string optimum_reason(const OptimumClass& c, double w_star, double static_minimiser) {
  const bool inside = static_minimiser >= 0.0 && static_minimiser <= 1.0;
  const std::string where =
      inside ? fmt::format("the static error's minimiser w = {:.3f} lies inside [0, 1]",
                           static_minimiser)
             : fmt::format("the static error's minimiser w = {:.3f} lies outside [0, 1]",
                           static_minimiser);
  switch (c.place) {
    case OptimumPlace::LowerBound:
      return fmt::format(
          "w* = {:.3f} is on the lower bound: e_max {} from w = 0 ({:+.3g} mm per unit w over the "
          "first grid step), and {}",
          w_star, c.slope_low > 0 ? "rises" : "does not fall", c.slope_low, where);
    case OptimumPlace::UpperBound:
      return fmt::format(
          "w* = {:.3f} is on the upper bound: e_max {} towards w = 1 ({:+.3g} mm per unit w over "
          "the last grid step), and {}",
          w_star, c.slope_high < 0 ? "still falls" : "does not rise", c.slope_high, where);
    default:
      return fmt::format(
          "w* = {:.3f} is interior: e_max {} from w = 0 ({:+.3g} mm per unit w) and {} towards "
          "w = 1 ({:+.3g} mm per unit w), and {}",
          w_star, c.slope_low < 0 ? "falls" : "rises", c.slope_low,
          c.slope_high > 0 ? "rises" : "falls", c.slope_high, where);
  }
}

}  // namespace pkmlab
