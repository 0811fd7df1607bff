// Identification on Eq. 21 (the machine's trajectory) and on the optimised excitation.
#include "experiments/studies/identify.hpp"

#include <fmt/core.h>

#include <filesystem>
#include <fstream>
#include <utility>

#include "core/analysis/identification.hpp"
#include "experiments/config/optimisation.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/trajectories.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/plots/plot.hpp"
#include "experiments/plots/validation.hpp"
#include "experiments/studies/excitation.hpp"
#include "experiments/studies/identify_base.hpp"
#include "experiments/studies/stopwatch.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

struct Case {
  std::string key, label;
  const Trajectory* trajectory;
  double duration;
};

}  // namespace

std::string run_identify_study(const TomlTable& root, const std::string& config_file,
                               const std::string& results, const std::string& command_line) {
  const auto t0 = Clock::now();
  const SimulationConfig cfg = read_simulation_config(root);
  const MachinePtr truth = cfg.machine.machine;
  const TomlTable id = root.sub("identification");
  MeasurementOptions mo;
  mo.rate_hz = id.number_in("rate_hz", 1.0, 1e6, 1000.0);
  mo.q_noise = id.non_negative("q_noise", 0.0);
  mo.q_quantum = id.non_negative("q_quantum", 0.0);
  mo.f_noise = id.non_negative("f_noise", 0.0);
  mo.seed = read_seed(id, 14);
  mo.sg_half = static_cast<int>(id.integer_in("sg_half", 1, 1000, 12));
  mo.sg_order = static_cast<int>(id.integer_in("sg_order", 2, 10, 4));
  if (mo.sg_order >= 2 * mo.sg_half + 1)
    throw id.error("sg_order", "must be below the window 2 sg_half + 1");
  const double duration = id.number_in("duration_s", 0.1, 1e3, cfg.sim.t_end);
  const int trials = static_cast<int>(id.integer_in("noise_trials", 2, 1000, 20));
  // The model validation's deviation scale, for its RMS criterion as weights (1 / f_proto^2 at
  // each instant, or 1 / (the leg's peak |f|)^2 for torques that cross zero).
  const bool leg_peak =
      id.choice("deviation_scale", {"instantaneous", "leg_peak"}, "instantaneous") == "leg_peak";
  const std::string folder = id.string("folder", "identification");
  if (!is_file_name(folder)) throw id.error("folder", kFileNameRule);
  const auto own = configured_trajectory(root, cfg);

  const TomlTable ex = root.sub("excitation");
  ExcitationOptions eo;
  const bool excite = ex.present();
  if (excite && truth->task_space().has_orientation())
    throw root.error("excitation",
                     fmt::format("the Fourier excitation moves a point in R^3; machine '{}' has "
                                 "orientation in its task space (leave [excitation] out: its "
                                 "own trajectory is identified)",
                                 truth->type()));
  if (excite) {
    eo.centre = truth->home();
    if (ex.contains("centre")) {
      const std::vector<double> c = ex.number_list("centre");
      if (c.size() != 3) throw ex.error("centre", "needs [x, y, z] (m)");
      eo.centre = Vec3(c[0], c[1], c[2]);
    }
    eo.harmonics = static_cast<int>(ex.integer_in("harmonics", 1, 10, 3));
    eo.base_frequency_hz = ex.number_in("base_frequency_hz", 0.01, 50.0, 0.5);
    eo.amplitude_m = ex.number_in("amplitude_m", 1e-4, 1.0, 0.03);
    eo.force_limit = ex.positive("force_limit", 60.0);
    eo.sample_rate_hz = ex.number_in("sample_rate_hz", 1.0, 1e4, 100.0);
    eo.scaled = ex.choice("criterion", {"cond", "cond_scaled"}, "cond") == "cond_scaled";
    eo.seed = read_seed(ex, 14);
    eo.stages =
        read_global_local(ex, make_stage("none", 1), make_stage("LN_COBYLA", 400, 1e-6, 0.1), true);
  }
  root.finish();
  // Checked before anything runs: the encoder must resolve each joint's stroke (a quantum of the
  // stroke's size measures no motion and leaves the regressor singular), and each case's samples
  // must hold the filter's window, the covariance's Parzen window and more rows than parameters.
  double stroke = INFINITY;
  for (const JointInfo& j : truth->joints()) stroke = std::min(stroke, j.upper - j.lower);
  if (!(mo.q_quantum <= 1e-3 * stroke))
    throw id.error("q_quantum",
                   fmt::format("above 1e-3 of the shortest joint stroke ({:g} {}): the encoder "
                               "must resolve a stroke into at least 1000 counts",
                               stroke, truth->joints().front().unit));
  const auto check_samples = [&](double seconds, const char* what) {
    const double n = std::floor(seconds * mo.rate_hz + 1e-9) + 1;
    const double need = 2 * mo.sg_half + 1 +
                        std::max<double>(kCovarianceLagFactor * mo.sg_half,
                                         static_cast<double>(truth->theta_names().size()));
    if (n < need)
      throw id.error("rate_hz",
                     fmt::format("gives {:g} samples over {} ({:g} s), fewer than the "
                                 "{:g} the filter's window (2 sg_half + 1 = {}), its "
                                 "covariance window ({} sg_half) and the fit need",
                                 n, what, seconds, need, 2 * mo.sg_half + 1, kCovarianceLagFactor));
  };
  check_samples(duration, "identification.duration_s");
  if (excite) check_samples(1.0 / eo.base_frequency_hz, "the excitation's period");

  // The optimised excitation first (its period is its identification's duration).
  std::optional<ExcitationResult> er;
  double opt_s = 0;
  if (excite) {
    const auto te = Clock::now();
    er = optimise_excitation(*truth, eo);
    opt_s = seconds_since(te);
  }
  std::vector<Case> cases = {{"default", own->label(), own.get(), duration}};
  if (er)
    cases.push_back(
        {"excitation", "optimised excitation", er->trajectory.get(), 1.0 / eo.base_frequency_hz});

  const std::vector<std::string> names = truth->theta_names();
  const double w_model = truth->parameters()["model.mass_factor_w"];
  nlohmann::json out = nlohmann::json::object();
  out["machine"] = truth->type();
  out["theta_names"] = names;
  out["theta_lumped_at_model_w"] = vec_json(truth->theta());
  out["base_names"] = truth->prototype_base_names();
  out["base_true"] = vec_json(truth->prototype_base_theta());
  out["model_w"] = w_model;
  out["measurement"] = {
      {"rate_hz", mo.rate_hz}, {"q_noise", mo.q_noise},   {"q_quantum", mo.q_quantum},
      {"f_noise", mo.f_noise}, {"seed", mo.seed},         {"filter", "Savitzky-Golay, zero phase"},
      {"sg_half", mo.sg_half}, {"sg_order", mo.sg_order}, {"forces", "rigid-body prototype"},
      {"noise_trials", trials}};
  std::string text;
  // Each case's noise-free exact data and fits, for the prediction on the other case.
  struct Exact {
    Eigen::MatrixXd Phi_lumped, Phi_base;
    Eigen::VectorXd y, theta_lumped, theta_base;
  };
  std::vector<Exact> exacts;
  for (const Case& c : cases) {
    MeasurementOptions m = mo;
    m.t_to = c.duration;
    // Noise-free data with exact derivatives: the lumped model's projection and the base truth.
    MeasurementOptions clean;
    clean.rate_hz = mo.rate_hz;
    clean.t_to = c.duration;
    clean.exact_derivatives = true;
    const std::vector<IdentificationSample> exact = measure_motion(*truth, *c.trajectory, clean);
    Exact e;
    nlohmann::json cj;
    cj["label"] = c.label;
    cj["duration_s"] = c.duration;
    cj["base"] = identify_base_parameters(*truth, *c.trajectory, m, trials, exact, e.theta_base);
    stacked_regressor(*truth, exact, e.Phi_base, e.y, RegressorKind::Prototype);
    stacked_regressor(*truth, exact, e.Phi_lumped, e.y);
    const LeastSquaresResult proj = weighted_least_squares(e.Phi_lumped, e.y);
    e.theta_lumped = proj.theta;
    // The lumped estimate from the configured (trial 0) data, against the projection.
    const std::vector<IdentificationSample> data = measure_motion(*truth, *c.trajectory, m);
    Eigen::MatrixXd Phi;
    Eigen::VectorXd y;
    stacked_regressor(*truth, data, Phi, y);
    const LeastSquaresResult ols = weighted_least_squares(Phi, y);
    const LeastSquaresResult wls =
        weighted_least_squares(Phi, y, joint_variance_weights(Phi, y, ols.theta, truth->nq()));
    // The validation's RMS criterion (relative to the prototype's force) as weights.
    const Eigen::Index nq = truth->nq(), ns = e.y.size() / nq;
    Eigen::VectorXd peak = Eigen::VectorXd::Zero(nq);
    for (Eigen::Index k = 0; k < ns; ++k) peak = peak.cwiseMax(e.y.segment(nq * k, nq).cwiseAbs());
    Eigen::VectorXd wr(e.y.size());
    bool rel_ok = true;
    for (Eigen::Index k = 0; k < e.y.size(); ++k) {
      const double sc = leg_peak ? peak(k % nq) : e.y(k);
      rel_ok = rel_ok && std::abs(sc) > 0;
      wr(k) = rel_ok ? 1.0 / (sc * sc) : 1.0;
    }
    const double w_abs = best_fit_w(*truth, exact);
    const double w_rel = rel_ok ? best_fit_w(*truth, exact, wr) : 0.0;
    cj["samples"] = data.size();
    cj["noise_free_exact"] = ls_json(proj, names, proj.theta);
    cj["lumped_residual_relative_rms"] = (e.y - e.Phi_lumped * proj.theta).norm() / e.y.norm();
    cj["ols"] = ls_json(ols, names, proj.theta);
    cj["wls"] = ls_json(wls, names, proj.theta);
    cj["best_fit_w_absolute"] = w_abs;
    if (rel_ok) cj["best_fit_w_validation_rms"] = w_rel;
    cj["deviation_scale"] = leg_peak ? "leg_peak" : "instantaneous";
    out["cases"][c.key] = cj;
    const nlohmann::json& bw = cj["base"]["wls"];
    text += fmt::format(
        "{}: base cond {:.4g} (scaled {:.4g}); WLS theta_b (true) mean bias, SD "
        "empirical / predicted (filter) / (white):\n",
        c.label, cj["base"]["condition"].get<double>(),
        cj["base"]["condition_scaled"].get<double>());
    const auto bn = truth->prototype_base_names();
    for (std::size_t q = 0; q < bn.size(); ++q)
      text += fmt::format(
          "  {:<22} {:.6g} ({:.6g}) bias {:+.3g}, SD {:.3g} / {:.3g} / {:.3g}; filter bias "
          "{:+.3g}\n",
          bn[q], bw["trial0"]["theta"][q].get<double>(), cj["base"]["true"][q].get<double>(),
          bw["bias"][q].get<double>(), bw["empirical_std_dev"][q].get<double>(),
          bw["predicted_std_dev_filter_correlated"][q].get<double>(),
          bw["predicted_std_dev_white"][q].get<double>(),
          cj["base"]["filtered"]["bias"][q].get<double>());
    text += "  ";
    if (cj["base"].contains("fraction_name"))  // a machine with one distal link (not the hexapod)
      text += fmt::format(
          "implied {} {:.4f} +- {:.2g} (true {:.4f}); ",
          cj["base"]["fraction_name"].get<std::string>(), cj["base"]["implied_w"].get<double>(),
          cj["base"]["implied_w_std_dev"].get<double>(), cj["base"]["true_fraction"].get<double>());
    text +=
        fmt::format("lumped residual {:.3g}\n", cj["lumped_residual_relative_rms"].get<double>());
    exacts.push_back(std::move(e));
  }
  // Fit on one motion, predict the other's joint forces (noise-free, exact).
  if (cases.size() == 2)
    for (std::size_t a = 0; a < 2; ++a) {
      const Exact& fit = exacts[a];
      const Exact& other = exacts[1 - a];
      const double ny = other.y.norm();
      const double lumped = (other.y - other.Phi_lumped * fit.theta_lumped).norm() / ny;
      const double base = (other.y - other.Phi_base * fit.theta_base).norm() / ny;
      out["cases"][cases[a].key]["prediction"] = {
          {"on", cases[1 - a].key}, {"lumped_relative_rms", lumped}, {"base_relative_rms", base}};
      text += fmt::format("fit on {}, predict {}: lumped {:.3g}, base {:.3g} (relative RMS)\n",
                          cases[a].key, cases[1 - a].key, lumped, base);
    }
  // The validation's NLopt w*, when its result is there.
  const fs::path res(results), dir = res / folder;
  const fs::path wfile = res / "optimisation" / "w.json";
  if (const auto w = read_json_input_if_present(wfile.string()))
    out["validation_w"] = {{"file", (fs::path("optimisation") / "w.json").string()}, {"value", *w}};
  if (er) {
    nlohmann::json e;
    e["harmonics"] = eo.harmonics;
    e["base_frequency_hz"] = eo.base_frequency_hz;
    e["amplitude_m"] = eo.amplitude_m;
    e["centre"] = {eo.centre(0), eo.centre(1), eo.centre(2)};
    e["criterion"] = eo.scaled ? "cond_scaled" : "cond";
    e["force_limit"] = eo.force_limit;
    e["condition_start"] = er->start_condition;
    e["condition_optimum"] = er->condition;
    e["peak_force"] = er->peak_force;
    nlohmann::json cons = nlohmann::json::object();
    for (std::size_t k = 0; k < er->constraints.size(); ++k)
      cons[excitation_constraint_names()[k]] = er->constraints[k];
    e["constraints"] = cons;
    e["coefficients_at_bound"] = er->coefficients_at_bound;
    e["coefficient_count"] = er->opt.x.size();
    e["objective_regressor"] = "prototype base parameters";
    e["coefficients"] = er->opt.x;
    e["optimisation"] = optimisation_json(OptProblem{}, eo.stages, er->opt);
    out["excitation"] = e;
    AtomicFile file((dir / "excitation.csv").string());
    CsvWriter csv(file);
    csv.header({"t", "x", "y", "z"});
    const double T = 1.0 / eo.base_frequency_hz;
    for (int k = 0; k <= 400; ++k) {
      const double t = T * k / 400.0;
      const Vec3 p = er->trajectory->sample(t).p;
      csv.row({t, p(0), p(1), p(2)});
    }
    file.commit();
    std::vector<Series> s(3);
    const char* ax[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      s[static_cast<std::size_t>(i)].label = std::string(ax[i]) + " - centre";
      for (int k = 0; k <= 400; ++k) {
        const double t = T * k / 400.0;
        s[static_cast<std::size_t>(i)].x.push_back(t);
        s[static_cast<std::size_t>(i)].y.push_back(1e3 *
                                                   (er->trajectory->sample(t).p(i) - eo.centre(i)));
      }
    }
    plot_lines(s, "t (s)", "position about the centre (mm)", "Optimised excitation (one period)",
               (res / "figures" / "excitation_trajectory").string());
    plot_convergence({{"log10 cond", &er->opt}}, "log10 of the condition number",
                     "NLopt: the excitation minimising the regressor's condition number",
                     (res / "figures" / "convergence_excitation").string());
    text +=
        fmt::format("excitation: cond {:.4g} -> {:.4g} in {} evaluations ({:.2f} s); constraints",
                    er->start_condition, er->condition, er->opt.evaluations, opt_s);
    for (std::size_t k = 0; k < er->constraints.size(); ++k)
      text += fmt::format(" {} {:.3g}", excitation_constraint_names()[k], er->constraints[k]);
    text += fmt::format("; {} of {} coefficients at the box bound\n", er->coefficients_at_bound,
                        er->opt.x.size());
  }
  write_json_atomic((dir / "identification.json").string(), out);
  RunInfo info = run_info(command_line, config_file, root, mo.seed);
  write_run_info(dir.string(), info, {{"outputs", {(dir / "identification.json").string()}}});
  text += fmt::format("wrote {}/ ({:.1f} s)\n", dir.string(), seconds_since(t0));
  return text;
}

}  // namespace pkmlab
