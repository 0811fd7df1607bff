#include "experiments/studies/montecarlo/summary.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "core/errors.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/trials_csv.hpp"
#include "solvers/sampled_margin.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

std::string g4(double v) { return fmt::format("{:.4g}", v); }

namespace {

struct MetricDef {
  const char* column;
  const char* label;
};
const MetricDef kMetrics[] = {
    {"t_s_s", "t_s (s)"},
    {"e_max_mm", "e_max (mm)"},
    {"e_tol_mm", "e_tol (mm)"},
    {"edot_max_mm_s", "e_dot_max (mm/s)"},
    {"edot_tol_mm_s", "e_dot_tol (mm/s)"},
    {"e_max_run_mm", "max abs(e), whole run (mm)"},
    {"peak_force_N", "peak force (N)"},
    {"rhs_evals", "RHS evaluations"},
};
// A machine with orientation's rotation metrics (trials.csv's kRotationCsvColumns).
const MetricDef kRotationMetrics[] = {
    {"e_max_mrad", "rotation e_max (mrad)"},
    {"e_tol_mrad", "rotation e_tol (mrad)"},
    {"edot_max_mrad_s", "rotation e_dot_max (mrad/s)"},
    {"edot_tol_mrad_s", "rotation e_dot_tol (mrad/s)"},
    {"e_max_run_mrad", "rotation max abs(e), whole run (mrad)"},
};

}  // namespace

nlohmann::json stats_json(const SampleStats& s) {
  // No sample, no statistic: null, never a made-up 0.
  const auto v = [&](double x) { return s.n > 0 ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {{"n", s.n},      {"mean", v(s.mean)}, {"std", v(s.std)}, {"min", v(s.min)},
          {"p5", v(s.p5)}, {"p50", v(s.p50)},   {"p95", v(s.p95)}, {"max", v(s.max)}};
}

namespace {

std::string describe(const Distribution& d, bool relative, const std::string& unit,
                     double scale = 1.0) {
  const auto v = [&](double x) {
    return fmt::format("{:g}{}", (relative ? 100.0 : scale) * x, relative ? " %" : unit);
  };
  switch (d.kind) {
    case Distribution::Kind::Fixed:
      return "fixed";
    case Distribution::Kind::Uniform:
      if (relative && d.a == -d.b) return fmt::format("uniform +-{}", v(d.b));
      return fmt::format("uniform [{}, {}]", v(d.a), v(d.b));
    case Distribution::Kind::Normal:
      return fmt::format("normal, mean {}, sigma {}", v(d.a), v(d.b));
  }
  return "?";
}

std::vector<std::pair<std::string, std::string>> perturbation_lines(const StudyConfig& cfg,
                                                                    const ParameterSpecs& specs) {
  const Perturbations& p = cfg.vary;
  std::vector<std::pair<std::string, std::string>> out;
  const auto add = [&](const std::string& what, const std::string& how) {
    if (how != "fixed") out.emplace_back(what, how);
  };
  const auto add_parameters = [&](bool masses) {
    for (const ParameterDraw& d : p.parameters) {
      const ParameterSpec& s = specs[d.index];
      if ((s.kind == ParameterKind::Mass) != masses || !d.dist) continue;
      const bool relative = s.draw == DrawMode::Relative;
      add(s.label.empty() ? s.name : s.label,
          describe(*d.dist, relative, s.unit.empty() || relative ? "" : " " + s.unit));
    }
  };
  add_parameters(true);
  add("payload on the platform (true plant only)", describe(p.payload_kg, false, " kg"));
  if (p.payload_gyration_m > 0.0)
    out.emplace_back("payload's radius of gyration (its inertia m k^2 about each platform axis)",
                     fmt::format("{:g} mm", 1e3 * p.payload_gyration_m));
  add_parameters(false);
  add("initial position error, each axis", describe(p.initial_position_m, false, " mm", 1e3));
  add("initial orientation error, each component of the rotation vector",
      describe(p.initial_orientation_rad, false, " deg", 180.0 / kPi));
  const EffectDraws& e = p.effects;
  add("friction of the actuated joints (x 1 + delta)", describe(e.friction, true, ""));
  add("friction of the passive joints (x 1 + delta)", describe(e.passive_friction, true, ""));
  add("actuators' force-loop bandwidth", describe(e.actuator_bandwidth, true, ""));
  add("structural mode's frequency", describe(e.mode_frequency, true, ""));
  add("structural mode's damping ratio", describe(e.mode_damping, true, ""));
  add("encoders' resolution (per count)", describe(e.encoder_resolution, true, ""));
  if (e.delay_low >= 0)
    out.emplace_back("measurement delay", fmt::format("uniform over {} .. {} control periods",
                                                      e.delay_low, e.delay_high));
  if (p.noise_sigma_m > 0)
    out.emplace_back("joint measurement noise",
                     fmt::format("white, sigma {:g} um, held {:g} ms", 1e6 * p.noise_sigma_m,
                                 1e3 * p.noise_hold_s));
  return out;
}

// With the measurement delay drawn: per controller and delay, the stable trials, the limit
// cycles and the stable trials' e_max p95 (markdown; the same in j["controllers"][c]["by_delay"]).
std::string by_delay(const TrialTable& t, const StudyConfig& cfg, nlohmann::json& j) {
  const std::size_t C = cfg.controllers.size(), c_delay = t.col("delay_periods"),
                    c_status = t.col("status"), c_verdict = t.col("verdict"),
                    c_emax = t.col("e_max_mm");
  std::ostringstream md;
  md << "By measurement delay (control periods): stable trials / limit cycles / failed, and the "
        "stable trials' e_max p95 (mm):\n\n| controller |";
  std::set<long> delays;
  for (std::size_t r = 0; r < t.rows.size(); ++r) delays.insert(std::lround(t.number(r, c_delay)));
  for (const long d : delays) md << " delay " << d << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < delays.size(); ++k) md << "---|";
  md << "\n";
  for (std::size_t c = 0; c < C; ++c) {
    md << "| " << md_cell(cfg.controllers[c].label) << " |";
    nlohmann::json per = nlohmann::json::object();
    for (const long d : delays) {
      std::int64_t stable = 0, lc = 0, failed = 0;
      std::vector<double> e;
      for (std::size_t r = c; r < t.rows.size(); r += C) {
        if (std::lround(t.number(r, c_delay)) != d) continue;
        if (t.rows[r][c_status] != "ok") {
          ++failed;
        } else if (t.rows[r][c_verdict] == "limit_cycle") {
          ++lc;
        } else {
          ++stable;
          e.push_back(t.number(r, c_emax));
        }
      }
      const SampleStats st = sample_stats(e);
      per[std::to_string(d)] = {
          {"stable", stable},
          {"limit_cycles", lc},
          {"failed", failed},
          {"e_max_mm_p95_stable", st.n > 0 ? nlohmann::json(st.p95) : nlohmann::json(nullptr)}};
      md << fmt::format(" {} / {} / {}, {} |", stable, lc, failed, st.n > 0 ? g4(st.p95) : "-");
    }
    j["controllers"][c]["by_delay"] = per;
    md << "\n";
  }
  md << "\n";
  return md.str();
}

}  // namespace

Summary summarise(const Study& study, std::uint64_t seed, std::int64_t trials,
                  const fs::path& csv) {
  const StudyConfig& cfg = study.config();
  const TrialTable t = read_trials_csv(csv, study.csv_columns());
  const std::size_t C = cfg.controllers.size();
  if (t.rows.size() != static_cast<std::size_t>(trials) * C)
    throw Error(fmt::format("{}: {} rows, expected {} trials x {} controllers", csv.string(),
                            t.rows.size(), trials, C));
  const std::size_t c_status = t.col("status"), c_reason = t.col("reason"),
                    c_settled = t.col("settled"), c_mass = t.col("moving_mass_error_percent"),
                    c_payload = t.col("payload_kg"), c_emax = t.col("e_max_mm"),
                    c_verdict = t.col("verdict"), c_freq = t.col("osc_frequency_hz");
  // The margin computed before each trial (sampled-data control), against its verdict, at the
  // radius limit the margin itself uses.
  const bool has_margin =
      std::find(t.columns.begin(), t.columns.end(), "margin_radius") != t.columns.end();
  const std::size_t c_margin = has_margin ? t.col("margin_radius") : 0;
  const double radius_limit =
      margin_radius_limit(cfg.sim.sim.control_rate_hz, cfg.sim.sim.t_end - cfg.sim.sim.t_start);
  std::string margin_line;
  std::vector<MetricDef> metrics(std::begin(kMetrics), std::end(kMetrics));
  if (std::find(t.columns.begin(), t.columns.end(), "e_max_mrad") != t.columns.end())
    metrics.insert(metrics.end() - 2, std::begin(kRotationMetrics), std::end(kRotationMetrics));
  Summary s;
  nlohmann::json& j = s.json;
  j["study"] = cfg.name;
  j["seed"] = seed;
  j["trials"] = trials;
  j["controller_mass_factor"] = cfg.controller_mass_factor;
  j["forced_response_lead_s"] = cfg.sim.forced_lead_s;
  j["plant"] = cfg.sim.plant;
  nlohmann::json pert = nlohmann::json::object();
  const ParameterSpecs& specs = study.machine().parameters().specs();
  for (const auto& [what, how] : perturbation_lines(cfg, specs)) pert[what] = how;
  j["perturbations"] = pert;
  j["percentiles"] = "linear between order statistics (Hyndman-Fan type 7); std with n - 1";
  j["controllers"] = nlohmann::json::array();

  std::ostringstream md;
  md << fmt::format("### Study `{}`: {} trials, seed {}\n\n", cfg.name, trials, seed);
  md << fmt::format(
      "Plant: the {} model with the drawn true parameters; controllers' model: the nominal "
      "masses x {:g} (w and M_l reading of the configuration). What varies from trial to trial "
      "(each independently):\n\n",
      cfg.sim.plant == "rigid" ? "rigid-body" : "simplified", cfg.controller_mass_factor);
  for (const auto& [what, how] : perturbation_lines(cfg, specs))
    md << "- " << what << ": " << how << "\n";
  md << fmt::format(
      "\nEach trial runs every controller on the same machine (common random numbers). Metrics "
      "as Table 2 (MODEL.md section 5; forced response started {:g} s before t = 0), over the "
      "trials that did not fail and whose loop is not a limit cycle; t_s over the settled ones. "
      "A failed trial is counted under its reason, and a limit cycle (a sustained oscillation "
      "after the transient, MODEL.md section 5.11: its e_max is an oscillating loop's, not a "
      "stable loop's tracking error) as one; neither enters a statistic. A trial whose run is "
      "a limit cycle but whose forced response failed is counted under the failure.\n\n",
      cfg.sim.forced_lead_s);
  md << "| controller | trials | stable | limit cycles (rate, median frequency) | failed | "
        "failures by reason | not settled |\n"
        "|---|---|---|---|---|---|---|\n";
  std::ostringstream table;
  table << "| controller | metric | mean | std | p5 | p50 | p95 | max |\n"
           "|---|---|---|---|---|---|---|---|\n";

  for (std::size_t c = 0; c < C; ++c) {
    const StudyController& sc = cfg.controllers[c];
    std::map<std::string, std::int64_t> reasons;
    std::int64_t ok = 0, settled = 0, limit_cycles = 0, undetermined = 0;
    std::int64_t judged = 0, predicted = 0;  // trials with a margin and a verdict; agreeing
    std::vector<double> lc_freq;
    std::map<std::string, std::vector<double>> values;
    ControllerSample em{sc.label, {}, {}}, vm{sc.label, {}, {}}, vp{sc.label, {}, {}};
    for (std::size_t r = c; r < t.rows.size(); r += C) {
      const auto& row = t.rows[r];
      if (row[c_status] != "ok") {
        ++reasons[row[c_reason]];
        continue;
      }
      ++ok;
      if (has_margin && !row[c_margin].empty() &&
          (row[c_verdict] == "limit_cycle" || row[c_verdict] == "stable")) {
        ++judged;
        predicted += (t.number(r, c_margin) < radius_limit) == (row[c_verdict] == "stable");
      }
      if (row[c_verdict] == "limit_cycle") {
        ++limit_cycles;
        lc_freq.push_back(t.number(r, c_freq));
        continue;
      }
      if (row[c_verdict] != "stable") ++undetermined;
      const bool is_settled = row[c_settled] == "1";
      if (is_settled) ++settled;
      for (const MetricDef& m : metrics) {
        const std::size_t i = t.col(m.column);
        if (std::string(m.column) == "t_s_s" && !is_settled) continue;
        values[m.column].push_back(t.number(r, i));
      }
      const double e = t.number(r, c_emax);
      em.values.push_back(e);
      vm.values.push_back(e);
      vm.x.push_back(t.number(r, c_mass));
      vp.values.push_back(e);
      vp.x.push_back(t.number(r, c_payload));
    }
    nlohmann::json cj;
    cj["key"] = sc.key;
    cj["label"] = sc.label;
    cj["trials"] = trials;
    cj["ok"] = ok;
    cj["failed"] = trials - ok;
    cj["stable"] = ok - limit_cycles - undetermined;
    cj["limit_cycles"] = limit_cycles;
    cj["limit_cycle_rate"] = static_cast<double>(limit_cycles) / static_cast<double>(trials);
    cj["undetermined"] = undetermined;
    if (has_margin) cj["margin_predicts_verdict"] = {{"trials", judged}, {"agree", predicted}};
    if (has_margin && judged > 0)
      margin_line += fmt::format("{}{} {} of {}", margin_line.empty() ? "" : ", ", sc.label,
                                 predicted, judged);
    const SampleStats fs_ = sample_stats(lc_freq);
    cj["limit_cycle_frequency_hz"] = stats_json(fs_);
    cj["failures_by_reason"] = nlohmann::json::object();
    for (const auto& [reason, n] : reasons) cj["failures_by_reason"][reason] = n;
    cj["settled"] = settled;
    cj["not_settled"] = ok - limit_cycles - settled;
    cj["metrics"] = nlohmann::json::object();
    for (const MetricDef& m : metrics) {
      const SampleStats st = sample_stats(values[m.column]);
      cj["metrics"][m.column] = stats_json(st);
      if (st.n > 0)
        table << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", md_cell(sc.label),
                             m.label, g4(st.mean), g4(st.std), g4(st.p5), g4(st.p50), g4(st.p95),
                             g4(st.max));
      else
        table << fmt::format("| {} | {} | - | - | - | - | - | - |\n", md_cell(sc.label), m.label);
    }
    j["controllers"].push_back(cj);
    std::string by_reason;
    for (const auto& [reason, n] : reasons)
      by_reason += (by_reason.empty() ? "" : ", ") + fmt::format("{} {}", reason, n);
    const std::string lc =
        limit_cycles == 0
            ? "0"
            : fmt::format("{} ({:.1f} %, {} Hz)", limit_cycles,
                          100.0 * static_cast<double>(limit_cycles) / static_cast<double>(trials),
                          g4(fs_.p50));
    md << fmt::format("| {} | {} | {}{} | {} | {} | {} | {} |\n", md_cell(sc.label), trials,
                      ok - limit_cycles - undetermined,
                      undetermined > 0 ? fmt::format(" (+{} undetermined)", undetermined) : "", lc,
                      trials - ok, by_reason.empty() ? "-" : by_reason,
                      ok - limit_cycles - settled);
    if (!em.values.empty()) {
      s.emax.push_back(std::move(em));
      s.vs_mass.push_back(std::move(vm));
      s.vs_payload.push_back(std::move(vp));
    }
  }
  md << "\n";
  if (!margin_line.empty())
    md << fmt::format(
        "The margin computed before each trial (docs/MODEL.md section 5.12: predicted unstable "
        "above the radius {:.5f}) agrees with the trial's verdict on: {} (trials with a stable "
        "or limit-cycle verdict).\n\n",
        radius_limit, margin_line);
  md << table.str() << "\n";
  if (std::find(t.columns.begin(), t.columns.end(), "delay_periods") != t.columns.end())
    md << by_delay(t, cfg, j);
  s.markdown = md.str();
  return s;
}

}  // namespace pkmlab
