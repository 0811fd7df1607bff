// Figures through gnuplot (gnuplot-iostream, data sent inline): each figure is written as
// out_base + ".png" (pngcairo) and out_base + ".pdf" (pdfcairo).
//
// Both files are rendered into temporary files beside the output and renamed over it only when
// gnuplot reported no error (GPVAL_ERRNO == 0, printed at the end of the session) and both files
// exist, are non-empty and start with the PNG / PDF signature: a failed plot leaves no figure
// (nor half of one) behind. gnuplot's messages are collected in a temporary log and quoted in
// the pkmlab::Error thrown on failure, which names the figure and, where there is one, the CSV.
//
// The gnuplot executable is the compile definition PKMLAB_GNUPLOT (a path string; "gnuplot"
// from PATH without it), or FigureOptions::gnuplot.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/machine.hpp"

namespace pkmlab {

// Rewrites the PDF's /CreationDate (cairo 1.16 writes the wall clock even with SOURCE_DATE_EPOCH)
// to SOURCE_DATE_EPOCH, or 1970-01-01 00:00:00 UTC without it, in place: the field keeps its
// length, so the PDF's byte offsets stay valid and the same figure gives the same bytes.
void fix_pdf_creation_date(const std::string& path);

// The gnuplot used when FigureOptions::gnuplot is empty.
const char* default_gnuplot_executable();

struct FigureOptions {
  std::string gnuplot;  // executable; empty = default_gnuplot_executable()
  int width_px = 900;   // PNG size; the PDF gets the same aspect at 150 px per inch
                        // (900x1000 px: 6 x 6.67 in, 9 pt text)
  int height_px = 1000;
};

// The paper's tracking figure (Figs. 9, 11, 12, 14): stacked panels against time (s), from a
// closed-loop time series of a machine with the task space `space` and the actuated joints
// `joints` (a CSV with exactly tracking_csv_header(space, joints.size()),
// experiments/io/tracking_io.hpp):
//   position error e_x, e_y, e_z (mm); with orientation, the orientation error e_rx.. (mrad);
//   velocity error (mm/s); with orientation, the angular velocity error (mrad/s);
//   actuation forces f_1.. (N) of the prismatic joints; joint torques tau_1.. (N m) of the
//   revolute ones (the Delta's).
// `title` is printed literally (no markup).
// Throws pkmlab::Error for a missing CSV, another header, a non-numeric, empty or non-finite
// cell (naming file, line and column), fewer than 2 rows or a time column that does not
// increase, and for a failed rendering (naming the figure and the CSV).
void plot_tracking_figure(const std::string& csv_path, const std::string& out_base,
                          const std::string& title, const TaskSpace& space,
                          const JointInfos& joints, const FigureOptions& options = {});

// A general line plot for later figures.
struct Series {
  std::string label;
  std::vector<double> x, y;
};

struct LinesOptions {
  FigureOptions figure{"", 900, 600};
  bool enhanced_text = false;  // false: labels are literal; true: gnuplot markup (e_x, f_{1})
  std::optional<std::pair<double, double>> xrange, yrange;  // default: autoscale
  bool points = false;  // draw markers at the samples as well as lines
};

// One panel with one curve per series. Throws pkmlab::Error for no series, a series with no
// samples, x and y of different sizes, a non-finite value (naming the series and the index), a
// bad range, or a failed rendering (naming the figure).
void plot_lines(const std::vector<Series>& series, const std::string& xlabel,
                const std::string& ylabel, const std::string& title, const std::string& out_base,
                const LinesOptions& options = {});

// Panels in a grid of `columns` columns (row by row), each with its title, its curves (styled by
// their index, the same in every panel) and its key; one x label under the grid and one y label
// per panel. Checked as plot_lines (and: no panel, a panel without a series, columns < 1).
struct Panel {
  std::string title;
  std::vector<Series> series;
};
void plot_panels(const std::vector<Panel>& panels, int columns, const std::string& xlabel,
                 const std::string& ylabel, const std::string& title, const std::string& out_base,
                 const FigureOptions& figure = {"", 1000, 1000});

// The engine under every figure: gnuplot commands `body` drawn twice, into out_base.png
// (pngcairo) and out_base.pdf (pdfcairo), both or neither, gnuplot's error state checked after
// each; a failure throws pkmlab::Error naming `what` and quoting gnuplot's log.
void render_gnuplot_figure(const std::string& out_base, const std::string& what,
                           const std::string& body, const FigureOptions& options = {},
                           const std::string& terminal_options = "noenhanced");

// An animated GIF (gnuplot's gif terminal, libgd) out_base + ".gif": `frames` holds one plot
// command per frame (each after its data), checked and committed like the figures above.
// `delay_cs` is the time per frame in 1/100 s.
void render_gnuplot_animation(const std::string& out_base, const std::string& what,
                              const std::string& frames, const FigureOptions& options,
                              int delay_cs);

// A gnuplot single-quoted string ('' for a quote; control characters become spaces).
std::string gnuplot_quote(const std::string& s);

}  // namespace pkmlab
