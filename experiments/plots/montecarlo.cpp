// Monte-Carlo figures. gnuplot runs on a script file (batch mode: an error ends it with a
// non-zero status), the data in files beside it, all in a temporary folder next to the output;
// the PNG and the PDF are renamed into place only when gnuplot succeeded and both files carry
// their signatures.
#include "experiments/plots/montecarlo.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/plots/plot.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

const char* const kColors[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                               "#E69F00", "#56B4E9", "#000000", "#F0E442"};

std::string color(std::size_t i) { return kColors[i % (sizeof kColors / sizeof kColors[0])]; }

// Point types that stay distinguishable where the clouds overlap: open circle, cross, filled
// square, open triangle, ...
int point_type(std::size_t i) {
  constexpr int kTypes[] = {6, 2, 5, 8, 1, 12, 3, 10};
  return kTypes[i % (sizeof kTypes / sizeof kTypes[0])];
}

std::string q(const std::string& s) { return gnuplot_quote(s); }

// Files of one figure: write_data() into the temporary folder, then render(body).
class Figure {
 public:
  explicit Figure(std::string out_base) : out_base_(std::move(out_base)) {
    const fs::path parent = fs::path(out_base_).parent_path();
    std::error_code ec;
    if (!parent.empty()) fs::create_directories(parent, ec);
    if (ec) throw Error("figure '" + out_base_ + "': cannot create '" + parent.string() + "'");
    tmp_ = create_temporary_directory(out_base_);  // new, never a planted name
  }
  ~Figure() {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;

  // A data file of rows of numbers; returns its path (quoted for gnuplot).
  std::string write_data(const std::string& name, const std::vector<std::vector<double>>& rows) {
    const fs::path p = tmp_ / name;
    std::ofstream out(p);
    for (const auto& row : rows) {
      for (std::size_t i = 0; i < row.size(); ++i) out << (i ? " " : "") << format_double(row[i]);
      out << "\n";
    }
    if (!out) throw Error("figure '" + out_base_ + "': cannot write '" + p.string() + "'");
    return q(p.string());
  }

  void render(const std::string& body, int width_px, int height_px) {
    FigureOptions opt;
    opt.width_px = width_px;
    opt.height_px = height_px;
    render_gnuplot_figure(out_base_, "Monte-Carlo figure", body, opt, "noenhanced");
  }

 private:
  std::string out_base_;
  fs::path tmp_;
};

void check_samples(const std::vector<ControllerSample>& s, const std::string& what, bool with_x) {
  if (s.empty()) throw Error(what + ": no controllers");
  for (const ControllerSample& c : s) {
    if (c.values.empty()) throw Error(what + ": no successful trial of " + c.label);
    if (with_x && c.x.size() != c.values.size())
      throw Error(what + ": x and values differ in size for " + c.label);
    for (double v : c.values)
      if (!std::isfinite(v)) throw Error(what + ": non-finite value for " + c.label);
    for (double v : c.x)
      if (!std::isfinite(v)) throw Error(what + ": non-finite x for " + c.label);
  }
}

bool all_positive(const std::vector<ControllerSample>& s) {
  for (const ControllerSample& c : s)
    for (double v : c.values)
      if (!(v > 0.0)) return false;
  return true;
}

const char* kStyle =
    "set grid xtics ytics mxtics mytics lc rgb '#d8d8d8' lw 1 dt 1\n"
    "set tics nomirror out\nset border 3\nset format x '%g'\nset format y '%g'\n";

}  // namespace

void plot_distribution(const std::vector<ControllerSample>& samples, const std::string& metric,
                       const std::string& title, const std::string& out_base) {
  check_samples(samples, "distribution figure '" + out_base + "'", false);
  Figure fig(out_base);
  const bool log = all_positive(samples);
  std::vector<std::string> box, ecdf;
  for (std::size_t c = 0; c < samples.size(); ++c) {
    std::vector<double> v = samples[c].values;
    std::sort(v.begin(), v.end());
    std::vector<std::vector<double>> rows, steps;
    for (double x : v) rows.push_back({x});
    steps.push_back({v.front(), 0.0});
    for (std::size_t i = 0; i < v.size(); ++i)
      steps.push_back({v[i], static_cast<double>(i + 1) / static_cast<double>(v.size())});
    box.push_back(fig.write_data(fmt::format("box{}.dat", c), rows));
    ecdf.push_back(fig.write_data(fmt::format("ecdf{}.dat", c), steps));
  }
  std::ostringstream b;
  b << "reset\nset encoding utf8\n";
  b << "set multiplot layout 2,1 title " << q(title) << "\n" << kStyle;
  b << "set style fill solid 0.3 border\nset style boxplot outliers pointtype 7\n"
       "set boxwidth 0.5\nset pointsize 0.4\n";
  b << "set xrange [0.4:" << static_cast<double>(samples.size()) + 0.6 << "]\nset xtics (";
  for (std::size_t c = 0; c < samples.size(); ++c)
    b << (c ? ", " : "") << q(samples[c].label) << " " << c + 1;
  b << ")\nunset mxtics\n";
  if (log) b << "set logscale y\n";
  b << "set ylabel " << q(metric) << "\nset key off\nplot ";
  for (std::size_t c = 0; c < samples.size(); ++c)
    b << (c ? ", " : "") << box[c] << " using (" << c + 1 << "):1 with boxplot lc rgb '" << color(c)
      << "'";
  b << "\n";
  b << "unset logscale\nset autoscale x\nset xtics autofreq\nset mxtics\nset pointsize 1\n";
  if (log) b << "set logscale x\n";
  b << "set xlabel " << q(metric) << "\nset ylabel 'fraction of trials <= x'\n";
  b << "set yrange [0:1.02]\nset key bottom right Left reverse samplen 2.5\nplot ";
  for (std::size_t c = 0; c < samples.size(); ++c)
    b << (c ? ", " : "") << ecdf[c] << " using 1:2 with steps lw 1.8 lc rgb '" << color(c)
      << "' title " << q(samples[c].label);
  b << "\nunset multiplot\n";
  fig.render(b.str(), 900, 1000);
}

void plot_scatter(const std::vector<std::vector<ControllerSample>>& panels,
                  const std::vector<std::string>& xlabels, const std::string& metric,
                  const std::string& title, const std::string& out_base) {
  if (panels.empty() || panels.size() != xlabels.size())
    throw Error("scatter figure '" + out_base + "': need one x label per panel");
  for (const auto& p : panels) check_samples(p, "scatter figure '" + out_base + "'", true);
  Figure fig(out_base);
  std::ostringstream b;
  b << "reset\nset encoding utf8\n";
  b << "set multiplot layout " << panels.size() << ",1 title " << q(title) << "\n" << kStyle;
  b << "set ylabel " << q(metric) << "\nset key outside right top vertical Left reverse\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const bool log = all_positive(panels[p]);
    b << (log ? "set logscale y\n" : "unset logscale y\n");
    b << "set xlabel " << q(xlabels[p]) << "\nplot ";
    for (std::size_t c = 0; c < panels[p].size(); ++c) {
      const ControllerSample& s = panels[p][c];
      std::vector<std::vector<double>> rows;
      for (std::size_t i = 0; i < s.values.size(); ++i) rows.push_back({s.x[i], s.values[i]});
      b << (c ? ", " : "") << fig.write_data(fmt::format("s{}_{}.dat", p, c), rows)
        << " using 1:2 with points pt " << point_type(c) << " ps 0.45 lc rgb '" << color(c)
        << "' title " << q(s.label);
    }
    b << "\n";
  }
  b << "unset multiplot\n";
  fig.render(b.str(), 900, 450 * static_cast<int>(panels.size()) + 100);
}

}  // namespace pkmlab
