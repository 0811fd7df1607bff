// Figures (gnuplot) and the CSV reader they share.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/machine.hpp"
#include "core/task_space.hpp"
#include "core/types.hpp"
#include "experiments/io/csv_read.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/tracking_io.hpp"
#include "experiments/plots/plot.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

namespace fs = std::filesystem;

class PlotTest : public ::testing::Test {
 protected:
  // Each test is a run of its own: the inputs an earlier one read may be written here.
  void SetUp() override { clear_inputs(); }
  void TearDown() override {
    if (HasFailure()) tmp_.keep();  // kept for inspection on failure
  }

  std::string path(const std::string& name) const { return tmp_.file(name); }

  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

  static std::string slurp(const std::string& p) { return testing::slurp(p); }
  static void spit(const std::string& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
  }

  // A closed-loop-like time series: 2 s at 5 ms, decaying transient plus a periodic error.
  static void write_tracking_csv(const std::string& p, std::size_t n = 401) {
    AtomicFile f(p);
    CsvWriter w(f.stream());
    w.header(tracking_csv_header(TaskSpace::translation(), 3));
    for (std::size_t k = 0; k < n; ++k) {
      const double t = 0.005 * static_cast<double>(k);
      const Vec3 xd(0.025 * (std::sin(2 * kPi * t) - std::sin(kPi * t)),
                    0.3 - 0.025 * (1 - std::cos(kPi * t / 2)),
                    0.025 * (std::sin(2 * kPi * t) + std::sin(kPi * t)));
      Vec3 e, ed, f3;
      for (int i = 0; i < 3; ++i) {
        const double ph = 2.0 * kPi * i / 3.0;
        e[i] = 1e-3 * (std::sin(2 * kPi * t + ph) + 3.0 * (i - 1) * std::exp(-t / 0.1));
        ed[i] = 1e-3 * (2 * kPi * std::cos(2 * kPi * t + ph) - 30.0 * (i - 1) * std::exp(-t / 0.1));
        f3[i] = 40.0 * std::sin(2 * kPi * t + ph) + 20.0 * i;
      }
      const Vec3 x = xd - e;
      w.row({t, xd[0], xd[1], xd[2], x[0], x[1], x[2], e[0], e[1], e[2], ed[0], ed[1], ed[2], f3[0],
             f3[1], f3[2]});
    }
    f.commit();
  }

  // Three prismatic joints (the 3-PRC's kind), for the force panel.
  static JointInfos slides(int n = 3) {
    JointInfos j;
    for (int i = 1; i <= n; ++i)
      j.push_back({std::string("d").append(std::to_string(i)), "m", "N", 0.0, 1.0});
    return j;
  }

  // A 6-DOF run with orientation (R^3 x SO(3)) as the program writes it (write_timeseries_csv):
  // poses of a few degrees, decaying errors, six leg forces.
  static void write_so3_csv(const std::string& p, std::size_t n = 201) {
    const TaskSpace space = TaskSpace::r3_so3();
    SimulationResult r;
    for (std::size_t k = 0; k < n; ++k) {
      Sample& s = r.samples.emplace_back();
      s.t = 0.01 * static_cast<double>(k);
      TaskVector c(6), e(6);
      for (int i = 0; i < 6; ++i) {
        const double wave = std::sin(2 * kPi * s.t + i);
        c(i) = i < 3 ? 0.02 * wave : 5.0 * wave;  // m, deg
        e(i) = 1e-3 * std::exp(-s.t / 0.2) * std::cos(2 * kPi * s.t + i);
      }
      s.xd = space.from_file(c);
      s.x = space.step(s.xd, -e);
      s.e = e;
      s.edot = 10.0 * e;
      s.f = JointVector::Constant(6, 100.0) + 10.0 * e;
    }
    write_timeseries_csv(p, r, space, 6);
  }

  // The CSV text with data row `row` (1-based), column `col` (1-based) replaced by `cell`.
  static std::string with_cell(const std::string& text, std::size_t row, std::size_t col,
                               const std::string& cell) {
    std::istringstream in(text);
    std::string line, out;
    for (std::size_t l = 0; std::getline(in, line); ++l) {
      if (l == row) {
        std::vector<std::string> cells;
        std::stringstream ls(line);
        for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
        cells.at(col - 1) = cell;
        line.clear();
        for (std::size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + cells[i];
      }
      out += line + "\n";
    }
    return out;
  }

  static std::string thrown(const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "<no pkmlab::Error>";
  }

  static bool starts_with(const std::string& s, std::string_view prefix) {
    return s.compare(0, prefix.size(), prefix) == 0;
  }

  void expect_figure(const std::string& base) const {
    const std::string png = slurp(base + ".png"), pdf = slurp(base + ".pdf");
    EXPECT_GT(png.size(), 10000u) << base;  // a real figure, not an empty page
    EXPECT_GT(pdf.size(), 5000u) << base;
    EXPECT_TRUE(starts_with(png, "\x89PNG\r\n\x1a\n")) << base;
    EXPECT_TRUE(starts_with(pdf, "%PDF")) << base;
  }

  testing::TempDir tmp_{"plot"};
  const fs::path& dir_ = tmp_.path();
};

// A script standing in for gnuplot.
std::string fake_gnuplot(const std::string& p, const std::string& body) {
  {
    std::ofstream out(p);
    out << "#!/bin/sh\n" << body << "\n";
  }
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

// ---------------------------------------------------------------------------------------------
// The tracking figure

TEST_F(PlotTest, TrackingFigureWritesPngAndPdf) {
  const std::string csv = path("idc_0.8.csv");
  write_tracking_csv(csv);
  const std::string base = path("fig/fig9");  // the directory is created
  plot_tracking_figure(csv, base, "Fig. 9: IDC, masses x 0.8 (test_plot)", TaskSpace::translation(),
                       slides());
  expect_figure(base);
  // Nothing else is left behind: no temporary figure or log.
  EXPECT_EQ(entries(), (std::vector<std::string>{"fig", "idc_0.8.csv"}));
  std::vector<std::string> figs;
  for (const auto& e : fs::directory_iterator(dir_ / "fig"))
    figs.push_back(e.path().filename().string());
  std::sort(figs.begin(), figs.end());
  EXPECT_EQ(figs, (std::vector<std::string>{"fig9.pdf", "fig9.png"}));

  if (const char* keep = std::getenv("PKMLAB_KEEP_FIGURE")) {  // for looking at it
    fs::copy_file(base + ".png", std::string(keep) + ".png", fs::copy_options::overwrite_existing);
    fs::copy_file(base + ".pdf", std::string(keep) + ".pdf", fs::copy_options::overwrite_existing);
  }
}

// A machine with orientation: five panels (position, orientation, velocity, angular velocity,
// forces) from its CSV; the translational header is refused for it, naming the column.
TEST_F(PlotTest, TrackingFigureWithOrientation) {
  const std::string csv = path("so3.csv");
  write_so3_csv(csv);
  const std::string base = path("so3fig");
  plot_tracking_figure(csv, base, "H1 (test_plot)", TaskSpace::r3_so3(), slides(6));
  expect_figure(base);
  const std::string r3 = path("r3.csv");
  write_tracking_csv(r3, 20);
  const std::string m =
      thrown([&] { plot_tracking_figure(r3, path("no"), "x", TaskSpace::r3_so3(), slides(6)); });
  EXPECT_NE(m.find("r3.csv"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(path("no.png")));
}

TEST_F(PlotTest, TitleWithQuotesAndMarkupIsLiteral) {
  const std::string csv = path("ts.csv");
  write_tracking_csv(csv, 50);
  const std::string base = path("odd");
  plot_tracking_figure(csv, base, "it's \"RIDC(2)\" a_b^c {x} @ & ~ \\n\nnext",
                       TaskSpace::translation(), slides());
  expect_figure(base);
}

TEST_F(PlotTest, MissingCsvThrowsNamingIt) {
  const std::string csv = path("nope.csv");
  const std::string m = thrown(
      [&] { plot_tracking_figure(csv, path("f"), "x", TaskSpace::translation(), slides()); });
  EXPECT_NE(m.find(csv), std::string::npos) << m;
  EXPECT_NE(m.find("No such file"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(path("f.png")));
}

TEST_F(PlotTest, WrongHeaderThrowsNamingFileLineAndColumn) {
  const std::string csv = path("ts.csv");
  write_tracking_csv(csv, 10);
  std::string text = slurp(csv);
  text.replace(text.find("e_y"), 3, "ey");
  spit(csv, text);
  const std::string m = thrown(
      [&] { plot_tracking_figure(csv, path("f"), "x", TaskSpace::translation(), slides()); });
  EXPECT_NE(m.find(csv + ":1: column 9"), std::string::npos) << m;
  EXPECT_NE(m.find("expected 'e_y', found 'ey'"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(path("f.png")));
  EXPECT_FALSE(fs::exists(path("f.pdf")));

  // A missing column, and an extra one.
  spit(csv, "t,xd_x\n0,1\n");
  const std::string m2 = thrown(
      [&] { plot_tracking_figure(csv, path("f"), "x", TaskSpace::translation(), slides()); });
  EXPECT_NE(m2.find(csv + ":1: unexpected header: expected 16 columns, found 2"), std::string::npos)
      << m2;
}

TEST_F(PlotTest, NanOrTextCellThrowsNamingFileLineAndColumn) {
  const std::string csv = path("ts.csv");
  write_tracking_csv(csv, 10);
  const std::string good = slurp(csv);
  struct Case {
    std::string cell, why;
  };
  for (const Case& c : {Case{"nan", "non-finite value 'nan'"}, Case{"-inf", "non-finite"},
                        Case{"abc", "not a number: 'abc'"}, Case{"1.5x", "not a number"},
                        Case{"1e999", "out of the range of double"},
                        Case{"", "empty cell where a number is required"}}) {
    spit(csv, with_cell(good, 5, 9, c.cell));  // data row 5 = line 6; column 9 = e_y
    const std::string m = thrown(
        [&] { plot_tracking_figure(csv, path("f"), "x", TaskSpace::translation(), slides()); });
    EXPECT_NE(m.find(csv + ":6: column 9 ('e_y'): "), std::string::npos) << c.cell << ": " << m;
    EXPECT_NE(m.find(c.why), std::string::npos) << c.cell << ": " << m;
  }
  EXPECT_FALSE(fs::exists(path("f.png")));
}

TEST_F(PlotTest, TooFewRowsOrTimeNotIncreasingThrows) {
  const std::string csv = path("ts.csv");
  write_tracking_csv(csv, 1);
  EXPECT_NE(thrown([&] {
              plot_tracking_figure(csv, path("f"), "x", TaskSpace::translation(), slides());
            }).find("at least 2"),
            std::string::npos);
  clear_inputs();  // a new run: the CSV the figure read may be written again
  write_tracking_csv(csv, 10);
  spit(csv, with_cell(slurp(csv), 4, 1, "0"));
  const std::string m = thrown(
      [&] { plot_tracking_figure(csv, path("f"), "x", TaskSpace::translation(), slides()); });
  EXPECT_NE(m.find(csv + ":5: column 1 ('t'): time does not increase"), std::string::npos) << m;
}

TEST_F(PlotTest, FailedGnuplotLeavesNoFigureAndNamesFigureAndCsv) {
  const std::string csv = path("ts.csv");
  write_tracking_csv(csv, 20);
  const std::string base = path("fig");
  spit(base + ".png", "old figure");  // a figure from an earlier run stays untouched

  struct Case {
    std::string gnuplot, why;
  };
  const std::string gp = default_gnuplot_executable();
  const std::vector<Case> cases = {
      {path("no/such/gnuplot"), "did not finish the script"},
      {fake_gnuplot(path("silent.sh"),
                    "cat >/dev/null; for i in 1 2 3 4; do echo 'PKMLAB_GNUPLOT_STATUS 0 x'; done"),
       "gnuplot wrote no PNG"},
      {fake_gnuplot(path("broken.sh"), "{ echo 'plot no_such_function(x)'; cat; } | '" + gp + "'"),
       "gnuplot reported an error"},
      {fake_gnuplot(path("dies.sh"), "head -c 100 >/dev/null; exit 3"), "did not finish"},
  };
  for (const Case& c : cases) {
    FigureOptions o;
    o.gnuplot = c.gnuplot;
    const std::string m = thrown(
        [&] { plot_tracking_figure(csv, base, "t", TaskSpace::translation(), slides(), o); });
    EXPECT_NE(m.find(c.why), std::string::npos) << c.gnuplot << ": " << m;
    EXPECT_NE(m.find(base + ".png"), std::string::npos) << m;
    EXPECT_NE(m.find(csv), std::string::npos) << m;
    EXPECT_EQ(slurp(base + ".png"), "old figure");
    EXPECT_FALSE(fs::exists(base + ".pdf"));
  }
  // The log names the cause.
  FigureOptions o;
  o.gnuplot = cases[2].gnuplot;
  EXPECT_NE(thrown([&] {
              plot_tracking_figure(csv, base, "t", TaskSpace::translation(), slides(), o);
            }).find("undefined function: no_such_function"),
            std::string::npos);
  // No temporary files remain.
  for (const std::string& e : entries()) EXPECT_EQ(e.find(".tmp."), std::string::npos) << e;
}

// ---------------------------------------------------------------------------------------------
// plot_lines

TEST_F(PlotTest, LinePlotWritesPngAndPdf) {
  std::vector<Series> s(2);
  for (int k = 0; k <= 100; ++k) {
    const double w = 0.01 * k;
    s[0].x.push_back(w);
    s[0].y.push_back(1.25 * (w - 0.58));
    s[1].x.push_back(w);
    s[1].y.push_back(-0.5 + w * w);
  }
  s[0].label = "f_1 deviation";  // literal: no subscript
  s[1].label = "f_2 deviation";
  const std::string base = path("fig5");
  LinesOptions o;
  o.xrange = std::make_pair(0.0, 1.0);
  plot_lines(s, "w", "Force deviation (%)", "Fig. 5 (test_plot)", base, o);
  expect_figure(base);
  o.enhanced_text = true;
  o.points = true;
  plot_lines(s, "w", "{/Symbol D}f (%)", "enhanced", path("fig5e"), o);
  expect_figure(path("fig5e"));
}

TEST_F(PlotTest, LinePlotRejectsBadSeries) {
  const std::string base = path("bad");
  EXPECT_NE(thrown([&] { plot_lines({}, "x", "y", "t", base); }).find("no series"),
            std::string::npos);
  EXPECT_NE(thrown([&] {
              plot_lines({Series{"a", {1, 2}, {1}}}, "x", "y", "t", base);
            }).find("series 1 ('a') has 2 x and 1 y values"),
            std::string::npos);
  EXPECT_NE(thrown([&] {
              plot_lines({Series{"a", {}, {}}}, "x", "y", "t", base);
            }).find("no samples"),
            std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(thrown([&] {
              plot_lines({Series{"a", {1, 2}, {1, 2}}, Series{"b", {1, 2}, {1, nan}}}, "x", "y",
                         "t", base);
            }).find("series 2 ('b') has a non-finite value at index 1"),
            std::string::npos);
  LinesOptions o;
  o.yrange = std::make_pair(1.0, 1.0);
  EXPECT_NE(thrown([&] {
              plot_lines({Series{"a", {1, 2}, {1, 2}}}, "x", "y", "t", base, o);
            }).find("bad y range"),
            std::string::npos);
  EXPECT_TRUE(entries().empty());
}

// ---------------------------------------------------------------------------------------------
// read_csv

TEST_F(PlotTest, ReadCsvRoundTripsCsvWriterExactly) {
  std::mt19937_64 rng(20090101);
  std::uniform_int_distribution<std::uint64_t> bits;
  std::vector<double> special = {0.0,
                                 -0.0,
                                 1.0 / 3.0,
                                 kPi,
                                 1e-300,
                                 -1e300,
                                 std::numeric_limits<double>::denorm_min(),
                                 std::numeric_limits<double>::min(),
                                 std::numeric_limits<double>::max(),
                                 -std::numeric_limits<double>::max(),
                                 std::numeric_limits<double>::epsilon(),
                                 0.1,
                                 123456789012345678.0};
  std::vector<std::vector<double>> rows;
  for (std::size_t k = 0; k < special.size(); ++k)
    rows.push_back({special[k], -special[k], static_cast<double>(k)});
  while (rows.size() < 500) {
    std::vector<double> r;
    while (r.size() < 3) {
      const double v = std::bit_cast<double>(bits(rng));
      if (std::isfinite(v)) r.push_back(v);
    }
    rows.push_back(r);
  }
  const std::string csv = path("rt.csv");
  {
    AtomicFile f(csv);
    CsvWriter w(f.stream());
    w.header({"a", "b, with comma", "c \"quoted\""});
    for (const auto& r : rows) w.row(r);
    f.commit();
  }
  const CsvTable t = read_csv(csv);
  EXPECT_EQ(t.path(), csv);
  ASSERT_EQ(t.names(), (std::vector<std::string>{"a", "b, with comma", "c \"quoted\""}));
  ASSERT_EQ(t.rows(), rows.size());
  for (std::size_t j = 0; j < 3; ++j) {
    const std::vector<double>& col = t.column(t.names()[j]);
    for (std::size_t k = 0; k < rows.size(); ++k)
      ASSERT_EQ(std::bit_cast<std::uint64_t>(col[k]), std::bit_cast<std::uint64_t>(rows[k][j]))
          << "row " << k << " column " << j;
  }
  EXPECT_EQ(t.line_of_row(0), 2u);
  EXPECT_EQ(t.line_of_row(rows.size() - 1), rows.size() + 1);
  EXPECT_TRUE(t.has("a"));
  EXPECT_FALSE(t.has("z"));
  EXPECT_NE(thrown([&] { (void)t.column("z"); }).find(csv + ": no column 'z'"), std::string::npos);
}

TEST_F(PlotTest, ReadCsvEmptyCellsOnlyWhereAllowed) {
  const std::string csv = path("opt.csv");
  {
    AtomicFile f(csv);
    CsvWriter w(f.stream());
    w.header({"run", "t_s", "e_max"});
    w.row(std::vector<std::optional<double>>{1.0, 0.31, 4.8e-3});
    w.row(std::vector<std::optional<double>>{2.0, std::nullopt, 5e-3});  // not settled
    f.commit();
  }
  const std::string m = thrown([&] { (void)read_csv(csv); });
  EXPECT_NE(m.find(csv + ":3: column 2 ('t_s'): empty cell"), std::string::npos) << m;

  CsvReadOptions o;
  o.allow_empty = {"t_s"};
  const CsvTable t = read_csv(csv, o);
  const auto ts = t.optional_column("t_s");
  ASSERT_EQ(ts.size(), 2u);
  EXPECT_EQ(ts[0], std::optional<double>(0.31));
  EXPECT_EQ(ts[1], std::nullopt);
  EXPECT_EQ(t.at(1, "t_s"), std::nullopt);
  EXPECT_EQ(t.at(1, "e_max"), std::optional<double>(5e-3));
  EXPECT_NE(thrown([&] { (void)t.column("t_s"); }).find(csv + ":3: column 2 ('t_s'): empty cell"),
            std::string::npos);
  EXPECT_EQ(t.column("e_max")[0], 4.8e-3);

  o.allow_empty = {"*"};
  EXPECT_NO_THROW((void)read_csv(csv, o));
}

TEST_F(PlotTest, ReadCsvRejectsMalformedFiles) {
  const std::string csv = path("m.csv");
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"", ": empty file"},
      {"a,b\n1,2\n3\n", ":3: row has 1 cells for 2 columns"},
      {"a,b\n1,2\n\n3,4\n", ":3: blank line"},
      {"a,a\n1,2\n", ":1: column 2: duplicate column name 'a'"},
      {"a,,c\n1,2,3\n", ":1: column 2: empty column name"},
      {"a,\"b\n1,2\n", ":1: column 2: unterminated quoted field"},
      {"a,\"b\"x\n1,2\n", ":1: column 2: text after the closing quote"},
      {"a,b\n1,inf\n", ":2: column 2 ('b'): non-finite value 'inf'"},
      {"a,b\n1,0x10\n", ":2: column 2 ('b'): not a number: '0x10'"},
  };
  for (const Case& c : cases) {
    spit(csv, c.text);
    const std::string m = thrown([&] { (void)read_csv(csv); });
    EXPECT_NE(m.find(csv + c.expect), std::string::npos) << c.text << " -> " << m;
  }
  // Tolerated: CRLF line ends, no final newline, blanks and a leading '+'.
  spit(csv, "a,b\r\n1, 2 \r\n+3,-4");
  const CsvTable t = read_csv(csv);
  EXPECT_EQ(t.column("b"), (std::vector<double>{2, -4}));
  EXPECT_EQ(t.column("a"), (std::vector<double>{1, 3}));
  // A header only: zero rows.
  spit(csv, "a,b\n");
  EXPECT_EQ(read_csv(csv).rows(), 0u);
  // Required columns.
  CsvReadOptions o;
  o.require_columns = {"b", "c"};
  EXPECT_NE(thrown([&] { (void)read_csv(csv, o); }).find(":1: missing required column 'c'"),
            std::string::npos);
  EXPECT_NE(thrown([&] { (void)read_csv(dir_.string()); }).find("is a directory"),
            std::string::npos);
}

}  // namespace
}  // namespace pkmlab
