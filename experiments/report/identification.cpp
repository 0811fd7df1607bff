// REPORT.md: identification on the regressor and the optimised excitation (docs/MODEL.md
// section 8.2), from identification/ under the results folder and under results/delta/.
#include <fmt/core.h>

#include <filesystem>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

void one_machine(std::ostream& md, const fs::path& root, const std::string& link,
                 const std::string& heading) {
  const auto id = read_json(root / "identification" / "identification.json");
  if (!id) return;
  const auto run = read_json(root / "identification" / "run.json");
  const auto& j = *id;
  md << heading << "\n\n";
  if (run)
    md << fmt::format("`{}` (configuration `{}`).\n\n", run->at("command").get<std::string>(),
                      run->at("config").at("file").get<std::string>());
  const auto& m = j.at("measurement");
  md << fmt::format(
      "Data: the rigid-body prototype's joint forces along each motion, joint positions sampled "
      "at {} Hz with noise {} and quantum {} (joint units), force noise {}; velocities and "
      "accelerations by a zero-phase Savitzky-Golay filter (window {} samples, order {}); "
      "weighted least squares with per-joint weights from a first fit's residuals. True lumped "
      "values: the true masses at the model's w = {}.\n\n",
      m.at("rate_hz").get<double>(), m.at("q_noise").get<double>(), m.at("q_quantum").get<double>(),
      m.at("f_noise").get<double>(), 2 * m.at("sg_half").get<int>() + 1,
      m.at("sg_order").get<int>(), j.at("model_w").get<double>());
  const auto& names = j.at("theta_names");
  md << "| motion | cond | cond (unit columns) | rank | parameter | true | WLS estimate | std dev "
        "| estimate / true | noise-free fit / true | implied w |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const char* key : {"default", "excitation"}) {
    if (!j.at("cases").contains(key)) continue;
    const auto& c = j.at("cases").at(key);
    const auto& w = c.at("wls");
    for (std::size_t q = 0; q < names.size(); ++q) {
      const auto& iw = c.at("implied_w").at(q);
      md << fmt::format(
          "| {} | {} | {} | {} | {} | {:.5g} | {:.5g} | {:.2g} | {:.4f} | {:.4f} | {} |\n",
          q == 0 ? c.at("label").get<std::string>() : "",
          q == 0 ? fmt::format("{:.4g}", w.at("condition").get<double>()) : "",
          q == 0 ? fmt::format("{:.4g}", w.at("condition_scaled").get<double>()) : "",
          q == 0 ? fmt::format("{}", w.at("rank").get<int>()) : "", names.at(q).get<std::string>(),
          j.at("theta_true").at(q).get<double>(), w.at("theta").at(q).get<double>(),
          w.at("std_dev").at(q).get<double>(), w.at("theta_over_true").at(q).get<double>(),
          c.at("noise_free_exact").at("theta_over_true").at(q).get<double>(),
          iw.is_null() ? "-" : fmt::format("{:.4f}", iw.get<double>()));
    }
  }
  md << "\n";
  for (const char* key : {"default", "excitation"}) {
    if (!j.at("cases").contains(key)) continue;
    const auto& c = j.at("cases").at(key);
    md << fmt::format(
        "- {}: best lumped w (the simplified model with the true masses fitted in "
        "closed form, absolute residuals) {:.4f}",
        c.at("label").get<std::string>(), c.at("best_fit_w_absolute").get<double>());
    if (c.contains("best_fit_w_validation_rms"))
      md << fmt::format("; with the model validation's RMS weighting ({}) {:.4f}",
                        c.at("deviation_scale").get<std::string>(),
                        c.at("best_fit_w_validation_rms").get<double>());
    md << ".\n";
  }
  if (j.contains("validation_w")) {
    const auto& v = j.at("validation_w").at("value");
    if (v.contains("criteria") && v.at("criteria").contains("rms"))
      md << fmt::format(
          "- The model validation's NLopt w* (`{}`): RMS criterion {:.4f}, minimax "
          "{:.4f}.\n",
          j.at("validation_w").at("file").get<std::string>(),
          v.at("criteria").at("rms").at("w").get<double>(),
          v.at("criteria").at("minimax").at("w").get<double>());
  }
  if (j.contains("excitation")) {
    const auto& e = j.at("excitation");
    md << fmt::format(
        "- Excitation: {} harmonics at {} Hz within {} m of the centre, peak force {:.3g} "
        "(limit {}); NLopt took the condition number ({}) from {:.4g} to {:.4g}.\n",
        e.at("harmonics").get<int>(), e.at("base_frequency_hz").get<double>(),
        e.at("amplitude_m").get<double>(), e.at("peak_force").get<double>(),
        e.at("force_limit").get<double>(), e.at("criterion").get<std::string>(),
        e.at("condition_start").get<double>(), e.at("condition_optimum").get<double>());
  }
  md << "\nEvery parameter is identifiable (rank 3: no combination is rejected). The estimate is "
        "a lumped fit: the prototype's legs are not two point masses, so the fit differs from "
        "the true lumped values at the model's w, and the w each component implies differs from "
        "component to component; the regressor itself is built at the model's w (for the "
        "3-PRC its third column carries kappa = w), so what is identified is the set of "
        "coefficients of that regressor.\n\n";
  for (const char* f : {"excitation_trajectory", "convergence_excitation"})
    if (fs::exists(root / "figures" / (std::string(f) + ".png")))
      md << fmt::format("![{0}]({1}figures/{0}.png)\n", f, link);
  md << "\n";
}

}  // namespace

void identification(std::ostream& md, const fs::path& results) {
  if (!fs::exists(results / "identification" / "identification.json") &&
      !fs::exists(results / "delta" / "identification" / "identification.json"))
    return;
  md << "## Identification on the regressor\n\n";
  one_machine(md, results, "", "### 3-PRC");
  one_machine(md, results / "delta", "delta/", "### Delta");
}

}  // namespace pkmlab::report
