// Figures of a Monte-Carlo study (gnuplot; each as out_base.png and out_base.pdf, both or neither):
// the distribution of a metric per controller (box plot and ECDF) and the metric against an
// uncertain quantity (scatter).
#pragma once

#include <string>
#include <vector>

namespace pkmlab {

struct ControllerSample {
  std::string label;
  std::vector<double> values;  // one per successful trial (finite)
  std::vector<double> x;       // scatter only: the quantity on the x axis, aligned with values
};

// Two panels: a box plot per controller (box: p25-p75, line: median, whiskers: 1.5 IQR, points:
// outliers) and the empirical distribution functions. Log scale when every value is positive.
// Throws pkmlab::Error for no controllers, an empty or non-finite sample, or a failed rendering.
void plot_distribution(const std::vector<ControllerSample>& samples, const std::string& metric,
                       const std::string& title, const std::string& out_base);

// One scatter panel per x quantity: `panels[i]` holds the samples (values against x) and
// `xlabels[i]` its axis label; the metric (y) on a log scale when positive.
void plot_scatter(const std::vector<std::vector<ControllerSample>>& panels,
                  const std::vector<std::string>& xlabels, const std::string& metric,
                  const std::string& title, const std::string& out_base);

}  // namespace pkmlab
