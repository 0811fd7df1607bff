// The adaptive controller's runs, theta^(t) and its figures.
#include "experiments/studies/adaptive.hpp"

#include <fmt/core.h>

#include <filesystem>

#include "core/analysis/identification.hpp"
#include "core/controllers/adaptive.hpp"
#include "experiments/config/trajectories.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/tracking_io.hpp"
#include "experiments/plots/plot.hpp"
#include "experiments/scenario.hpp"
#include "experiments/studies/stopwatch.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

struct AdaptiveRun {
  std::string plant;
  double factor = 1;
  TrackingOutcome outcome;
  ParamVector theta0, theta_true;
  Eigen::VectorXd projection;  // the lumped model's least-squares projection on the plant's data
};

// What theta^ can converge to on `plant`'s machine along the motion: the lumped regressor's
// least-squares fit to the plant's own joint forces along it (noise-free, exact derivatives, at
// the output rate; docs/MODEL.md section 8.2). On the simplified plant it is the true theta; on
// the prototype, the model reduction identification reports.
Eigen::VectorXd lumped_projection(const Scenario& sc, const std::string& plant) {
  MeasurementOptions m;
  m.rate_hz = sc.options().output_rate_hz;
  m.t_from = std::max(sc.options().t_start, 0.0);
  m.t_to = sc.options().t_end;
  m.exact_derivatives = true;
  m.forces = plant == "simplified" ? ForceSource::Simplified : ForceSource::Prototype;
  const std::vector<IdentificationSample> data = measure_motion(*sc.machine(), sc.trajectory(), m);
  Eigen::MatrixXd Phi;
  Eigen::VectorXd y;
  stacked_regressor(*sc.machine(), data, Phi, y);
  return weighted_least_squares(Phi, y).theta;
}

std::string stem(const AdaptiveRun& r) {
  return fmt::format("{}_{}", r.plant, format_double(r.factor));
}

}  // namespace

std::string run_adaptive_study(const TomlTable& root, const std::string& config_file,
                               const std::string& results, const std::string& command_line) {
  const auto t0 = Clock::now();
  SimulationConfig cfg = read_simulation_config(root);
  const TomlTable ad = root.sub("adaptive");
  const std::string key = ad.string("controller", "adaptive");
  const std::vector<double> factors =
      read_uncertainty_factors(ad, "factors", std::vector<double>{0.8, 1.2});
  const std::vector<std::string> plants =
      ad.string_set("plants", std::vector<std::string>{cfg.plant});
  const std::string dir_name = ad.string("folder", "adaptive");
  if (!is_file_name(dir_name)) throw ad.error("folder", kFileNameRule);
  if (!is_file_name(key)) throw ad.error("controller", kFileNameRule);
  const TomlTable sec = root.sub("controllers").sub(key);
  if (!sec.present())
    throw ad.error("controller", fmt::format("names no section [controllers.{}]", key));
  const std::string label = sec.string("label", key);
  const ControllerSpec spec = read_controller(sec);
  if (spec.type() != "adaptive") throw sec.error("type", "the adaptive study needs \"adaptive\"");
  std::unique_ptr<Trajectory> traj = configured_trajectory(root, cfg);
  const std::string traj_label = traj->label();
  std::vector<std::pair<std::string, Scenario>> scenarios;
  for (const std::string& p : plants) {
    SimulationConfig c = cfg;
    set_plant(c, p, ad.field("plants"));
    c.sim.record_states = true;
    scenarios.emplace_back(
        p, Scenario(c, read_trajectory(root.sub("trajectory"), *c.machine.machine, c.sim.t_end,
                                       run_window(c))));
  }
  root.finish();

  ClosedLoopSimulator sim;
  std::vector<AdaptiveRun> runs;
  std::vector<std::string> names;
  for (auto& [plant, sc] : scenarios) {
    const Eigen::VectorXd projection = lumped_projection(sc, plant);
    for (double f : factors) {
      const auto c = sc.controller(sec, spec, f);
      const auto& a = dynamic_cast<const AdaptiveController&>(*c);
      AdaptiveRun r{plant, f, sc.track(sim, *c), a.theta0(), sc.machine()->theta(), projection};
      if (!r.outcome.ok())
        throw Error(fmt::format("adaptive on the {} plant, masses x {}: the loop failed ({}): {}",
                                plant, f, r.outcome.failure_kind(), r.outcome.failure_message()));
      if (names.empty()) names = sc.machine()->theta_names();
      runs.push_back(std::move(r));
    }
  }

  // Files: per run the time series (e and theta^), adaptive.json, the figures.
  const fs::path res(results), dir = res / dir_name;
  nlohmann::json j = nlohmann::json::object();
  j["controller"] = label;
  j["trajectory"] = traj_label;
  j["theta_names"] = names;
  j["runs"] = nlohmann::json::array();
  std::string out;
  for (const AdaptiveRun& r : runs) {
    const SimulationResult& s = r.outcome.run;
    const int n = s.states_per_sample;
    const int off = n - static_cast<int>(r.theta0.size());  // after the plant's own states
    {
      AtomicFile file((dir / "timeseries" / (stem(r) + ".csv")).string());
      CsvWriter csv(file);
      std::vector<std::string> h = {"t", "e_x", "e_y", "e_z"};
      for (const std::string& nm : names) h.push_back("theta_hat_" + nm);
      csv.header(h);
      for (std::size_t k = 0; k < s.samples.size(); ++k) {
        std::vector<double> row = {s.samples[k].t, s.samples[k].e(0), s.samples[k].e(1),
                                   s.samples[k].e(2)};
        for (Eigen::Index q = 0; q < r.theta0.size(); ++q)
          row.push_back(
              s.states[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(off + q)]);
        csv.row(row);
      }
      file.commit();
    }
    nlohmann::json rj = outcome_json(r.outcome);
    rj["plant"] = r.plant;
    rj["uncertainty_factor"] = r.factor;
    rj["timeseries"] = (fs::path(dir_name) / "timeseries" / (stem(r) + ".csv")).string();
    const std::size_t last = (s.samples.size() - 1) * static_cast<std::size_t>(n);
    rj["t_final"] = s.samples.back().t;
    for (Eigen::Index q = 0; q < r.theta0.size(); ++q) {
      const double fin = s.states[last + static_cast<std::size_t>(off + q)];
      rj["theta"].push_back({{"name", names[static_cast<std::size_t>(q)]},
                             {"true", r.theta_true(q)},
                             {"initial", r.theta0(q)},
                             {"final", fin},
                             {"final_over_true", fin / r.theta_true(q)},
                             {"projection", r.projection(q)},
                             {"final_over_projection", fin / r.projection(q)}});
    }
    j["runs"].push_back(rj);
    // Figures: e(t), and theta^(t) / theta with the true values (1) marked.
    std::vector<Series> es(3), ts;
    const char* axes[] = {"e_x", "e_y", "e_z"};
    for (int i = 0; i < 3; ++i) es[static_cast<std::size_t>(i)].label = axes[i];
    for (Eigen::Index q = 0; q < r.theta0.size(); ++q)
      ts.push_back({names[static_cast<std::size_t>(q)] + "^ / true", {}, {}});
    for (std::size_t k = 0; k < s.samples.size(); ++k) {
      for (int i = 0; i < 3; ++i) {
        es[static_cast<std::size_t>(i)].x.push_back(s.samples[k].t);
        es[static_cast<std::size_t>(i)].y.push_back(1e3 * s.samples[k].e(i));
      }
      for (Eigen::Index q = 0; q < r.theta0.size(); ++q) {
        ts[static_cast<std::size_t>(q)].x.push_back(s.samples[k].t);
        ts[static_cast<std::size_t>(q)].y.push_back(
            s.states[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(off + q)] /
            r.theta_true(q));
      }
    }
    ts.push_back({"true values", {s.samples.front().t, s.samples.back().t}, {1.0, 1.0}});
    const std::string what =
        fmt::format("{} on the {} plant, masses x {}", label, r.plant, format_double(r.factor));
    plot_lines(es, "t (s)", "position error (mm)", "Position error: " + what,
               (res / "figures" / ("adaptive_error_" + stem(r))).string());
    plot_lines(ts, "t (s)", "theta^_j / theta_j (true lumped values = 1)",
               "Estimates against the true lumped values: " + what,
               (res / "figures" / ("adaptive_theta_" + stem(r))).string());
    const Table2Metrics& m = *r.outcome.metrics;
    out += fmt::format("{} x{}: e_max {:.4f} mm, t_s {};", r.plant, r.factor, 1e3 * m.e_max,
                       m.t_s ? fmt::format("{:.3f} s", *m.t_s) : "not settled");
    for (const auto& th : rj["theta"])
      out += fmt::format(" {} {:.4f}", th["name"].get<std::string>(),
                         th["final_over_true"].get<double>());
    out += " (theta^(end) / theta)\n";
  }
  write_json_atomic((dir / "adaptive.json").string(), j);
  RunInfo info = run_info(command_line, config_file, root, std::nullopt);
  write_run_info(dir.string(), info, {{"outputs", {(dir / "adaptive.json").string()}}});
  out +=
      fmt::format("wrote {}/ and figures adaptive_* ({:.1f} s)\n", dir.string(), seconds_since(t0));
  return out;
}

}  // namespace pkmlab
