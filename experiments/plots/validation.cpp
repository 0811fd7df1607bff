#include "experiments/plots/validation.hpp"

#include <fmt/core.h>

#include <algorithm>

#include "core/errors.hpp"
#include "experiments/plots/plot.hpp"

namespace pkmlab {

namespace {

std::vector<double> component(const std::vector<JointVector>& v, int i, double scale = 1.0) {
  std::vector<double> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) out[k] = scale * v[k](i);
  return out;
}

}  // namespace

void plot_fig4(const std::vector<double>& t, const std::vector<JointVector>& f_prototype,
               const std::vector<JointVector>& f_model, double w, const std::string& out_base,
               const ValidationLabels& labels) {
  std::vector<Series> s;
  const int nq = f_prototype.empty() ? 0 : static_cast<int>(f_prototype.front().size());
  for (int i = 0; i < nq; ++i)
    s.push_back({fmt::format("f{} prototype", i + 1), t, component(f_prototype, i)});
  for (int i = 0; i < nq; ++i)
    s.push_back({fmt::format("f{} model", i + 1), t, component(f_model, i)});
  LinesOptions o;
  o.xrange = std::make_pair(t.front(), t.back());
  plot_lines(s, "Time (s)", labels.actuation,
             fmt::format("Fig. 4: {} along {}, prototype and model (w = {})",
                         labels.actuation_plural, labels.path, w),
             out_base, o);
}

void plot_fig5(const std::vector<double>& w, const std::vector<double>& dev_min,
               const std::vector<double>& dev_max, const std::vector<WMark>& marks,
               const std::string& out_base, const ValidationLabels& labels) {
  std::vector<Series> s = {{"max over legs, time", w, dev_max},
                           {"min over legs, time", w, dev_min}};
  for (const WMark& m : marks)
    s.push_back({fmt::format("{} {:.4f}", m.label, m.w), {m.w, m.w}, {m.min, m.max}});
  LinesOptions o;
  o.xrange = std::make_pair(w.front(), w.back());
  plot_lines(s, "Mass distribution factor w", labels.deviation_axis,
             "Fig. 5: range of " + labels.deviation + " against w", out_base, o);
}

void plot_fig6(const std::vector<double>& t, const std::vector<JointVector>& deviation,
               const std::string& what, const std::string& out_base,
               const ValidationLabels& labels) {
  std::vector<Series> s;
  const int nq = deviation.empty() ? 0 : static_cast<int>(deviation.front().size());
  for (int i = 0; i < nq; ++i)
    s.push_back({fmt::format("leg {}", i + 1), t, component(deviation, i)});
  LinesOptions o;
  o.xrange = std::make_pair(t.front(), t.back());
  plot_lines(s, "Time (s)", labels.deviation_axis,
             "Fig. 6: deviation along " + labels.path + " at " + what, out_base, o);
}

void plot_fig15(const std::vector<Fig15Curves>& curves, double w_star, double e_max_star_mm,
                const std::string& out_base) {
  if (curves.empty()) throw Error("Fig. 15: no curves");
  std::vector<Series> s;
  for (const Fig15Curves& c : curves) {
    s.push_back({fmt::format("e_max, masses x {}", c.factor), c.w, c.e_max_mm});
    s.push_back({fmt::format("e_tol, masses x {}", c.factor), c.w, c.e_tol_mm});
  }
  s.push_back({fmt::format("NLopt: w* = {:.4f}", w_star), {w_star}, {e_max_star_mm}});
  LinesOptions o;
  o.points = true;
  o.xrange = std::make_pair(curves.front().w.front(), curves.front().w.back());
  plot_lines(s, "Controller's mass distribution factor w", "Tracking error (mm)",
             "Fig. 15: PBRC's e_max and e_tol against its model's w", out_base, o);
}

void plot_convergence(const std::vector<std::pair<std::string, const OptResult*>>& runs,
                      const std::string& ylabel, const std::string& title,
                      const std::string& out_base) {
  std::vector<Series> s;
  for (const auto& [label, r] : runs) {
    Series best{runs.size() == 1 ? "best so far" : label, {}, {}};
    Series each{"each feasible evaluation", {}, {}};
    for (const OptEvaluation& e : r->history) {
      if (e.best_feasible) {
        best.x.push_back(e.index);
        best.y.push_back(*e.best_feasible);
      }
      if (e.feasible) {
        each.x.push_back(e.index);
        each.y.push_back(e.objective);
      }
    }
    if (best.x.empty()) {
      if (runs.size() != 1)
        throw Error(fmt::format("convergence plot '{}': run '{}' has no feasible evaluation", title,
                                label));
      // No feasible point: how close the search came, the largest constraint value
      // max_k c_k (> 0: violated), each evaluation's and the smallest so far.
      Series least{"smallest violation so far", {}, {}};
      Series all{"each evaluation", {}, {}};
      double so_far = INFINITY;
      for (const OptEvaluation& e : r->history) {
        double worst = -INFINITY;
        for (const double c : e.constraints) worst = std::max(worst, c);
        if (!std::isfinite(worst)) continue;
        so_far = std::min(so_far, worst);
        least.x.push_back(e.index);
        least.y.push_back(so_far);
        all.x.push_back(e.index);
        all.y.push_back(worst);
      }
      if (least.x.empty())
        throw Error(fmt::format(
            "convergence plot '{}': run '{}' has no feasible evaluation and no constraint values",
            title, label));
      LinesOptions o;
      o.points = true;
      plot_lines({least, all}, "Evaluation", "Largest constraint value max_k c_k (> 0: violated)",
                 title + " (no feasible point)", out_base, o);
      return;
    }
    s.push_back(std::move(best));
    if (runs.size() == 1) s.push_back(std::move(each));
  }
  LinesOptions o;
  o.points = runs.size() == 1;
  plot_lines(s, "Evaluation", ylabel, title, out_base, o);
}

}  // namespace pkmlab
