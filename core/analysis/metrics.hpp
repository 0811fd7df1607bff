// The tracking metrics of Table 2 (MODEL.md section 5): settling time of the start-up transient
// measured against the loop's forced response, and the error extrema after it.
//
// Definitions (per component i of e = x_d (-) x and e_dot, on a common time grid, within one
// group of components: the translations (m), and the rotations (rad) of a task space with
// orientation, each group in its own unit and with its own threshold):
//   e_inf(t)   the forced response: the error of the same loop started long before t = 0;
//   transient  d(t) = max_i |e_i(t) - e_inf,i(t)|;
//   threshold  settle_fraction * max_{t,i} |e_inf,i(t)|  (2 % by default);
//   t_s        the earliest grid time t_k with d(t_j) < threshold for every j >= k; if the last
//              sample is not below the threshold the run has not settled (t_s = nullopt);
//   window     the samples with t >= t_s (the whole run if not settled);
//   e_max      max over the window of |e_i| (all components);
//   e_tol      max_{window,i} e_i - min_{window,i} e_i, pooled over the components;
//   edot_max, edot_tol: the same for e_dot;
//   e_max_run  max over the whole run of |e_i|: beside e_max, what a loop with a long or slow
//              transient (an adaptive law) does before t_s, which the window leaves out.
// Only e enters the settling time; e_dot enters only the window's extrema. With rotations, t_s
// is the earliest time from which both groups' deviations stay below their own thresholds, and
// both groups' extrema are taken over the same window.
//
// Pure computation: Eigen and the standard library, no I/O. Bad input throws pkmlab::Error.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "core/analysis/stability.hpp"
#include "core/task_space.hpp"

namespace pkmlab {

// Sampled error signals on a common time grid (t strictly increasing). The components
// [0, rotations_from) are translations (m, m/s), [rotations_from, size) rotations (rad, rad/s;
// R^3 x SO(3): from 3); rotations_from < 0: every component a translation.
struct ErrorSeries {
  std::vector<double> t;
  std::vector<TaskVector> e, edot;
  int rotations_from = -1;
};

// The extrema of one group of components (SI: m and m/s, or rad and rad/s).
struct ErrorExtrema {
  double e_max = 0.0, e_tol = 0.0, edot_max = 0.0, edot_tol = 0.0;  // over t >= t_s (whole
                                                                    // run if not settled)
  double transient_threshold = 0.0;  // settle_fraction * max |e_inf| of the group
  double e_max_run = 0.0;            // max |e_i| of the group over every sample of the run
};

// The translations' extrema as the fields (m, m/s), the rotations' in `rotation` (rad, rad/s;
// present for a series with rotations).
struct Table2Metrics : ErrorExtrema {
  std::optional<double> t_s;  // settling time (s); nullopt = not settled
  std::optional<ErrorExtrema> rotation;
};

struct MetricsOptions {
  double settle_fraction = 0.02;  // in (0, 1)
  VerdictOptions stability{};     // the stability verdict (analysis/stability.hpp)
};

// run: the closed loop from x(0) = x_d(0); forced: the same loop started long before t = 0,
// sampled on the same grid (forced.edot is not used and may be empty).
// Throws pkmlab::Error for an empty series, sizes that differ from t's, a grid that is not
// strictly increasing, grids of run and forced that differ (by more than 1e-6 of the smallest
// step), a non-finite sample (naming the series, the signal, the component and t), a
// settle_fraction outside (0, 1), or a forced response that is identically zero (the
// threshold is then 0 and the relative criterion has no meaning).
Table2Metrics table2_metrics(const ErrorSeries& run, const ErrorSeries& forced,
                             const MetricsOptions& options = {});

// d(t_k) = max_i |run.e_i(t_k) - forced.e_i(t_k)| over the translations (rotations = true: over
// the rotations), after the same checks as table2_metrics.
std::vector<double> transient_deviation(const ErrorSeries& run, const ErrorSeries& forced,
                                        bool rotations = false);

// The index k of the first sample from which deviation[j] < threshold for every j >= k;
// nullopt if the last sample is not below the threshold (or deviation is empty).
std::optional<std::size_t> settle_index(std::span<const double> deviation, double threshold);

// t[settle_index(deviation, threshold)], nullopt if not settled. Throws pkmlab::Error if t and
// deviation differ in size.
std::optional<double> settle_time_of_transient(std::span<const double> t,
                                               std::span<const double> deviation, double threshold);

// Table 2 in the units of the paper's report: s, mm, mm/s (rotations: mrad, mrad/s).
struct Table2Report {
  std::optional<double> t_s_s;  // s; nullopt = not settled
  double e_max_mm = 0.0, e_tol_mm = 0.0;
  double edot_max_mm_s = 0.0, edot_tol_mm_s = 0.0;
  double transient_threshold_mm = 0.0;
  double e_max_run_mm = 0.0;
  struct Rotation {
    double e_max_mrad = 0.0, e_tol_mrad = 0.0;
    double edot_max_mrad_s = 0.0, edot_tol_mrad_s = 0.0;
    double transient_threshold_mrad = 0.0;
    double e_max_run_mrad = 0.0;
  };
  std::optional<Rotation> rotation;
};
Table2Report to_report_units(const Table2Metrics& m);

}  // namespace pkmlab
