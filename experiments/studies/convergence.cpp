#include "experiments/studies/convergence.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "experiments/io/files.hpp"

namespace pkmlab {

namespace {

// t_s settled at one tolerance only: the value at each, "not settled" for the other.
std::string settled_once(const MetricChange& c) {
  const auto text = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.3f} s", v) : std::string("not settled");
  };
  return fmt::format("settled at one tolerance only ({} and {} at the tighter)", text(c.value),
                     text(c.tight));
}

}  // namespace

SimulationOptions tightened(const SimulationOptions& options, const ConvergenceLimits& limits) {
  SimulationOptions o = options;
  o.integrator.rtol /= limits.tighten;
  o.integrator.atol /= limits.tighten;
  return o;
}

ConvergenceResult compare_convergence(const TrackingOutcome& base, const TrackingOutcome& tight,
                                      double output_rate_hz, const ConvergenceLimits& limits) {
  ConvergenceResult r;
  if (!base.ok() || !tight.ok()) {
    r.status = "failed";
    r.summary = "a run failed at " + std::string(base.ok() ? "the tighter" : "the configured") +
                " tolerance";
    return r;
  }
  const Table2Metrics& a = *base.metrics;
  const Table2Metrics& b = *tight.metrics;
  const auto add = [&](const char* name, const char* unit, double scale, double va, double vb,
                       double limit) {
    MetricChange c{name,          unit, scale * va, scale * vb, scale * std::abs(vb - va),
                   scale * limit, true};
    c.within = c.change <= c.limit * (1.0 + 1e-9);  // t_s: a whole sample is within
    r.changes.push_back(c);
  };
  add("e_max_mm", "mm", 1e3, a.e_max, b.e_max, limits.e_m);
  add("e_tol_mm", "mm", 1e3, a.e_tol, b.e_tol, limits.e_m);
  const auto edot_limit = [&](double v) {
    return std::max(limits.edot_fraction * std::abs(v), limits.edot_floor_m_s);
  };
  add("edot_max_mm_s", "mm/s", 1e3, a.edot_max, b.edot_max, edot_limit(a.edot_max));
  add("edot_tol_mm_s", "mm/s", 1e3, a.edot_tol, b.edot_tol, edot_limit(a.edot_tol));
  const double sample = limits.t_s_samples / output_rate_hz;
  if (a.t_s.has_value() == b.t_s.has_value()) {
    if (a.t_s) add("t_s", "s", 1.0, *a.t_s, *b.t_s, sample);
  } else {
    MetricChange c{"t_s", "s", a.t_s.value_or(NAN), b.t_s.value_or(NAN), INFINITY, sample, false};
    r.changes.push_back(c);
  }
  const bool moved =
      std::any_of(r.changes.begin(), r.changes.end(), [](const auto& c) { return !c.within; });
  const Verdict va = base.stability.verdict, vb = tight.stability.verdict;
  if (va != Verdict::Stable || vb != Verdict::Stable) {
    r.status = verdict_name(va != Verdict::Stable ? va : vb);
  } else {
    r.status = moved ? "metrics_moved" : "converged";
  }
  r.converged = r.status == "converged";
  // The change that uses most of its limit.
  const MetricChange* worst = nullptr;
  for (const MetricChange& c : r.changes)
    if (!worst || c.change / c.limit > worst->change / worst->limit) worst = &c;
  if (worst == nullptr)
    r.summary = r.status;
  else if (!std::isfinite(worst->change))  // settled at one tolerance only
    r.summary = fmt::format("{}: {} {}", r.status, worst->name, settled_once(*worst));
  else
    r.summary = fmt::format("{}: largest change {} {:.3g} {} (limit {:.3g})", r.status, worst->name,
                            worst->change, worst->unit, worst->limit);
  return r;
}

nlohmann::json convergence_json(const ConvergenceResult& r) {
  nlohmann::json j;
  j["status"] = r.status;
  j["converged"] = r.converged;
  j["summary"] = r.summary;
  nlohmann::json m = nlohmann::json::object();
  for (const MetricChange& c : r.changes) {
    nlohmann::json e;
    e["value"] = std::isfinite(c.value) ? nlohmann::json(c.value) : nlohmann::json(nullptr);
    e["tight"] = std::isfinite(c.tight) ? nlohmann::json(c.tight) : nlohmann::json(nullptr);
    e["change"] = std::isfinite(c.change) ? nlohmann::json(c.change) : nlohmann::json(nullptr);
    e["limit"] = c.limit;
    e["within"] = c.within;
    e["unit"] = c.unit;
    m[c.name] = e;
  }
  j["metrics"] = m;
  return j;
}

nlohmann::json convergence_rows_json(const std::vector<ConvergenceRow>& rows) {
  nlohmann::json all = nlohmann::json::array();
  for (const ConvergenceRow& r : rows) {
    nlohmann::json j = convergence_json(r.result);
    j["controller"] = r.label;
    for (const auto& [k, v] : r.id.items()) j[k] = v;
    all.push_back(j);
  }
  return all;
}

std::string convergence_markdown(const std::vector<ConvergenceRow>& rows, const std::string& which,
                                 const SimulationOptions& options,
                                 const ConvergenceLimits& limits) {
  std::string md = fmt::format(
      "# Convergence in the integrator's tolerance\n\n"
      "Every loop run at rtol {:g}, atol {:g} and again at rtol {:g}, atol {:g}. Limits: e_max "
      "and e_tol {:g} um, edot_max and edot_tol {:g} % or {:g} mm/s (the larger), t_s {:g} "
      "output sample(s), settled at both or at neither. A loop that is not stable at both "
      "tolerances, or whose metrics move by more, is not converged: read its figures as the "
      "spread given, not as one number.\n\n",
      options.integrator.rtol, options.integrator.atol, options.integrator.rtol / limits.tighten,
      options.integrator.atol / limits.tighten, 1e6 * limits.e_m, 100.0 * limits.edot_fraction,
      1e3 * limits.edot_floor_m_s, limits.t_s_samples);
  const char* names[] = {"e_max_mm", "e_tol_mm", "edot_max_mm_s", "edot_tol_mm_s", "t_s"};
  md += "| controller | " + which + " | status |";
  for (const char* n : names) md += fmt::format(" {} change (limit) |", n);
  md += "\n|---|---|---|---|---|---|---|---|\n";
  int converged = 0, stable = 0, stable_within = 0;
  double worst[5] = {0, 0, 0, 0, 0};  // per metric: the largest change over its limit
  for (const ConvergenceRow& r : rows) {
    md += fmt::format("| {} | {} | {} |", md_cell(r.label), r.which, r.result.status);
    const bool both_stable = r.result.status == "converged" || r.result.status == "metrics_moved";
    for (int k = 0; k < 5; ++k) {
      const auto it = std::find_if(r.result.changes.begin(), r.result.changes.end(),
                                   [&](const MetricChange& c) { return c.name == names[k]; });
      if (it == r.result.changes.end()) {
        md += " - |";
        continue;
      }
      if (both_stable && std::isfinite(it->change))
        worst[k] = std::max(worst[k], it->change / it->limit);
      if (!std::isfinite(it->change)) {
        md += fmt::format(" {} |", settled_once(*it));
      } else if (r.result.converged) {
        md += fmt::format(" {:.3g} ({:.3g}) |", it->change, it->limit);
      } else {  // the spread across the two tolerances
        md += fmt::format(" {:.3g} ({:.3g}): {:.5g} to {:.5g} |", it->change, it->limit,
                          std::min(it->value, it->tight), std::max(it->value, it->tight));
      }
    }
    md += "\n";
    converged += r.result.converged ? 1 : 0;
    stable += both_stable ? 1 : 0;
    stable_within += r.result.converged ? 1 : 0;
  }
  md += fmt::format("\n{} of {} loops converged.", converged, rows.size());
  if (stable > 0)
    md += fmt::format(
        " Over the {} loops stable at both tolerances, {} within every limit; the largest "
        "change of each metric as a fraction of its limit: e_max {:.3g}, e_tol {:.3g}, "
        "edot_max {:.3g}, edot_tol {:.3g}, t_s {:.3g}.",
        stable, stable_within, worst[0], worst[1], worst[2], worst[3], worst[4]);
  md += "\n";
  return md;
}

}  // namespace pkmlab
