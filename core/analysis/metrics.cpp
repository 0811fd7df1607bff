#include "core/analysis/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace pkmlab {

namespace {

std::string num(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

const char* nonfinite_name(double v) { return std::isnan(v) ? "nan" : "inf"; }

// Sizes, finiteness and monotonicity of one series. `name` is "run" or "forced".
void check_series(const ErrorSeries& s, const char* name, bool edot_required) {
  const std::string who = std::string("table2_metrics: ") + name;
  if (s.t.empty()) throw Error(who + ": empty series (no samples)");
  if (s.e.size() != s.t.size())
    throw Error(who + ": e has " + std::to_string(s.e.size()) + " samples for " +
                std::to_string(s.t.size()) + " times");
  const bool has_edot = edot_required || !s.edot.empty();
  if (has_edot && s.edot.size() != s.t.size())
    throw Error(who + ": edot has " + std::to_string(s.edot.size()) + " samples for " +
                std::to_string(s.t.size()) + " times");
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    const double t = s.t[k];
    if (!std::isfinite(t))
      throw Error(who + ": t is " + nonfinite_name(t) + " at sample " + std::to_string(k));
    if (k > 0 && !(t > s.t[k - 1]))
      throw Error(who + ": time grid not strictly increasing at sample " + std::to_string(k) +
                  " (t = " + num(s.t[k - 1]) + " then " + num(t) + ")");
    for (Eigen::Index i = 0; i < s.e[k].size(); ++i) {
      if (!std::isfinite(s.e[k][i]))
        throw Error(who + ": e[" + std::to_string(i) + "] is " + nonfinite_name(s.e[k][i]) +
                    " at t = " + num(t) + " (sample " + std::to_string(k) + ")");
      if (has_edot && !std::isfinite(s.edot[k][i]))
        throw Error(who + ": edot[" + std::to_string(i) + "] is " + nonfinite_name(s.edot[k][i]) +
                    " at t = " + num(t) + " (sample " + std::to_string(k) + ")");
    }
  }
}

void check_pair(const ErrorSeries& run, const ErrorSeries& forced) {
  check_series(run, "run", true);
  check_series(forced, "forced", false);
  if (run.t.size() != forced.t.size())
    throw Error("table2_metrics: run has " + std::to_string(run.t.size()) +
                " samples, forced has " + std::to_string(forced.t.size()) +
                " (they must share one time grid)");
  double min_step = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < run.t.size(); ++k)
    min_step = std::min(min_step, run.t[k] - run.t[k - 1]);
  // One sample: no step; compare against the time's own scale.
  const double tol =
      std::isfinite(min_step) ? 1e-6 * min_step : 1e-12 * std::max(1.0, std::abs(run.t.front()));
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    if (std::abs(run.t[k] - forced.t[k]) > tol)
      throw Error("table2_metrics: time grids differ at sample " + std::to_string(k) +
                  ": run t = " + num(run.t[k]) + ", forced t = " + num(forced.t[k]));
  }
}

struct Extrema {
  double abs_max = 0.0;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(const TaskVector& v) {
    if (v.size() == 3)
      add_values(as_dim<3>(v));
    else
      add_values(v);
  }
  template <class V>
  void add_values(const V& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      abs_max = std::max(abs_max, std::abs(v[i]));
      lo = std::min(lo, v[i]);
      hi = std::max(hi, v[i]);
    }
  }
  double range() const { return hi - lo; }
};

// The components [begin, end) of a series' vectors: the translations or the rotations.
struct Group {
  Eigen::Index begin = 0, end = 0;
  bool empty() const { return end <= begin; }
};
Group group_of(const ErrorSeries& s, bool rotations) {
  const Eigen::Index n = s.e.empty() ? 0 : s.e.front().size();
  const Eigen::Index split = s.rotations_from < 0 ? n : std::min<Eigen::Index>(s.rotations_from, n);
  return rotations ? Group{split, n} : Group{0, split};
}
// max_i |v_i| over the group (the whole vector by fixed-size arithmetic for 3 components).
double group_max_abs(const TaskVector& v, Group g) {
  if (g.begin == 0 && g.end == v.size()) return max_abs(v);
  return v.segment(g.begin, g.end - g.begin).cwiseAbs().maxCoeff();
}

// The deviation of one group (its checks made by the caller).
std::vector<double> group_deviation(const ErrorSeries& run, const ErrorSeries& forced, Group g) {
  std::vector<double> d(run.t.size());
  for (std::size_t k = 0; k < d.size(); ++k) {
    const TaskVector& a = run.e[k];
    const TaskVector& b = forced.e[k];
    if (g.begin == 0 && g.end == 3 && a.size() == 3)
      d[k] = (as_dim<3>(a) - as_dim<3>(b)).cwiseAbs().maxCoeff();
    else
      d[k] = (a.segment(g.begin, g.end - g.begin) - b.segment(g.begin, g.end - g.begin))
                 .cwiseAbs()
                 .maxCoeff();
  }
  return d;
}

void check_groups(const ErrorSeries& run, const ErrorSeries& forced) {
  if (run.rotations_from != forced.rotations_from)
    throw Error(
        "table2_metrics: run and forced split their components differently (rotations "
        "from " +
        std::to_string(run.rotations_from) + " and " + std::to_string(forced.rotations_from) + ")");
  for (const ErrorSeries* s : {&run, &forced})
    for (std::size_t k = 0; k < s->e.size(); ++k)
      if (s->e[k].size() != run.e.front().size() ||
          (!s->edot.empty() && s->edot[k].size() != run.e.front().size()))
        throw Error("table2_metrics: sample " + std::to_string(k) + " has " +
                    std::to_string(s->e[k].size()) + " components, the first " +
                    std::to_string(run.e.front().size()));
  if (group_of(run, false).empty())
    throw Error("table2_metrics: no translational component (rotations from " +
                std::to_string(run.rotations_from) + ")");
}

// One group's threshold, settling index and extrema over [begin of the window, end).
struct GroupResult {
  ErrorExtrema x;
  std::optional<std::size_t> k_s;
};
GroupResult settle_group(const ErrorSeries& run, const ErrorSeries& forced, Group g, double frac,
                         const char* name) {
  double forced_max = 0.0;
  for (const TaskVector& v : forced.e) forced_max = std::max(forced_max, group_max_abs(v, g));
  if (!(forced_max > 0.0))
    throw Error(std::string("table2_metrics: the forced response e_inf") + name +
                " is identically zero, so the " + num(100.0 * frac) +
                " % settling threshold is zero and undefined");
  GroupResult r;
  r.x.transient_threshold = frac * forced_max;
  r.k_s = settle_index(group_deviation(run, forced, g), r.x.transient_threshold);
  for (const TaskVector& v : run.e) r.x.e_max_run = std::max(r.x.e_max_run, group_max_abs(v, g));
  return r;
}

void window_extrema(const ErrorSeries& run, Group g, std::size_t begin, ErrorExtrema& x) {
  Extrema e, edot;
  const bool whole = g.begin == 0 && g.end == run.e[begin].size();
  for (std::size_t k = begin; k < run.t.size(); ++k) {
    if (whole) {
      e.add(run.e[k]);
      edot.add(run.edot[k]);
    } else {
      e.add_values(run.e[k].segment(g.begin, g.end - g.begin));
      edot.add_values(run.edot[k].segment(g.begin, g.end - g.begin));
    }
  }
  x.e_max = e.abs_max;
  x.e_tol = e.range();
  x.edot_max = edot.abs_max;
  x.edot_tol = edot.range();
}

}  // namespace

std::vector<double> transient_deviation(const ErrorSeries& run, const ErrorSeries& forced,
                                        bool rotations) {
  check_pair(run, forced);
  check_groups(run, forced);
  return group_deviation(run, forced, group_of(run, rotations));
}

std::optional<std::size_t> settle_index(std::span<const double> deviation, double threshold) {
  if (deviation.empty()) return std::nullopt;
  // Walk back from the end while below the threshold (a NaN is never below).
  std::size_t k = deviation.size();
  while (k > 0 && deviation[k - 1] < threshold) --k;
  if (k == deviation.size()) return std::nullopt;  // the last sample is not below
  return k;
}

std::optional<double> settle_time_of_transient(std::span<const double> t,
                                               std::span<const double> deviation,
                                               double threshold) {
  if (t.size() != deviation.size())
    throw Error("settle_time_of_transient: " + std::to_string(t.size()) + " times for " +
                std::to_string(deviation.size()) + " deviations");
  const auto k = settle_index(deviation, threshold);
  if (!k) return std::nullopt;
  return t[*k];
}

Table2Metrics table2_metrics(const ErrorSeries& run, const ErrorSeries& forced,
                             const MetricsOptions& options) {
  const double frac = options.settle_fraction;
  if (!std::isfinite(frac) || !(frac > 0.0) || !(frac < 1.0))
    throw Error("table2_metrics: settle_fraction = " + num(frac) + " must lie in (0, 1)");

  check_pair(run, forced);
  check_groups(run, forced);
  const Group trans = group_of(run, false), rot = group_of(run, true);
  const GroupResult t = settle_group(run, forced, trans, frac, "");
  std::optional<GroupResult> r;
  if (!rot.empty()) r = settle_group(run, forced, rot, frac, " of the rotations");

  Table2Metrics m;
  static_cast<ErrorExtrema&>(m) = t.x;
  // Settled when every group is: from the later of the groups' settling indices.
  std::optional<std::size_t> k_s = t.k_s;
  if (r) k_s = k_s && r->k_s ? std::optional(std::max(*k_s, *r->k_s)) : std::nullopt;
  std::size_t begin = 0;
  if (k_s) {
    begin = *k_s;
    m.t_s = run.t[begin];
  }
  window_extrema(run, trans, begin, m);
  if (r) {
    m.rotation = r->x;
    window_extrema(run, rot, begin, *m.rotation);
  }
  return m;
}

Table2Report to_report_units(const Table2Metrics& m) {
  Table2Report r;
  r.t_s_s = m.t_s;
  r.e_max_mm = 1e3 * m.e_max;
  r.e_tol_mm = 1e3 * m.e_tol;
  r.edot_max_mm_s = 1e3 * m.edot_max;
  r.edot_tol_mm_s = 1e3 * m.edot_tol;
  r.transient_threshold_mm = 1e3 * m.transient_threshold;
  r.e_max_run_mm = 1e3 * m.e_max_run;
  if (m.rotation) {
    const ErrorExtrema& q = *m.rotation;
    r.rotation = Table2Report::Rotation{1e3 * q.e_max,
                                        1e3 * q.e_tol,
                                        1e3 * q.edot_max,
                                        1e3 * q.edot_tol,
                                        1e3 * q.transient_threshold,
                                        1e3 * q.e_max_run};
  }
  return r;
}

}  // namespace pkmlab
