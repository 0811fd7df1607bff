// Fig. 15 over a set of trajectories, w* per trajectory and the robust w.
#include "experiments/studies/workspace_w.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "core/trajectories/circle.hpp"
#include "experiments/config/optimisation.hpp"
#include "experiments/config/trajectories.hpp"
#include "experiments/io/files.hpp"
#include "experiments/plots/plot.hpp"
#include "experiments/scenario.hpp"
#include "experiments/studies/stopwatch.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

struct Member {
  Vec3 centre;
  double speed = 0;
  std::unique_ptr<Scenario> scenario;
  std::vector<double> sweep_mm;  // e_max on the grid
  double w_star = 0, e_star_mm = 0;
  int evaluations = 0;
};

std::vector<double> list_or(const TomlTable& t, const char* key, std::vector<double> def) {
  return t.contains(key) ? t.number_list(key) : def;
}

}  // namespace

std::string run_workspace_w_study(const TomlTable& root, const std::string& config_file,
                                  const std::string& results, const std::string& command_line) {
  const auto t0 = Clock::now();
  const SimulationConfig cfg = read_simulation_config(root);
  const MachinePtr machine = cfg.machine.machine;
  const double factor = read_uncertainty_factor(root);
  const TomlTable sec = root.sub("controller");
  if (!sec.present()) throw ConfigError::missing(root.file(), "controller");
  const ControllerSpec spec = read_controller(sec);
  const TomlTable ws = root.sub("workspace");
  const std::string kind = ws.choice("trajectory", {"circle", "helix"}, "circle");
  const double radius = ws.number_in("radius_m", 1e-4, 1.0, 0.02);
  const double travel = kind == "helix" ? ws.number_in("travel_m", -1.0, 1.0, -0.02) : 0.0;
  const std::vector<double> speeds = ws.number_list("speeds_m_s");
  const std::vector<double> ox = list_or(ws, "offsets_x", {0.0});
  const std::vector<double> oy = list_or(ws, "offsets_y", {0.0});
  const std::vector<double> oz = list_or(ws, "offsets_z", {0.0});
  const std::string folder = ws.string("folder", "workspace_w");
  if (!is_file_name(folder)) throw ws.error("folder", kFileNameRule);
  for (double v : speeds)
    if (!(v > 0.0) || v > 10.0) throw ws.error("speeds_m_s", "speeds must lie in (0, 10] m/s");
  const TomlTable f15 = root.sub("fig15");
  const int points = static_cast<int>(f15.integer_in("points", 2, 1001, 11));
  const TomlTable os = root.sub("optimise");
  const std::uint64_t seed = read_seed(os, 2009);
  const std::vector<OptStage> per =
      read_global_local(os, make_stage("none", 1), make_stage("LN_COBYLA", 12, 1e-4, 0.05), false);
  const TomlTable rs = root.sub("robust");
  const std::vector<OptStage> worst_stages =
      read_global_local(rs, make_stage("none", 1), make_stage("LN_COBYLA", 12, 1e-4, 0.05), false);
  const double tol = rs.number_in("robust_tolerance", 0.0, 1.0, 0.01);
  const int mean_evals = static_cast<int>(rs.integer_in("mean_max_evaluations", 0, 1000, 10));

  // The set: every centre of the grid (home + offsets) at every speed, each checked against the
  // workspace over the runs' window (refused with the time and the point).
  const Vec3 up = -machine->gravity().normalized();
  std::vector<Member> set;
  for (double x : ox)
    for (double y : oy)
      for (double z : oz)
        for (double v : speeds) {
          Member m;
          m.centre = machine->home() + Vec3(x, y, z);
          m.speed = v;
          auto traj =
              std::make_unique<CircleTrajectory>(m.centre, radius, v, up, cfg.sim.t_end, travel);
          try {
            require_inside_workspace(*traj, *machine, run_window(cfg),
                                     fmt::format("the {} at offset ({}, {}, {}) m", kind, x, y, z));
          } catch (const Error& e) {
            throw ws.error("offsets_x", e.what());
          }
          m.scenario = std::make_unique<Scenario>(cfg, std::move(traj));
          set.push_back(std::move(m));
        }
  const double paper_w = machine->parameters()["model.mass_factor_w"];
  auto controller_at = [&](const Scenario& sc, double w) {
    ControllerContext c = sc.context(factor);
    c.model = c.model->with_parameter("model.mass_factor_w", w);
    return build_controller(sec, spec, c);
  };
  (void)controller_at(*set.front().scenario, paper_w);  // refuses a bad section first
  root.finish();

  ClosedLoopSimulator sim;
  long runs = 0;
  auto e_max_mm = [&](const Member& m, double w) {
    const auto c = controller_at(*m.scenario, w);
    const TrackingOutcome o = m.scenario->track(sim, *c);
    ++runs;
    if (!o.ok())
      throw Error(fmt::format("{} at the controller's w = {} failed ({}): {}",
                              m.scenario->trajectory().label(), w, o.failure_kind(),
                              o.failure_message()));
    return 1e3 * o.metrics->e_max;
  };

  // Fig. 15 for each trajectory, then w* from its best grid point.
  std::vector<double> grid;
  for (int j = 0; j < points; ++j) grid.push_back(static_cast<double>(j) / (points - 1));
  const auto t_sweep = Clock::now();
  for (Member& m : set)
    for (double w : grid) m.sweep_mm.push_back(e_max_mm(m, w));
  const double sweep_s = seconds_since(t_sweep);
  const auto t_opt = Clock::now();
  for (Member& m : set) {
    const auto best = std::min_element(m.sweep_mm.begin(), m.sweep_mm.end()) - m.sweep_mm.begin();
    OptProblem p;
    p.parameters = {{"w", 0.0, 1.0}};
    p.evaluate = [&](const std::vector<double>& x) { return OptValues{e_max_mm(m, x[0]), {}}; };
    std::vector<OptStage> st = per;
    for (OptStage& s : st)
      if (!s.x0) s.x0 = std::vector<double>{grid[static_cast<std::size_t>(best)]};
    const OptResult r = optimise(p, st, seed);
    const bool grid_better = m.sweep_mm[static_cast<std::size_t>(best)] < r.objective;
    m.w_star = grid_better ? grid[static_cast<std::size_t>(best)] : r.x[0];
    m.e_star_mm = grid_better ? m.sweep_mm[static_cast<std::size_t>(best)] : r.objective;
    m.evaluations = r.evaluations;
  }
  const double wstar_s = seconds_since(t_opt);

  // The robust w: the worst e_max over the set, then the mean within tol of the best worst.
  const auto t_rob = Clock::now();
  auto over_set = [&](double w, double& worst, double& mean) {
    worst = 0;
    mean = 0;
    for (const Member& m : set) {
      const double e = e_max_mm(m, w);
      worst = std::max(worst, e);
      mean += e / static_cast<double>(set.size());
    }
  };
  std::vector<double> grid_worst(grid.size(), 0.0), grid_mean(grid.size(), 0.0);
  for (std::size_t j = 0; j < grid.size(); ++j)
    for (const Member& m : set) {
      grid_worst[j] = std::max(grid_worst[j], m.sweep_mm[j]);
      grid_mean[j] += m.sweep_mm[j] / static_cast<double>(set.size());
    }
  const std::size_t jb = static_cast<std::size_t>(
      std::min_element(grid_worst.begin(), grid_worst.end()) - grid_worst.begin());
  OptProblem pw;
  pw.parameters = {{"w", 0.0, 1.0}};
  std::vector<std::pair<double, double>> worst_mean;  // per evaluation
  pw.evaluate = [&](const std::vector<double>& x) {
    double wo = 0, me = 0;
    over_set(x[0], wo, me);
    worst_mean.emplace_back(wo, me);
    return OptValues{wo, {}};
  };
  std::vector<OptStage> st = worst_stages;
  for (OptStage& s : st)
    if (!s.x0) s.x0 = std::vector<double>{grid[jb]};
  const OptResult rw = optimise(pw, st, seed);
  double w_worst = rw.x[0], worst_min = rw.objective,
         mean_at = worst_mean[static_cast<std::size_t>(rw.best_index - 1)].second;
  if (grid_worst[jb] < worst_min) {
    w_worst = grid[jb];
    worst_min = grid_worst[jb];
    mean_at = grid_mean[jb];
  }
  double w_robust = w_worst, robust_worst = worst_min, robust_mean = mean_at;
  std::optional<OptResult> rm;
  if (mean_evals > 0) {
    OptProblem pm;
    pm.parameters = {{"w", 0.0, 1.0}};
    pm.constraint_names = {"worst_over_best_worst_minus_1_minus_tol"};
    std::vector<std::pair<double, double>> wm;
    pm.evaluate = [&](const std::vector<double>& x) {
      double wo = 0, me = 0;
      over_set(x[0], wo, me);
      wm.emplace_back(wo, me);
      return OptValues{me, {wo / worst_min - 1.0 - tol}};
    };
    OptStage s = make_stage("LN_COBYLA", mean_evals, 1e-4, 0.05);
    s.x0 = std::vector<double>{w_worst};
    rm = optimise(pm, {s}, seed);
    if (rm->feasible && rm->objective < robust_mean) {
      w_robust = rm->x[0];
      robust_mean = rm->objective;
      robust_worst = wm[static_cast<std::size_t>(rm->best_index - 1)].first;
    }
  }
  const double robust_s = seconds_since(t_rob);
  // The paper's w over the set, for comparison.
  double paper_worst = 0, paper_mean = 0;
  over_set(paper_w, paper_worst, paper_mean);

  // Files.
  const fs::path res(results), dir = res / folder;
  {
    AtomicFile file((dir / "fig15_set.csv").string());
    CsvWriter csv(file);
    std::vector<std::string> h = {"w"};
    for (std::size_t k = 0; k < set.size(); ++k) h.push_back(fmt::format("e_max_mm_{}", k));
    h.push_back("e_max_mm_worst");
    h.push_back("e_max_mm_mean");
    csv.header(h);
    for (std::size_t j = 0; j < grid.size(); ++j) {
      std::vector<double> row = {grid[j]};
      for (const Member& m : set) row.push_back(m.sweep_mm[j]);
      row.push_back(grid_worst[j]);
      row.push_back(grid_mean[j]);
      csv.row(row);
    }
    file.commit();
  }
  {
    AtomicFile file((dir / "trajectories.csv").string());
    CsvWriter csv(file);
    csv.header({"index", "centre_x", "centre_y", "centre_z", "speed_m_s", "w_star",
                "e_max_mm_at_w_star", "e_max_mm_at_robust_w_grid_nearest", "evaluations"});
    for (std::size_t k = 0; k < set.size(); ++k) {
      const Member& m = set[k];
      std::size_t jn = 0;
      for (std::size_t j = 0; j < grid.size(); ++j)
        if (std::abs(grid[j] - w_robust) < std::abs(grid[jn] - w_robust)) jn = j;
      csv.row({static_cast<double>(k), m.centre(0), m.centre(1), m.centre(2), m.speed, m.w_star,
               m.e_star_mm, m.sweep_mm[jn], static_cast<double>(m.evaluations)});
    }
    file.commit();
  }
  nlohmann::json j;
  j["machine"] = machine->type();
  j["controller"] = sec.string("type");
  j["uncertainty_factor"] = factor;
  j["plant"] = set.front().scenario->plant().name();
  j["trajectory"] = kind;
  j["radius_m"] = radius;
  j["travel_m"] = travel;
  j["speeds_m_s"] = speeds;
  j["trajectories"] = set.size();
  j["grid_points"] = points;
  j["forced_response_lead"] = cfg.lead_decay > 0 ? "adaptive" : "fixed";
  j["robust"] = {{"w", w_robust},
                 {"worst_e_max_mm", robust_worst},
                 {"mean_e_max_mm", robust_mean},
                 {"w_minimising_worst", w_worst},
                 {"min_worst_e_max_mm", worst_min},
                 {"tolerance", tol},
                 {"worst_evaluations", rw.evaluations},
                 {"mean_evaluations", rm ? rm->evaluations : 0}};
  j["paper_w"] = {{"w", paper_w}, {"worst_e_max_mm", paper_worst}, {"mean_e_max_mm", paper_mean}};
  const auto [wmin, wmax] = std::minmax_element(
      set.begin(), set.end(), [](const Member& a, const Member& b) { return a.w_star < b.w_star; });
  j["w_star_range"] = {wmin->w_star, wmax->w_star};
  j["closed_loop_runs"] = runs;
  j["files"] = {(fs::path(folder) / "fig15_set.csv").string(),
                (fs::path(folder) / "trajectories.csv").string()};
  write_json_atomic((dir / "workspace_w.json").string(), j);
  RunInfo info{command_line, config_file, std::string(root.source_text()), seed};
  write_run_info(dir.string(), info, {{"outputs", {(dir / "workspace_w.json").string()}}});

  // Figures: Fig. 15 for the set (worst and mean bold), and the map of w*.
  std::vector<Series> s;
  for (std::size_t k = 0; k < set.size(); ++k)
    s.push_back({fmt::format("#{} v {} m/s", k, set[k].speed), grid, set[k].sweep_mm});
  s.push_back({"worst over the set", grid, grid_worst});
  s.push_back({"mean over the set", grid, grid_mean});
  LinesOptions lo;
  lo.points = true;
  plot_lines(s, "controller's w", "e_max (mm)",
             fmt::format("Fig. 15 over {} trajectories; robust w = {:.3f} (worst {:.4f} mm)",
                         set.size(), w_robust, robust_worst),
             (res / "figures" / "fig15_workspace").string(), lo);
  // Map: the two horizontal coordinates (the world axes least aligned with up), one panel per
  // speed side by side through point labels.
  int h1 = 0, h2 = 1;
  {
    int k_up = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(up(i)) > std::abs(up(k_up))) k_up = i;
    h1 = k_up == 0 ? 1 : 0;
    h2 = k_up == 2 ? 1 : 2;
  }
  const char* axn = "xyz";
  std::ostringstream g;
  g << "set xlabel " << gnuplot_quote(fmt::format("centre {} (mm)", axn[h1])) << "\n";
  g << "set ylabel " << gnuplot_quote(fmt::format("centre {} (mm)", axn[h2])) << "\n";
  g << "set cblabel 'w*'\nset palette rgb 33,13,10\nset key outside bottom\n";
  g << "set title "
    << gnuplot_quote(fmt::format("w* of the controller over the workspace "
                                 "(labels: w*; one marker per speed)"))
    << "\n";
  g << "set offsets 5, 5, 5, 5\n";
  g << "plot ";
  for (std::size_t v = 0; v < speeds.size(); ++v)
    g << (v ? ", " : "") << "'-' using 1:2:3 with points pt " << (5 + 2 * static_cast<int>(v))
      << " ps 3 lc palette title " << gnuplot_quote(fmt::format("v = {} m/s", speeds[v]))
      << ", '-' using 1:2:4 with labels offset 0," << (v == 0 ? "1.6" : "-1.6") << " notitle";
  g << "\n";
  for (std::size_t v = 0; v < speeds.size(); ++v)
    for (int rep = 0; rep < 2; ++rep) {
      for (const Member& m : set)
        if (m.speed == speeds[v])
          g << format_double(1e3 * m.centre(h1)) << ' ' << format_double(1e3 * m.centre(h2)) << ' '
            << format_double(m.w_star) << " \"" << fmt::format("{:.2f}", m.w_star) << "\"\n";
      g << "e\n";
    }
  render_gnuplot_figure((res / "figures" / "w_star_map").string(), "w* map", g.str(),
                        FigureOptions{"", 900, 700});

  return fmt::format(
      "{} {}s (radius {} m) x {} speeds = {} trajectories; Fig. 15 on {} points ({:.1f} s), w* "
      "in [{:.3f}, {:.3f}] ({:.1f} s); robust w = {:.4f}: worst e_max {:.4f} mm, mean {:.4f} mm "
      "(paper's w = {}: worst {:.4f} mm) ({:.1f} s); {} closed-loop runs, {:.1f} s in all\n"
      "wrote {}/ and figures fig15_workspace, w_star_map\n",
      set.size() / speeds.size(), kind, radius, speeds.size(), set.size(), points, sweep_s,
      wmin->w_star, wmax->w_star, wstar_s, w_robust, robust_worst, robust_mean, paper_w,
      paper_worst, robust_s, runs, seconds_since(t0), dir.string());
}

}  // namespace pkmlab
