// Identification on Eq. 21 (the machine's trajectory) and on the optimised excitation.
#include "experiments/studies/identify.hpp"

#include <fmt/core.h>

#include <filesystem>
#include <fstream>

#include "core/analysis/identification.hpp"
#include "experiments/config/optimisation.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/trajectories.hpp"
#include "experiments/io/files.hpp"
#include "experiments/plots/plot.hpp"
#include "experiments/plots/validation.hpp"
#include "experiments/studies/excitation.hpp"
#include "experiments/studies/stopwatch.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

nlohmann::json vec_json(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

// Per-joint weights 1 / sigma_i^2 from the residuals of a first, unweighted fit (the textbook
// two-step weighted least squares).
Eigen::VectorXd joint_variance_weights(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& y,
                                       const Eigen::VectorXd& theta) {
  const Eigen::VectorXd res = y - Phi * theta;
  const Eigen::Index n = y.size() / 3;
  Vec3 var = Vec3::Zero();
  for (Eigen::Index k = 0; k < n; ++k)
    for (int i = 0; i < 3; ++i) var(i) += res(3 * k + i) * res(3 * k + i);
  var /= static_cast<double>(n);
  Eigen::VectorXd w(y.size());
  for (Eigen::Index k = 0; k < n; ++k)
    for (int i = 0; i < 3; ++i) w(3 * k + i) = 1.0 / std::max(var(i), 1e-300);
  return w;
}

nlohmann::json ls_json(const LeastSquaresResult& r, const std::vector<std::string>& names,
                       const ParamVector& truth) {
  nlohmann::json j;
  j["theta"] = vec_json(r.theta);
  j["std_dev"] = vec_json(r.std_dev);
  nlohmann::json rel = nlohmann::json::array();
  for (Eigen::Index q = 0; q < r.theta.size(); ++q) rel.push_back(r.theta(q) / truth(q));
  j["theta_over_true"] = rel;
  j["condition"] = r.condition;
  j["condition_scaled"] = r.condition_scaled;
  j["residual_rms"] = r.residual_rms;
  j["sigma"] = std::sqrt(r.sigma2);
  j["rank"] = r.base.rank;
  nlohmann::json ind = nlohmann::json::array(), dep = nlohmann::json::array();
  for (int k : r.base.independent) ind.push_back(names[static_cast<std::size_t>(k)]);
  for (int k : r.base.dependent) dep.push_back(names[static_cast<std::size_t>(k)]);
  j["base_parameters"] = ind;
  j["unidentifiable"] = dep;
  return j;
}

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
  const ParamVector th_true = truth->theta();
  const double w_model = truth->parameters()["model.mass_factor_w"];
  nlohmann::json out = nlohmann::json::object();
  out["machine"] = truth->type();
  out["theta_names"] = names;
  out["theta_true"] = vec_json(th_true);
  out["model_w"] = w_model;
  out["measurement"] = {
      {"rate_hz", mo.rate_hz}, {"q_noise", mo.q_noise},   {"q_quantum", mo.q_quantum},
      {"f_noise", mo.f_noise}, {"seed", mo.seed},         {"filter", "Savitzky-Golay, zero phase"},
      {"sg_half", mo.sg_half}, {"sg_order", mo.sg_order}, {"forces", "rigid-body prototype"}};
  std::string text;
  for (const Case& c : cases) {
    MeasurementOptions m = mo;
    m.t_to = c.duration;
    const std::vector<IdentificationSample> data = measure_motion(*truth, *c.trajectory, m);
    Eigen::MatrixXd Phi;
    Eigen::VectorXd y;
    stacked_regressor(*truth, data, Phi, y);
    const LeastSquaresResult ols = weighted_least_squares(Phi, y);
    const LeastSquaresResult wls =
        weighted_least_squares(Phi, y, joint_variance_weights(Phi, y, ols.theta));
    // Noise-free data with exact derivatives: the best lumped fit the prototype allows.
    MeasurementOptions clean;
    clean.rate_hz = mo.rate_hz;
    clean.t_to = c.duration;
    clean.exact_derivatives = true;
    const std::vector<IdentificationSample> exact = measure_motion(*truth, *c.trajectory, clean);
    Eigen::MatrixXd Phe;
    Eigen::VectorXd ye;
    stacked_regressor(*truth, exact, Phe, ye);
    const LeastSquaresResult best = weighted_least_squares(Phe, ye);
    // What the estimate implies for w, per component, given the true masses.
    const WFamily fam = w_family(*truth, *truth, exact);
    nlohmann::json implied = nlohmann::json::array();
    for (Eigen::Index q = 0; q < th_true.size(); ++q) {
      const double slope = fam.theta_at_1(q) - fam.theta_at_0(q);
      if (std::abs(slope) > 1e-9 * std::abs(th_true(q)))
        implied.push_back((wls.theta(q) - fam.theta_at_0(q)) / slope);
      else
        implied.push_back(nullptr);
    }
    // The validation's RMS criterion (relative to the prototype's force) as weights.
    const Eigen::Index ns = ye.size() / 3;
    Vec3 peak = Vec3::Zero();
    for (Eigen::Index k = 0; k < ns; ++k) peak = peak.cwiseMax(ye.segment<3>(3 * k).cwiseAbs());
    Eigen::VectorXd wr(ye.size());
    bool rel_ok = true;
    for (Eigen::Index k = 0; k < ye.size(); ++k) {
      const double sc = leg_peak ? peak(k % 3) : ye(k);
      rel_ok = rel_ok && std::abs(sc) > 0;
      wr(k) = rel_ok ? 1.0 / (sc * sc) : 1.0;
    }
    const double w_abs = best_fit_w(*truth, exact);
    const double w_rel = rel_ok ? best_fit_w(*truth, exact, wr) : 0.0;
    nlohmann::json cj;
    cj["label"] = c.label;
    cj["duration_s"] = c.duration;
    cj["samples"] = data.size();
    cj["ols"] = ls_json(ols, names, th_true);
    cj["wls"] = ls_json(wls, names, th_true);
    cj["noise_free_exact"] = ls_json(best, names, th_true);
    cj["implied_w"] = implied;
    cj["w_family_affinity_error"] = fam.affinity_error;
    cj["best_fit_w_absolute"] = w_abs;
    if (rel_ok) cj["best_fit_w_validation_rms"] = w_rel;
    cj["deviation_scale"] = leg_peak ? "leg_peak" : "instantaneous";
    out["cases"][c.key] = cj;
    text += fmt::format("{}: cond {:.4g} (scaled {:.4g}); WLS theta / true =", c.label,
                        wls.condition, wls.condition_scaled);
    for (Eigen::Index q = 0; q < th_true.size(); ++q)
      text += fmt::format(" {} {:.4f} +- {:.2g}", names[static_cast<std::size_t>(q)],
                          wls.theta(q) / th_true(q), wls.std_dev(q) / th_true(q));
    text += fmt::format("; best lumped w {:.4f}\n", rel_ok ? w_rel : w_abs);
  }
  // The validation's NLopt w*, when its result is there.
  const fs::path res(results), dir = res / folder;
  const fs::path wfile = res / "optimisation" / "w.json";
  if (std::ifstream in(wfile); in) {
    try {
      const nlohmann::json w = nlohmann::json::parse(in);
      out["validation_w"] = {{"file", (fs::path("optimisation") / "w.json").string()},
                             {"value", w}};
      register_input(wfile.string());
    } catch (const nlohmann::json::exception&) {
      throw Error(wfile.string() + ": not valid JSON");
    }
  }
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
    text += fmt::format("excitation: cond {:.4g} -> {:.4g} in {} evaluations ({:.2f} s)\n",
                        er->start_condition, er->condition, er->opt.evaluations, opt_s);
  }
  write_json_atomic((dir / "identification.json").string(), out);
  RunInfo info{command_line, config_file, std::string(root.source_text()), mo.seed};
  write_run_info(dir.string(), info, {{"outputs", {(dir / "identification.json").string()}}});
  text += fmt::format("wrote {}/ ({:.1f} s)\n", dir.string(), seconds_since(t0));
  return text;
}

}  // namespace pkmlab
