// The files and figures of pkmlab workspace-w (workspace_w_internal.hpp).
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "experiments/io/files.hpp"
#include "experiments/plots/plot.hpp"
#include "experiments/studies/workspace_w_internal.hpp"

namespace pkmlab::workspace_w {

namespace fs = std::filesystem;

namespace {

nlohmann::json vec(const Vec3& v) { return {v(0), v(1), v(2)}; }

double place_code(OptimumPlace p) {
  return p == OptimumPlace::LowerBound ? -1.0 : p == OptimumPlace::UpperBound ? 1.0 : 0.0;
}

const char* place_key(OptimumPlace p) {
  return p == OptimumPlace::LowerBound   ? "lower_bound"
         : p == OptimumPlace::UpperBound ? "upper_bound"
                                         : "interior";
}

// The grid index nearest w.
std::size_t nearest(const std::vector<double>& grid, double w) {
  std::size_t jn = 0;
  for (std::size_t j = 0; j < grid.size(); ++j)
    if (std::abs(grid[j] - w) < std::abs(grid[jn] - w)) jn = j;
  return jn;
}

// The worst over the members of case `ci` (and speed `v` when v > 0) of a grid series.
std::vector<double> worst_of(const Study& s, std::size_t ci, double v,
                             std::vector<double> Member::*series) {
  std::vector<double> out(s.grid.size(), 0.0);
  for (const Member& m : s.members)
    if (m.case_index == ci && (v <= 0 || s.circles[m.circle_index].at.speed == v))
      for (std::size_t j = 0; j < out.size(); ++j) out[j] = std::max(out[j], (m.*series)[j]);
  return out;
}

void write_csvs(const Study& s, const fs::path& dir) {
  {
    AtomicFile file((dir / "fig15_set.csv").string());
    CsvWriter csv(file);
    std::vector<std::string> h = {"w"};
    for (std::size_t k = 0; k < s.members.size(); ++k)
      for (const char* q : {"e_max_mm", "static_mm", "dynamic_mm"})
        h.push_back(fmt::format("{}_{}", q, k));
    csv.header(h);
    for (std::size_t j = 0; j < s.grid.size(); ++j) {
      std::vector<double> row = {s.grid[j]};
      for (const Member& m : s.members) {
        row.push_back(m.e_mm[j]);
        row.push_back(m.static_mm[j]);
        row.push_back(m.dynamic_mm[j]);
      }
      csv.row(row);
    }
    file.commit();
  }
  AtomicFile file((dir / "trajectories.csv").string());
  CsvWriter csv(file);
  csv.header({"index", "case", "circle", "centre_x", "centre_y", "centre_z", "speed_m_s",
              "peak_acceleration_m_s2", "inertial_over_gravity", "w_star", "e_max_mm_at_w_star",
              "static_mm_at_w_star", "dynamic_mm_at_w_star", "place", "static_minimiser_w",
              "static_affinity_mm", "e_max_mm_at_robust_w_grid_nearest", "evaluations"});
  const std::size_t jn = nearest(s.grid, s.robust.w);
  for (std::size_t k = 0; k < s.members.size(); ++k) {
    const Member& m = s.members[k];
    const Circle& c = s.circles[m.circle_index];
    csv.row({static_cast<double>(k), static_cast<double>(m.case_index),
             static_cast<double>(m.circle_index), c.at.centre(0), c.at.centre(1), c.at.centre(2),
             c.at.speed, c.peak_acceleration, c.peak_inertial / c.peak_gravity, m.w_star,
             m.e_star_mm, m.static_star_mm, m.dynamic_star_mm, place_code(m.place.place),
             m.static_min.w, m.affinity_mm, m.e_mm[jn], static_cast<double>(m.evaluations)});
  }
  file.commit();
}

nlohmann::json study_json(const Study& s) {
  const WorkspaceWConfig& c = *s.config;
  nlohmann::json j;
  j["machine"] = s.machine->type();
  j["controller"] = c.controller->string("type");
  j["plant"] = s.circles.front().circle->plant().name();
  j["trajectory"] = c.kind;
  j["radius_m"] = c.radius;
  j["travel_m"] = c.travel;
  j["speeds_m_s"] = c.speeds;
  j["grid_points"] = c.points;
  j["forced_response_lead"] = c.cfg.lead_decay > 0 ? "adaptive" : "fixed";
  j["force_unit"] = s.machine->joints()[0].force_unit;
  j["model_w"] = s.robust.paper_w;
  j["prototype_c"] = {{"parameter", s.prototype_c_parameter}, {"value", s.prototype_c}};
  j["static_definition"] =
      "e_s(w) = a + b w: the error of the same loop holding the circle's centre (its forced "
      "response's equilibrium) at w = 0 (a) and w = 1 (a + b); static part max_i |e_s,i(w)|";
  j["dynamic_definition"] = "max over the circle's window t >= t_s of max_i |e_i(t) - e_s,i(w)|";
  nlohmann::json circles = nlohmann::json::array();
  for (std::size_t k = 0; k < s.circles.size(); ++k) {
    const Circle& ci = s.circles[k];
    circles.push_back({{"index", k},
                       {"offset_m", vec(ci.at.offset)},
                       {"centre_m", vec(ci.at.centre)},
                       {"speed_m_s", ci.at.speed},
                       {"peak_speed_m_s", ci.peak_speed},
                       {"peak_acceleration_m_s2", ci.peak_acceleration},
                       {"peak_inertial_force", ci.peak_inertial},
                       {"peak_gravity_force", ci.peak_gravity},
                       {"inertial_over_gravity", ci.peak_inertial / ci.peak_gravity}});
  }
  j["circles"] = circles;
  nlohmann::json cases = nlohmann::json::array();
  for (std::size_t ci = 0; ci < s.cases.size(); ++ci) {
    const ModelCase& mc = s.cases[ci];
    nlohmann::json f = nlohmann::json::object();
    for (const auto& [name, v] : mc.factors) f[name] = v;
    const std::vector<double> worst = worst_of(s, ci, 0, &Member::e_mm);
    const std::size_t jb =
        static_cast<std::size_t>(std::min_element(worst.begin(), worst.end()) - worst.begin());
    double lo = 1, hi = 0;
    int interior = 0, n = 0;
    for (const Member& m : s.members)
      if (m.case_index == ci) {
        lo = std::min(lo, m.w_star), hi = std::max(hi, m.w_star);
        interior += m.place.place == OptimumPlace::Interior ? 1 : 0;
        ++n;
      }
    nlohmann::json e = {{"key", mc.key},
                        {"label", mc.label},
                        {"uniform", mc.uniform},
                        {"factors", f},
                        {"w_star_range", {lo, hi}},
                        {"interior", interior},
                        {"trajectories", n},
                        {"grid_w_minimising_worst", s.grid[jb]},
                        {"grid_min_worst_e_max_mm", worst[jb]}};
    if (mc.uniform) e["factor"] = mc.factor;
    cases.push_back(e);
  }
  j["cases"] = cases;
  nlohmann::json members = nlohmann::json::array();
  for (const Member& m : s.members)
    members.push_back({{"case", m.case_index},
                       {"circle", m.circle_index},
                       {"w_star", m.w_star},
                       {"e_max_mm", m.e_star_mm},
                       {"static_mm", m.static_star_mm},
                       {"dynamic_mm", m.dynamic_star_mm},
                       {"place", place_key(m.place.place)},
                       {"slope_low_mm", m.place.slope_low},
                       {"slope_high_mm", m.place.slope_high},
                       {"reason", m.reason},
                       {"static_minimiser_w", m.static_min.w},
                       {"static_min_mm", m.static_min.value},
                       {"static_a_mm", vec(m.a_mm)},
                       {"static_b_mm", vec(m.b_mm)},
                       {"static_affinity_mm", m.affinity_mm},
                       {"hold_e_max_mm", m.hold_e_max_mm},
                       {"evaluations", m.evaluations}});
  j["members"] = members;
  const Robust& r = s.robust;
  j["robust"] = {{"w", r.w},
                 {"worst_e_max_mm", r.worst},
                 {"mean_e_max_mm", r.mean},
                 {"w_minimising_worst", r.w_worst},
                 {"min_worst_e_max_mm", r.worst_min},
                 {"tolerance", c.tolerance},
                 {"worst_evaluations", r.worst_evaluations},
                 {"mean_evaluations", r.mean_evaluations}};
  j["paper_w"] = {
      {"w", r.paper_w}, {"worst_e_max_mm", r.paper_worst}, {"mean_e_max_mm", r.paper_mean}};
  j["identification"] = s.identification;
  j["closed_loop_runs"] = s.runs;
  j["files"] = {(fs::path(c.folder) / "fig15_set.csv").string(),
                (fs::path(c.folder) / "trajectories.csv").string()};
  return j;
}

void figures(const Study& s, const fs::path& res) {
  const WorkspaceWConfig& c = *s.config;
  // Fig. 15: the worst e_max over the trajectories, per case, and over the whole set.
  std::vector<Series> f15;
  std::vector<double> all(s.grid.size(), 0.0);
  for (std::size_t ci = 0; ci < s.cases.size(); ++ci) {
    const std::vector<double> w = worst_of(s, ci, 0, &Member::e_mm);
    for (std::size_t j = 0; j < all.size(); ++j) all[j] = std::max(all[j], w[j]);
    f15.push_back({fmt::format("worst, {}", s.cases[ci].label), s.grid, w});
  }
  f15.push_back({"worst over the set", s.grid, all});
  LinesOptions lo;
  lo.points = true;
  plot_lines(
      f15, "controller's w", "e_max (mm)",
      fmt::format("Fig. 15 over {} trajectories x {} models; robust w = {:.3f} (worst {:.4f} "
                  "mm)",
                  s.circles.size(), s.cases.size(), s.robust.w, s.robust.worst),
      (res / "figures" / "fig15_workspace").string(), lo);
  // Static and dynamic parts, the first case, the worst over the centres per speed.
  std::vector<Series> sd;
  for (double v : c.speeds) {
    sd.push_back({fmt::format("e_max, v = {} m/s", v), s.grid, worst_of(s, 0, v, &Member::e_mm)});
    sd.push_back(
        {fmt::format("static, v = {} m/s", v), s.grid, worst_of(s, 0, v, &Member::static_mm)});
    sd.push_back(
        {fmt::format("dynamic, v = {} m/s", v), s.grid, worst_of(s, 0, v, &Member::dynamic_mm)});
  }
  plot_lines(sd, "controller's w", "mm (worst over the centres)",
             fmt::format("e_max and its static and dynamic parts, {}", s.cases.front().label),
             (res / "figures" / "w_static_dynamic").string(), lo);
  // Map of w* (the first case): the two horizontal coordinates, one marker per speed.
  const Vec3 up = -s.machine->gravity().normalized();
  int k_up = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(up(i)) > std::abs(up(k_up))) k_up = i;
  const int h1 = k_up == 0 ? 1 : 0, h2 = k_up == 2 ? 1 : 2;
  const char* axn = "xyz";
  std::ostringstream g;
  g << "set xlabel " << gnuplot_quote(fmt::format("centre {} (mm)", axn[h1])) << "\n";
  g << "set ylabel " << gnuplot_quote(fmt::format("centre {} (mm)", axn[h2])) << "\n";
  g << "set cblabel 'w*'\nset palette rgb 33,13,10\nset key outside bottom\n";
  g << "set title "
    << gnuplot_quote(fmt::format("w* over the workspace, {} (labels: w*; one marker per speed)",
                                 s.cases.front().label))
    << "\n";
  g << "set offsets 5, 5, 5, 5\n";
  g << "plot ";
  for (std::size_t v = 0; v < c.speeds.size(); ++v)
    g << (v ? ", " : "") << "'-' using 1:2:3 with points pt " << (5 + 2 * static_cast<int>(v))
      << " ps 3 lc palette title " << gnuplot_quote(fmt::format("v = {} m/s", c.speeds[v]))
      << ", '-' using 1:2:4 with labels offset 0," << (v == 0 ? "1.6" : "-1.6") << " notitle";
  g << "\n";
  for (std::size_t v = 0; v < c.speeds.size(); ++v)
    for (int rep = 0; rep < 2; ++rep) {
      for (const Member& m : s.members) {
        const Circle& ci = s.circles[m.circle_index];
        if (m.case_index == 0 && ci.at.speed == c.speeds[v])
          g << format_double(1e3 * ci.at.centre(h1)) << ' ' << format_double(1e3 * ci.at.centre(h2))
            << ' ' << format_double(m.w_star) << " \"" << fmt::format("{:.2f}", m.w_star) << "\"\n";
      }
      g << "e\n";
    }
  render_gnuplot_figure((res / "figures" / "w_star_map").string(), "w* map", g.str(),
                        FigureOptions{"", 900, 700});
}

}  // namespace

void write_outputs(const Study& s, const std::string& results, const TomlTable& root,
                   const std::string& config_file, const std::string& command_line) {
  const fs::path res(results), dir = res / s.config->folder;
  write_csvs(s, dir);
  write_json_atomic((dir / "workspace_w.json").string(), study_json(s));
  RunInfo info = run_info(command_line, config_file, root, s.config->seed);
  write_run_info(dir.string(), info, {{"outputs", {(dir / "workspace_w.json").string()}}});
  figures(s, res);
}

}  // namespace pkmlab::workspace_w
