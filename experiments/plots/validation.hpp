// The figures of the model validation (Figs. 4-6), of w for control (Fig. 15) and the
// convergence plots of the NLopt studies, drawn with plot_lines (PNG + PDF, both or neither).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/task_space.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

// How Figs. 4-6 name the path, the actuation and the deviation (the defaults: the 3-PRC's).
struct ValidationLabels {
  std::string path = "Eq. 21";
  std::string actuation = "Actuation force (N)";
  std::string actuation_plural = "actuation forces";
  std::string deviation = "100 (f_model - f_prototype) / f_prototype";
  std::string deviation_axis = "Deviation of the model's force (%)";
};

// Fig. 4: the actuator forces of the prototype and of the simplified model at w, against time.
void plot_fig4(const std::vector<double>& t, const std::vector<JointVector>& f_prototype,
               const std::vector<JointVector>& f_model, double w, const std::string& out_base,
               const ValidationLabels& labels = {});

// Fig. 5: the range [min, max] of the deviation over legs and time against w, with a vertical
// mark at each optimum (label, w, its min and max deviation).
struct WMark {
  std::string label;
  double w = 0, min = 0, max = 0;
};
void plot_fig5(const std::vector<double>& w, const std::vector<double>& dev_min,
               const std::vector<double>& dev_max, const std::vector<WMark>& marks,
               const std::string& out_base, const ValidationLabels& labels = {});

// Fig. 6: the deviation of each leg against time at the optimal w (described in `what`).
void plot_fig6(const std::vector<double>& t, const std::vector<JointVector>& deviation,
               const std::string& what, const std::string& out_base,
               const ValidationLabels& labels = {});

// Fig. 15: PBRC's e_max and e_tol (mm) against the controller's w, one pair of curves per
// uncertainty factor (the first is the optimised one), with the optimum marked.
struct Fig15Curves {
  double factor = 0.8;
  std::vector<double> w, e_max_mm, e_tol_mm;
};
void plot_fig15(const std::vector<Fig15Curves>& curves, double w_star, double e_max_star_mm,
                const std::string& out_base);

// The best feasible objective so far against the evaluation number, one curve per run (and,
// for a single run, the objective of each feasible evaluation). `ylabel` is printed as given.
// A single run without a feasible evaluation is drawn as its largest constraint value per
// evaluation (and the smallest so far) instead.
void plot_convergence(const std::vector<std::pair<std::string, const OptResult*>>& runs,
                      const std::string& ylabel, const std::string& title,
                      const std::string& out_base);

}  // namespace pkmlab
