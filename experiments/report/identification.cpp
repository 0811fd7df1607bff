// REPORT.md: identification of the prototype's base parameters, the lumped model as a model
// reduction and the optimised excitation (docs/MODEL.md section 8.2), from identification/ under
// a machine's results folder. Every sentence that states a finding is written
// from the computed values.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

using Json = nlohmann::json;

double number(const Json& j) { return j.get<double>(); }

const char* kKeys[] = {"default", "excitation"};

// The base estimates against the truth: bias and variance apart.
void base_table(std::ostream& md, const Json& j) {
  const auto& names = j.at("base_names");
  md << "| motion | parameter | true | exact-derivative error | filter bias (noise-free) | "
        "WLS estimate (seed) | bias of the mean | bias / SD of the mean | empirical SD | "
        "predicted SD, filter-correlated | predicted SD, white |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const char* key : kKeys) {
    if (!j.at("cases").contains(key)) continue;
    const auto& c = j.at("cases").at(key);
    const auto& b = c.at("base");
    const auto& w = b.at("wls");
    for (std::size_t q = 0; q < names.size(); ++q)
      md << fmt::format(
          "| {} | {} | {:.6g} | {:.2g} | {:+.3g} | {:.6g} | {:+.3g} | {:+.2f} | {:.3g} | {:.3g} | "
          "{:.3g} |\n",
          q == 0 ? c.at("label").get<std::string>() : "", names.at(q).get<std::string>(),
          number(b.at("true").at(q)), number(b.at("exact").at("error").at(q)),
          number(b.at("filtered").at("bias").at(q)), number(w.at("trial0").at("theta").at(q)),
          number(w.at("bias").at(q)), number(w.at("bias_over_sd_of_mean").at(q)),
          number(w.at("empirical_std_dev").at(q)),
          number(w.at("predicted_std_dev_filter_correlated").at(q)),
          number(w.at("predicted_std_dev_white").at(q)));
  }
  md << "\n";
}

// The findings on the base estimates, one motion: each from its values.
void base_findings(std::ostream& md, const Json& j, const Json& c) {
  const auto& names = j.at("base_names");
  const auto& b = c.at("base");
  const std::string label = c.at("label").get<std::string>();
  double exact_rel = 0;
  std::size_t worst_filter = 0;
  double worst_filter_rel = -1;
  double lo_f = std::numeric_limits<double>::infinity(), hi_f = 0, lo_w = lo_f, hi_w = 0;
  std::vector<std::string> biased;
  const auto& w = b.at("wls");
  for (std::size_t q = 0; q < names.size(); ++q) {
    const double sd = number(w.at("empirical_std_dev").at(q));
    const double scale = std::max(std::abs(number(b.at("true").at(q))), sd);
    exact_rel = std::max(exact_rel, std::abs(number(b.at("exact").at("error").at(q))) / scale);
    const double fb = sd > 0 ? std::abs(number(b.at("filtered").at("bias").at(q))) / sd : 0.0;
    if (fb > worst_filter_rel) worst_filter_rel = fb, worst_filter = q;
    if (sd > 0) {
      const double rf = number(w.at("predicted_std_dev_filter_correlated").at(q)) / sd;
      const double rw = number(w.at("predicted_std_dev_white").at(q)) / sd;
      lo_f = std::min(lo_f, rf), hi_f = std::max(hi_f, rf);
      lo_w = std::min(lo_w, rw), hi_w = std::max(hi_w, rw);
    }
    if (std::abs(number(w.at("bias_over_sd_of_mean").at(q))) > 3.0)
      biased.push_back(names.at(q).get<std::string>());
  }
  const int trials = b.at("trials").get<int>();
  md << fmt::format(
      "- {}: with exact derivatives and no noise the estimate recovers theta_b to a relative "
      "error of {:.1e} (round-off). The derivative filter alone biases {} by {:+.3g}, {:.2f} of "
      "its empirical SD. Over {} noisy trials the filter-correlated prediction is {:.2f} to "
      "{:.2f} times the empirical SD, the white-noise one {:.2f} to {:.2f} times. ",
      label, exact_rel, names.at(worst_filter).get<std::string>(),
      number(b.at("filtered").at("bias").at(worst_filter)), worst_filter_rel, trials, lo_f, hi_f,
      lo_w, hi_w);
  if (biased.empty()) {
    md << "No parameter's mean differs from its true value by more than 3 SD of the mean.\n";
  } else {
    std::string list;
    for (const std::string& n : biased) {
      if (!list.empty()) list += ", ";
      list += n;
    }
    md << fmt::format(
        "The mean differs from the true value by more than 3 SD of the mean for {}.\n", list);
  }
  int failed = 0;
  std::string fails;
  for (const auto& k : b.at("consistency"))
    if (!k.at("pass").get<bool>()) {
      ++failed;
      if (!fails.empty()) fails += ", ";
      fails += k.at("name").get<std::string>();
    }
  const std::string verdict =
      failed == 0 ? std::string("every physical-consistency check passes")
                  : fmt::format("{} physical-consistency check(s) fail: {}", failed, fails);
  if (b.contains("fraction_name"))  // a machine with one distal link (not the hexapod)
    md << fmt::format("  The identified {} is {:.4f} +- {:.2g} (true {:.4f}); {}.\n",
                      b.at("fraction_name").get<std::string>(), number(b.at("implied_w")),
                      number(b.at("implied_w_std_dev")), number(b.at("true_fraction")), verdict);
  else
    md << fmt::format("  Of the identified base parameters {}.\n", verdict);
}

void consistency_table(std::ostream& md, const Json& j) {
  md << "| motion | check (WLS, seed) | value | bound | margin | margin / SD | pass |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const char* key : kKeys) {
    if (!j.at("cases").contains(key)) continue;
    const auto& c = j.at("cases").at(key);
    bool first = true;
    for (const auto& k : c.at("base").at("consistency")) {
      const auto& sd = k.at("margin_sd");
      md << fmt::format("| {} | {} | {:.5g} | {:.5g} | {:.3g} | {} | {} |\n",
                        first ? c.at("label").get<std::string>() : "",
                        k.at("name").get<std::string>(), number(k.at("value")),
                        number(k.at("bound")), number(k.at("margin")),
                        sd.is_null() ? "inf" : fmt::format("{:.1f}", number(sd)),
                        k.at("pass").get<bool>() ? "pass" : "FAIL");
      first = false;
    }
  }
  md << "\n";
}

// The lumped model as a model reduction: its projection, estimate, residual and prediction.
void lumped_section(std::ostream& md, const Json& j) {
  const auto& names = j.at("theta_names");
  md << "| motion | parameter | projection (noise-free, exact) | WLS estimate (seed) | estimate / "
        "projection | std dev (white) |\n|---|---|---|---|---|---|\n";
  for (const char* key : kKeys) {
    if (!j.at("cases").contains(key)) continue;
    const auto& c = j.at("cases").at(key);
    for (std::size_t q = 0; q < names.size(); ++q)
      md << fmt::format(
          "| {} | {} | {:.6g} | {:.6g} | {:.4f} | {:.2g} |\n",
          q == 0 ? c.at("label").get<std::string>() : "", names.at(q).get<std::string>(),
          number(c.at("noise_free_exact").at("theta").at(q)), number(c.at("wls").at("theta").at(q)),
          number(c.at("wls").at("theta_over_reference").at(q)),
          number(c.at("wls").at("std_dev").at(q)));
  }
  md << "\n";
  for (const char* key : kKeys) {
    if (!j.at("cases").contains(key)) continue;
    const auto& c = j.at("cases").at(key);
    md << fmt::format(
        "- {}: the lumped projection leaves a relative RMS residual of {:.3g} of the prototype's "
        "joint forces",
        c.at("label").get<std::string>(), number(c.at("lumped_residual_relative_rms")));
    if (c.contains("prediction")) {
      const auto& p = c.at("prediction");
      const double l = number(p.at("lumped_relative_rms")), b = number(p.at("base_relative_rms"));
      const std::string other =
          j.at("cases").at(p.at("on").get<std::string>()).at("label").get<std::string>();
      md << fmt::format(
          "; fitted here, it predicts the {}'s forces with a relative RMS error of {:.3g}, the "
          "base model fitted here with {:.2g} ({})",
          other, l, b,
          b < 1e-9 ? std::string("the base model predicts to round-off")
          : l > b  ? fmt::format("the lumped model's error is {:.3g} times the base model's", l / b)
                   : std::string("the lumped model predicts at least as well"));
    }
    md << fmt::format(". Best lumped w in closed form (true masses): {:.4f} (absolute residuals)",
                      number(c.at("best_fit_w_absolute")));
    if (c.contains("best_fit_w_validation_rms"))
      md << fmt::format(", {:.4f} with the model validation's RMS weighting ({})",
                        number(c.at("best_fit_w_validation_rms")),
                        c.at("deviation_scale").get<std::string>());
    md << ".\n";
  }
  if (j.contains("validation_w")) {
    const auto& v = j.at("validation_w").at("value");
    if (v.contains("criteria") && v.at("criteria").contains("rms"))
      md << fmt::format(
          "- The model validation's NLopt w* (`{}`): RMS criterion {:.4f}, minimax {:.4f}.\n",
          j.at("validation_w").at("file").get<std::string>(),
          number(v.at("criteria").at("rms").at("w")),
          number(v.at("criteria").at("minimax").at("w")));
  }
  md << "\n";
}

void excitation_section(std::ostream& md, const Json& e) {
  md << fmt::format(
      "Excitation: {} harmonics at {} Hz about the centre, the condition number ({}) of the "
      "base-parameter regressor taken from {:.4g} to {:.4g}; peak force {:.3g} (limit {}); {} of "
      "{} coefficients at their box bound (+-{} m).\n\n",
      e.at("harmonics").get<int>(), number(e.at("base_frequency_hz")),
      e.at("criterion").get<std::string>(), number(e.at("condition_start")),
      number(e.at("condition_optimum")), number(e.at("peak_force")), number(e.at("force_limit")),
      e.at("coefficients_at_bound").get<int>(), e.at("coefficient_count").get<int>(),
      number(e.at("amplitude_m")));
  md << "| constraint (<= 0 feasible) | value at the optimum | active (within 1e-3) |\n"
        "|---|---|---|\n";
  std::string active, largest;
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& [name, v] : e.at("constraints").items()) {
    const bool a = std::abs(number(v)) <= 1e-3;
    md << fmt::format("| {} | {:+.4f} | {} |\n", name, number(v), a ? "yes" : "no");
    if (a) {
      if (!active.empty()) active += ", ";
      active += name;
    }
    if (number(v) > top) top = number(v), largest = name;
  }
  md << "\n";
  if (!active.empty())
    md << fmt::format("At the optimum the active constraint(s): {}.\n\n", active);
  else
    md << fmt::format("At the optimum no constraint is active; the closest is {} at {:+.4f}.\n\n",
                      largest, top);
}

void identification_machine(std::ostream& md, const fs::path& root, const std::string& link,
                            const std::string& heading) {
  const auto id = study_section(md, root, "identification", heading);
  if (!id) return;
  const auto& j = *id;
  const auto& m = j.at("measurement");
  md << fmt::format(
      "Data: the rigid-body prototype's joint forces along each motion, joint positions sampled "
      "at {} Hz with noise {} and quantum {} (joint units), force noise {}; velocities and "
      "accelerations by a zero-phase Savitzky-Golay filter (window {} samples, order {}). The "
      "truth is the prototype's own base parameters theta_b (docs/MODEL.md section 8.2), "
      "identified by OLS and two-step WLS on their regressor; the spread over {} noise seeds "
      "beside each estimate's predicted SD, with the correlation the filter puts into the "
      "residuals "
      "(up to {} samples apart; a Parzen window of {} lags) and without.\n\n",
      number(m.at("rate_hz")), number(m.at("q_noise")), number(m.at("q_quantum")),
      number(m.at("f_noise")), 2 * m.at("sg_half").get<int>() + 1, m.at("sg_order").get<int>(),
      m.at("noise_trials").get<int>(), 2 * m.at("sg_half").get<int>(),
      j.at("cases").begin()->at("base").at("covariance_lag_samples").get<int>());
  base_table(md, j);
  for (const char* key : kKeys)
    if (j.at("cases").contains(key)) base_findings(md, j, j.at("cases").at(key));
  md << "\n";
  consistency_table(md, j);
  md << fmt::format(
      "The lumped {}-parameter model as a model reduction of the prototype: its reference is "
      "its least-squares projection on noise-free exact data of the prototype.\n\n",
      j.at("theta_names").size());
  lumped_section(md, j);
  if (j.contains("excitation")) excitation_section(md, j.at("excitation"));
  figure_links(md, root / "figures", {"excitation_trajectory", "convergence_excitation"},
               link + "figures/");
  md << "\n";
}

}  // namespace

void identification(std::ostream& md, const MachineResults& m) {
  identification_machine(md, m.root, m.link,
                         "### Identification of the prototype's base parameters");
}

}  // namespace pkmlab::report
