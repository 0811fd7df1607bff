#include "experiments/plots/draw.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/errors.hpp"

namespace pkmlab {

namespace {

// gnuplot's z axis is "up" (-gravity): the task axis k closest to it becomes z, the next two in
// cyclic order x and y (a rotation: the picture keeps the task frame's handedness).
struct AxisMap {
  int k = 2;
  double sign = 1.0;  // -1 when up is the negative task axis: two axes flipped
  Vec3 operator()(const Vec3& v) const {
    return Vec3(v((k + 1) % 3), sign * v((k + 2) % 3), sign * v(k));
  }
  std::string label(int axis) const {
    static const char* const names[] = {"x", "y", "z"};
    const int task = axis == 0 ? (k + 1) % 3 : axis == 1 ? (k + 2) % 3 : k;
    return std::string(axis > 0 && sign < 0 ? "-" : "") + names[task] + " (m)";
  }
};

AxisMap axis_map(const Vec3& gravity) {
  AxisMap m;
  const Vec3 up = -gravity;
  up.cwiseAbs().maxCoeff(&m.k);
  m.sign = up(m.k) >= 0.0 ? 1.0 : -1.0;
  return m;
}

struct PartStyle {
  const char* block;  // datablock name
  const char* style;
};
// Indexed by DrawingPart: base, guides, actuated, distal, platform.
constexpr std::array<PartStyle, kDrawingParts> kParts = {{
    {"$base", "lc rgb '#555555' lw 2"},
    {"$guides", "lc rgb '#999999' lw 1.5 dt 2"},
    {"$actuated", "lc rgb '#D55E00' lw 6"},
    {"$distal", "lc rgb '#0072B2' lw 2.5"},
    {"$platform", "lc rgb '#009E73' lw 3"},
}};

std::string num(double v) { return fmt::format("{:.7g}", v); }

std::string point_line(const AxisMap& map, const Vec3& v) {
  const Vec3 g = map(v);
  return num(g.x()) + " " + num(g.y()) + " " + num(g.z()) + "\n";
}

void check_scene(const DrawingScene& s, const std::string& what) {
  if (s.frames.empty()) throw Error(what + ": no pose to draw");
  if (s.centres.size() != s.frames.size() || s.titles.size() != s.frames.size())
    throw Error(what + ": a centre and a title are needed per frame");
  const auto finite = [&](const Vec3& v, const char* where) {
    if (!v.allFinite()) throw Error(what + ": a non-finite coordinate in the " + where);
  };
  for (std::size_t f = 0; f < s.frames.size(); ++f) {
    for (const DrawingSegment& seg : s.frames[f].segments) {
      finite(seg.a, "mechanism");
      finite(seg.b, "mechanism");
    }
    for (const Vec3& j : s.frames[f].joints) finite(j, "joints");
    finite(s.centres[f], "platform centres");
  }
  for (const Vec3& p : s.path) finite(p, "path");
}

// Fixed axes over every frame and the path, equal scales, 6 % margins.
std::string axes(const DrawingScene& s, const AxisMap& map, std::size_t frames) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const auto grow = [&](const Vec3& v) {
    lo = lo.cwiseMin(map(v));
    hi = hi.cwiseMax(map(v));
  };
  for (std::size_t f = 0; f < frames; ++f)
    for (const DrawingSegment& seg : s.frames[f].segments) {
      grow(seg.a);
      grow(seg.b);
    }
  for (const Vec3& p : s.path) grow(p);
  const double pad = 0.06 * std::max((hi - lo).maxCoeff(), 1e-3);
  lo.array() -= pad;
  hi.array() += pad;
  std::ostringstream gp;
  gp << "reset\nset encoding utf8\n";
  const char* const names[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    gp << "set " << names[a] << "range [" << num(lo(a)) << ":" << num(hi(a)) << "]\n"
       << "set " << names[a] << "label " << gnuplot_quote(map.label(a)) << "\n";
  gp << "set view equal xyz\nset view 64, 36, 1.1\nset xyplane at " << num(lo(2)) << "\n"
     << "set grid xtics ytics ztics lc rgb '#e0e0e0'\nset tics out nomirror\n"
     << "set format '%g'\n"
     << "set key top left Left reverse samplen 2\nset border 4095 lc rgb '#c0c0c0'\n";
  return gp.str();
}

// One frame: its data blocks and its splot.
std::string frame(const DrawingScene& s, const AxisMap& map, std::size_t f) {
  const MechanismDrawing& d = s.frames[f];
  std::ostringstream gp;
  std::array<std::string, kDrawingParts> blocks;
  for (const DrawingSegment& seg : d.segments)
    blocks[static_cast<std::size_t>(seg.part)] +=
        point_line(map, seg.a) + point_line(map, seg.b) + "\n\n";
  for (std::size_t p = 0; p < blocks.size(); ++p)
    if (!blocks[p].empty()) gp << kParts[p].block << " << EOD\n" << blocks[p] << "EOD\n";
  gp << "$joints << EOD\n";
  for (const Vec3& j : d.joints) gp << point_line(map, j);
  gp << "EOD\n$centre << EOD\n" << point_line(map, s.centres[f]) << "EOD\n";
  if (!s.path.empty()) {
    gp << "$path << EOD\n";
    for (const Vec3& p : s.path) gp << point_line(map, p);
    gp << "EOD\n";
  }
  gp << "set title " << gnuplot_quote(s.titles[f]) << "\n";
  gp << "splot ";
  bool first = true;
  const auto sep = [&] {
    if (!first) gp << ", ";
    first = false;
  };
  for (std::size_t p = 0; p < blocks.size(); ++p) {
    if (blocks[p].empty()) continue;
    sep();
    gp << kParts[p].block << " using 1:2:3 with lines " << kParts[p].style << " title "
       << gnuplot_quote(d.part_names[p]);
  }
  if (!s.path.empty()) {
    sep();
    gp << "$path using 1:2:3 with lines lc rgb '#CC79A7' lw 1.2 title 'desired path'";
  }
  sep();
  gp << "$joints using 1:2:3 with points pt 7 ps 0.8 lc rgb '#000000' title 'joints'";
  gp << ", $centre using 1:2:3 with points pt 6 ps 1.6 lw 2 lc rgb '#CC79A7' title "
        "'platform centre'\n";
  return gp.str();
}

}  // namespace

void plot_mechanism(const DrawingScene& scene, const std::string& out_base,
                    const FigureOptions& options) {
  const std::string what = "drawing of the mechanism";
  check_scene(scene, what);
  const AxisMap map = axis_map(scene.gravity);
  render_gnuplot_figure(out_base, what, axes(scene, map, 1) + frame(scene, map, 0), options);
}

void animate_mechanism(const DrawingScene& scene, const std::string& out_base, int delay_cs,
                       const FigureOptions& options) {
  const std::string what = "animation of the mechanism";
  check_scene(scene, what);
  const AxisMap map = axis_map(scene.gravity);
  std::string frames = axes(scene, map, scene.frames.size());
  for (std::size_t f = 0; f < scene.frames.size(); ++f) frames += frame(scene, map, f);
  render_gnuplot_animation(out_base, what, frames, options, delay_cs);
}

}  // namespace pkmlab
