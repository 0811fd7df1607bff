#include "experiments/plots/plot.hpp"

#include <gnuplot-iostream.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <system_error>

#include "core/errors.hpp"
#include "experiments/io/csv_read.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/io/tracking_io.hpp"

#ifndef PKMLAB_GNUPLOT
#define PKMLAB_GNUPLOT "gnuplot"
#endif

namespace pkmlab {

namespace fs = std::filesystem;

const char* default_gnuplot_executable() { return PKMLAB_GNUPLOT; }

namespace {

// A string for /bin/sh: single-quoted.
std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

// A gnuplot single-quoted string (no escapes inside but '' for a quote); control characters,
// which cannot appear on one gnuplot command line, become spaces.
std::string gp_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'')
      out += "''";
    else if (static_cast<unsigned char>(c) < 0x20)
      out += ' ';
    else
      out += c;
  }
  return out + "'";
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool starts_with_file(const std::string& path, std::string_view magic) {
  std::ifstream in(path, std::ios::binary);
  std::string head(magic.size(), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  return in && head == magic;
}

std::uintmax_t file_size_or_zero(const std::string& path) {
  std::error_code ec;
  const auto n = fs::file_size(path, ec);
  return ec ? 0 : n;
}

void remove_quietly(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

// The last part of gnuplot's log, for an error message.
std::string log_excerpt(const std::string& log) {
  std::string s = log;
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  constexpr std::size_t kMax = 1500;
  if (s.size() > kMax) s = "..." + s.substr(s.size() - kMax);
  return s.empty() ? "(no output)" : s;
}

constexpr const char* kStatusTag = "PKMLAB_GNUPLOT_STATUS ";
constexpr std::string_view kPngMagic = "\x89PNG\r\n\x1a\n";
constexpr std::string_view kPdfMagic = "%PDF";
constexpr std::string_view kGifMagic = "GIF89a";

using Body = std::function<void(Gnuplot&)>;

}  // namespace

void fix_pdf_creation_date(const std::string& path) {
  const std::string pdf = slurp(path);
  static constexpr std::string_view kKey = "/CreationDate (D:";
  const std::size_t at = pdf.find(kKey);
  if (at == std::string::npos) return;
  const std::size_t digits = at + kKey.size();
  std::size_t n = 0;
  while (digits + n < pdf.size() && n < 14 && pdf[digits + n] >= '0' && pdf[digits + n] <= '9') ++n;
  if (n != 14) throw Error("'" + path + "': a /CreationDate that is not D:YYYYMMDDHHmmSS");
  // SOURCE_DATE_EPOCH (reproducible-builds.org) when set, else the epoch itself.
  std::time_t when = 0;
  if (const char* sde = std::getenv("SOURCE_DATE_EPOCH")) {
    char* end = nullptr;
    const long long v = std::strtoll(sde, &end, 10);
    if (end != sde && *end == '\0' && v >= 0) when = static_cast<std::time_t>(v);
  }
  std::tm tm{};
  ::gmtime_r(&when, &tm);
  char stamp[32];
  if (std::strftime(stamp, sizeof stamp, "%Y%m%d%H%M%S", &tm) != 14) return;
  // The same length in place: every byte offset of the PDF (its xref table) stays valid.
  std::FILE* f = std::fopen(path.c_str(), "r+b");
  if (f == nullptr) throw Error("cannot rewrite '" + path + "': " + std::strerror(errno));
  const bool ok =
      std::fseek(f, static_cast<long>(digits), SEEK_SET) == 0 && std::fwrite(stamp, 1, 14, f) == 14;
  if (std::fclose(f) != 0 || !ok)
    throw Error("cannot rewrite '" + path + "': " + std::strerror(errno));
}

namespace {

// One output file of a gnuplot session: its extension, the terminal that writes it, the
// signature the file must start with.
struct Output {
  std::string extension;  // ".png"
  std::string terminal;   // "pngcairo size 900,1000 noenhanced font ..."
  std::string_view magic;
  std::string name;  // "PNG", for messages
};

// Runs one gnuplot session that draws `body` into each output in turn (temporary names), checks
// the result and renames every file into place (all or none). `what` describes the figure.
void render_outputs(const std::string& out_base, const std::string& what, const FigureOptions& opt,
                    const std::vector<Output>& outputs, const Body& body) {
  if (out_base.empty()) throw Error(what + ": empty output name");
  if (opt.width_px < 100 || opt.height_px < 100 || opt.width_px > 20000 || opt.height_px > 20000)
    throw Error(what + ": figure size " + std::to_string(opt.width_px) + "x" +
                std::to_string(opt.height_px) + " px out of range [100, 20000]");
  std::vector<std::string> paths, tmps;
  std::string names;
  for (const Output& o : outputs) {
    paths.push_back(out_base + o.extension);
    names += (names.empty() ? "'" : " / '") + paths.back() + "'";
  }
  const std::string figure = "figure " + names + " (" + what + ")";

  const fs::path parent = fs::path(out_base).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec)
      throw Error(figure + ": cannot create directory '" + parent.string() + "': " + ec.message());
  }

  // Every temporary is created here, exclusively (a planted link is never written through);
  // gnuplot and the shell then reopen these regular files of ours by name.
  std::string log_tmp;
  const auto cleanup = [&] {
    for (const std::string& t : tmps) remove_quietly(t);
    if (!log_tmp.empty()) remove_quietly(log_tmp);
  };
  try {
    for (const std::string& p : paths) {
      const CreatedTemporary t = create_temporary_file(p);
      ::close(t.fd);
      tmps.push_back(t.path);
    }
    const CreatedTemporary log = create_temporary_file(out_base + ".gnuplot.log");
    ::close(log.fd);
    log_tmp = log.path;
  } catch (const Error& e) {
    cleanup();
    throw Error(figure + ": " + e.what());
  }

  const std::string exe = opt.gnuplot.empty() ? default_gnuplot_executable() : opt.gnuplot;
  // gnuplot's output goes to the log. If gnuplot stops reading early (not found, crashed), cat
  // drains its input, so the writes below never meet a closed pipe (SIGPIPE).
  const std::string cmd =
      "{ " + sh_quote(exe) + "; cat >/dev/null; } >" + sh_quote(log_tmp) + " 2>&1";

  // `reset` (at the start of each body) clears gnuplot's error state, so the state is printed
  // before and after each body: two lines per output, each of which must report 0.
  const auto status = [](Gnuplot& gp, const std::string& step) {
    gp << "print sprintf('" << kStatusTag << "%d " << step << ": %s', GPVAL_ERRNO, GPVAL_ERRMSG)\n";
  };
  try {
    Gnuplot gp(cmd);
    gp << "set encoding utf8\n";
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      gp << "set terminal " << outputs[k].terminal << "\n";
      gp << "set output " << gp_quote(tmps[k]) << "\n";
      status(gp, outputs[k].extension.substr(1) + " setup");
      body(gp);
      gp << "set output\n";
      status(gp, outputs[k].extension.substr(1));
    }
    gp.flush();
  } catch (const std::exception& e) {  // e.g. popen failed
    cleanup();
    throw Error(figure + ": cannot run gnuplot '" + exe + "': " + e.what());
  }
  // The Gnuplot object is destroyed (pclose waited for gnuplot): the files are complete.

  const std::string log = slurp(log_tmp);
  std::size_t checks = 0;
  bool gnuplot_error = false;
  for (std::size_t at = log.find(kStatusTag); at != std::string::npos;
       at = log.find(kStatusTag, at + 1)) {
    ++checks;
    if (log.compare(at + std::strlen(kStatusTag), 2, "0 ") != 0) gnuplot_error = true;
  }
  std::string problem;
  if (gnuplot_error) {
    problem = "gnuplot reported an error";
  } else if (checks < 2 * outputs.size()) {
    problem = "gnuplot '" + exe + "' did not finish the script";
  } else {
    for (std::size_t k = 0; k < outputs.size() && problem.empty(); ++k) {
      const std::string& kind = outputs[k].name;
      if (file_size_or_zero(tmps[k]) == 0)
        problem = "gnuplot wrote no " + kind;
      else if (!starts_with_file(tmps[k], outputs[k].magic))
        problem = "the " + kind + " output is not a " + kind + " file";
    }
  }
  if (!problem.empty()) {
    cleanup();
    throw Error(figure + ": " + problem + "; gnuplot said: " + log_excerpt(log));
  }

  try {
    for (std::size_t k = 0; k < outputs.size(); ++k)
      if (outputs[k].magic == kPdfMagic) fix_pdf_creation_date(tmps[k]);
    for (std::size_t k = 0; k < outputs.size(); ++k) commit_file(tmps[k], paths[k]);
  } catch (const Error& e) {
    cleanup();
    throw Error(figure + ": " + e.what());
  }
  remove_quietly(log_tmp);
}

// The figures: `body` drawn into out_base.png (pngcairo) and out_base.pdf (pdfcairo), the PDF
// of the same aspect at 150 px per inch.
void render_png_pdf(const std::string& out_base, const std::string& what, const FigureOptions& opt,
                    const std::string& terminal_options, const Body& body) {
  const double w_in = opt.width_px / 150.0, h_in = opt.height_px / 150.0;
  std::ostringstream png, pdf;
  png << "pngcairo size " << opt.width_px << "," << opt.height_px << " " << terminal_options
      << " font 'DejaVu Sans,11' linewidth 1";
  pdf << "pdfcairo size " << w_in << "in," << h_in << "in " << terminal_options
      << " font 'DejaVu Sans,9' linewidth 0.7";
  render_outputs(out_base, what, opt,
                 {{".png", png.str(), kPngMagic, "PNG"}, {".pdf", pdf.str(), kPdfMagic, "PDF"}},
                 body);
}

using XY = std::vector<std::pair<double, double>>;

XY zip_scaled(const std::vector<double>& x, const std::vector<double>& y, double scale) {
  XY out;
  out.reserve(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) out.emplace_back(x[k], scale * y[k]);
  return out;
}

// Line styles shared by the figures: colour-blind-safe colours, distinct dashes for print.
const char* const kColors[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                               "#E69F00", "#56B4E9", "#000000", "#F0E442"};
constexpr int kDashes[] = {1, 2, 4, 5, 3, 1, 2, 4};

std::string line_style(std::size_t i) {
  const std::size_t k = i % (sizeof kDashes / sizeof kDashes[0]);
  return "lc rgb '" + std::string(kColors[k]) + "' dt " + std::to_string(kDashes[k]) + " lw 1.6";
}

// The checks every line plot makes of its series (naming the series and the index).
void check_series(const std::string& what, const std::string& out_base,
                  const std::vector<Series>& series) {
  if (series.empty()) throw Error(what + " ('" + out_base + "'): no series");
  for (std::size_t s = 0; s < series.size(); ++s) {
    const Series& ser = series[s];
    const std::string name = "series " + std::to_string(s + 1) + " ('" + ser.label + "')";
    if (ser.x.empty()) throw Error(what + ": " + name + " has no samples");
    if (ser.x.size() != ser.y.size())
      throw Error(what + ": " + name + " has " + std::to_string(ser.x.size()) + " x and " +
                  std::to_string(ser.y.size()) + " y values");
    for (std::size_t k = 0; k < ser.x.size(); ++k)
      if (!std::isfinite(ser.x[k]) || !std::isfinite(ser.y[k]))
        throw Error(what + ": " + name + " has a non-finite value at index " + std::to_string(k));
  }
}

}  // namespace

void plot_tracking_figure(const std::string& csv_path, const std::string& out_base,
                          const std::string& title, const TaskSpace& space,
                          const JointInfos& joints, const FigureOptions& options) {
  CsvReadOptions ro;
  ro.expect_header = tracking_csv_header(space, static_cast<int>(joints.size()));
  const CsvTable tab = read_csv(csv_path, ro);
  if (tab.rows() < 2)
    throw Error(csv_path + ": " + std::to_string(tab.rows()) +
                " data rows; a tracking figure needs at least 2");
  const std::vector<double>& t = tab.column("t");
  for (std::size_t r = 1; r < t.size(); ++r)
    if (!(t[r] > t[r - 1]))
      throw Error(csv_path + ":" + std::to_string(tab.line_of_row(r)) +
                  ": column 1 ('t'): time does not increase (" + std::to_string(t[r - 1]) +
                  " then " + std::to_string(t[r]) + ")");

  struct TrackingPanel {
    std::string ylabel;
    std::vector<std::pair<std::string, std::string>> curves;  // column, legend (enhanced)
    double scale;
  };
  // The errors' panels from the task space's coordinates: translations (mm, mm/s) and, with
  // orientation, rotations (mrad, mrad/s); then one panel per kind of joint effort.
  std::vector<TrackingPanel> panels;
  for (const bool rate : {false, true}) {
    for (const bool rotation : {false, true}) {
      TrackingPanel p{"", {}, 1e3};
      for (const TaskCoordinate& c : space.coordinates()) {
        if (c.rotation != rotation) continue;
        const std::string sub = c.rate_name.size() == 1 ? c.rate_name : "{" + c.rate_name + "}";
        p.curves.emplace_back((rate ? "edot_" : "e_") + c.rate_name, (rate ? "ė_" : "e_") + sub);
        p.scale = c.to_error;
        const std::string unit = c.error_unit + (rate ? "/s" : "");
        p.ylabel = (rate       ? rotation ? "Angular velocity error (" : "Velocity error ("
                    : rotation ? "Orientation error ("
                               : "Position error (") +
                   unit + ")";
      }
      if (!p.curves.empty()) panels.push_back(std::move(p));
    }
  }
  for (const bool torque : {false, true}) {
    TrackingPanel p{torque ? "Joint torque (N m)" : "Actuation force (N)", {}, 1.0};
    for (std::size_t i = 0; i < joints.size(); ++i)
      if ((joints[i].force_unit == "N m") == torque)
        p.curves.emplace_back("f" + std::to_string(i + 1),
                              (torque ? "τ_" : "f_") + std::to_string(i + 1));
    if (!p.curves.empty()) panels.push_back(std::move(p));
  }
  std::vector<std::vector<XY>> data;
  for (const TrackingPanel& p : panels) {
    data.emplace_back();
    for (const auto& c : p.curves)
      data.back().push_back(zip_scaled(t, tab.column(c.first), p.scale));
  }

  const Body body = [&](Gnuplot& gp) {
    gp << "reset\nset encoding utf8\n";
    gp << "set multiplot layout " << panels.size() << ",1 title " << gp_quote(title)
       << " noenhanced\n";
    gp << "set xrange [" << t.front() << ":" << t.back() << "]\n";
    gp << "set xlabel 'Time (s)'\n";
    gp << "set grid xtics ytics lc rgb '#d0d0d0' lw 1 dt 1\n";
    gp << "set key outside right center vertical Left reverse samplen 2.5\n";
    gp << "set lmargin 10\nset rmargin 11\n";
    gp << "set format y '%g'\n";
    gp << "set tics nomirror out\nset border 3\n";
    gp << "set offsets 0, 0, graph 0.05, graph 0.05\n";
    for (std::size_t p = 0; p < panels.size(); ++p) {
      gp << "set ylabel " << gp_quote(panels[p].ylabel) << "\n";
      gp << "plot ";
      for (std::size_t c = 0; c < panels[p].curves.size(); ++c) {
        if (c > 0) gp << ", ";
        gp << "'-' using 1:2 with lines " << line_style(c) << " title "
           << gp_quote(panels[p].curves[c].second);
      }
      gp << "\n";
      for (const XY& xy : data[p]) gp.send1d(xy);
    }
    gp << "unset multiplot\n";
  };
  render_png_pdf(out_base, "tracking figure '" + title + "' from CSV '" + csv_path + "'", options,
                 "enhanced", body);
}

void plot_lines(const std::vector<Series>& series, const std::string& xlabel,
                const std::string& ylabel, const std::string& title, const std::string& out_base,
                const LinesOptions& options) {
  const std::string what = "line plot '" + title + "'";
  check_series(what, out_base, series);
  const auto check_range = [&](const std::optional<std::pair<double, double>>& r,
                               const char* axis) {
    if (r && !(std::isfinite(r->first) && std::isfinite(r->second) && r->first < r->second))
      throw Error(what + ": bad " + axis + " range [" + std::to_string(r->first) + ", " +
                  std::to_string(r->second) + "]");
  };
  check_range(options.xrange, "x");
  check_range(options.yrange, "y");

  const Body body = [&](Gnuplot& gp) {
    gp << "reset\nset encoding utf8\n";
    gp << "set title " << gp_quote(title) << "\n";
    gp << "set xlabel " << gp_quote(xlabel) << "\nset ylabel " << gp_quote(ylabel) << "\n";
    gp << "set grid xtics ytics lc rgb '#d0d0d0' lw 1 dt 1\n";
    gp << "set key outside right top vertical Left reverse samplen 2.5\n";
    gp << "set format x '%g'\nset format y '%g'\n";
    gp << "set tics nomirror out\nset border 3\n";
    if (options.xrange)
      gp << "set xrange [" << options.xrange->first << ":" << options.xrange->second << "]\n";
    if (options.yrange)
      gp << "set yrange [" << options.yrange->first << ":" << options.yrange->second << "]\n";
    gp << "plot ";
    for (std::size_t s = 0; s < series.size(); ++s) {
      if (s > 0) gp << ", ";
      const bool pts = options.points || series[s].x.size() == 1;
      gp << "'-' using 1:2 with " << (pts ? "linespoints pt 7 ps 0.6 " : "lines ") << line_style(s)
         << " title " << gp_quote(series[s].label);
    }
    gp << "\n";
    for (const Series& ser : series) gp.send1d(zip_scaled(ser.x, ser.y, 1.0));
  };
  render_png_pdf(out_base, what, options.figure, options.enhanced_text ? "enhanced" : "noenhanced",
                 body);
}

void plot_panels(const std::vector<Panel>& panels, int columns, const std::string& xlabel,
                 const std::string& ylabel, const std::string& title, const std::string& out_base,
                 const FigureOptions& figure) {
  const std::string what = "panels '" + title + "'";
  if (panels.empty()) throw Error(what + " ('" + out_base + "'): no panel");
  if (columns < 1) throw Error(what + ": columns must be at least 1");
  for (const Panel& p : panels)
    check_series(what + ", panel '" + p.title + "'", out_base, p.series);
  const std::size_t cols = static_cast<std::size_t>(columns);
  const std::size_t rows = (panels.size() + cols - 1) / cols;
  const Body body = [&](Gnuplot& gp) {
    gp << "reset\nset encoding utf8\n";
    gp << "set multiplot layout " << rows << "," << cols << " rowsfirst title " << gp_quote(title)
       << "\n";
    gp << "set grid xtics ytics lc rgb '#d0d0d0' lw 1 dt 1\n";
    gp << "set key inside right top vertical Left reverse samplen 2.5 font ',8'\n";
    gp << "set format x '%g'\nset format y '%g'\nset tics nomirror out\nset border 3\n";
    gp << "set ylabel " << gp_quote(ylabel) << "\n";
    for (std::size_t i = 0; i < panels.size(); ++i) {
      const Panel& p = panels[i];
      gp << "set title " << gp_quote(p.title) << "\n";
      gp << "set xlabel " << gp_quote(i + cols >= panels.size() ? xlabel : "") << "\n";
      gp << "plot ";
      for (std::size_t s = 0; s < p.series.size(); ++s)
        gp << (s > 0 ? ", " : "") << "'-' using 1:2 with lines " << line_style(s) << " title "
           << gp_quote(p.series[s].label);
      gp << "\n";
      for (const Series& ser : p.series) gp.send1d(zip_scaled(ser.x, ser.y, 1.0));
    }
    gp << "unset multiplot\n";
  };
  render_png_pdf(out_base, what, figure, "noenhanced", body);
}

void render_gnuplot_figure(const std::string& out_base, const std::string& what,
                           const std::string& body, const FigureOptions& options,
                           const std::string& terminal_options) {
  render_png_pdf(out_base, what, options, terminal_options, [&](Gnuplot& gp) { gp << body; });
}

void render_gnuplot_animation(const std::string& out_base, const std::string& what,
                              const std::string& frames, const FigureOptions& options,
                              int delay_cs) {
  if (delay_cs < 1 || delay_cs > 1000)
    throw Error(what + ": frame delay " + std::to_string(delay_cs) +
                " (1/100 s) out of range [1, 1000]");
  std::ostringstream gif;
  gif << "gif animate delay " << delay_cs << " loop 0 optimize size " << options.width_px << ","
      << options.height_px << " noenhanced font 'DejaVuSans,10'";
  render_outputs(out_base, what, options, {{".gif", gif.str(), kGifMagic, "GIF"}},
                 [&](Gnuplot& gp) { gp << frames; });
}

std::string gnuplot_quote(const std::string& s) { return gp_quote(s); }

}  // namespace pkmlab
