// REPORT.md: Table 2 and the tracking figures of a machine (table2/, figures/); beside the paper's
// Table 2, with the discussion of where and why the numbers differ, when the results carry the
// paper's values (paper_reference).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

#include "core/machines/registry.hpp"
#include "experiments/plots/tracking_figures.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

const nlohmann::json* find_run(const nlohmann::json& runs, const std::string& label, double f) {
  for (const auto& r : runs)
    if (r.at("controller") == label && r.at("uncertainty_factor").get<double>() == f &&
        r.at("status") == "ok")
      return &r;
  return nullptr;
}

// The paper's row of this controller label (its "table2" array), or null.
const nlohmann::json* paper_row_of(const nlohmann::json& paper, const std::string& label) {
  for (const auto& r : paper.at("table2"))
    if (r.at("controller") == label) return &r;
  return nullptr;
}

// The factor the figures and the discussion below show (the figures' own, experiments/plots).
constexpr double kDiscussedFactor = 0.8;
// omega_n t_s of a critically damped second-order loop at 2 % (a definition, not a result).
constexpr double kSettle2PercentCriticalTimesOmega = 5.8;

std::string factors_text(const std::map<double, std::pair<double, int>>& dist) {
  std::string s;
  for (const auto& [f, sn] : dist) {
    if (!s.empty()) s += " and ";
    s += fmt::format("x {}", f);
  }
  return s;
}

void paper_discussion(std::ostream& md, const nlohmann::json& runs, const nlohmann::json& paper,
                      const std::map<double, std::pair<double, int>>& dist);

// The gains of the discussed factor's rows, from the parameters the runs used, and the IDC loop's
// bandwidth against the structural mode the gains' limits assume (optimisation/gains_idc.json).
void gains_sentences(std::ostream& md, const MachineResults& m, const nlohmann::json& runs) {
  std::string s;
  for (const auto& r : runs) {
    if (r.at("uncertainty_factor").get<double>() != kDiscussedFactor || !r.contains("parameters"))
      continue;
    const auto& p = r.at("parameters");
    if (r.at("key") == "idc" && p.contains("omega_n_hz") && p.contains("zeta"))
      s += fmt::format("IDC at omega_n = 2 pi {:.3g} Hz, zeta = {}; ", num(p, "omega_n_hz"),
                       num(p, "zeta"));
    if (r.at("key") == "pbrc" && p.contains("Lambda") && p.contains("K")) {
      s += fmt::format("PBRC with Lambda = {} 1/s and K = {} N s/m (K / Lambda = {:.2f} kg)",
                       num(p, "Lambda"), num(p, "K"), num(p, "K") / num(p, "Lambda"));
      if (p.contains("d") && p.contains("eps"))
        s += fmt::format(", d = {}, eps = {}", num(p, "d"), num(p, "eps"));
      s += ". ";
    }
  }
  if (!s.empty())
    md << fmt::format("Gains (masses x {}, the runs' parameters): {}", kDiscussedFactor, s);
  const auto gl = read_json(m.root / "optimisation" / "gains_idc.json");
  const nlohmann::json* idc_row = find_row(runs, "idc", kDiscussedFactor);
  if (gl && idc_row && idc_row->contains("parameters") &&
      idc_row->at("parameters").contains("omega_n_hz") &&
      gl->at("limits").value("structural_resonance_hz", 0.0) > 0.0) {
    const double res = num(gl->at("limits"), "structural_resonance_hz");
    md << fmt::format(
        "IDC's bandwidth omega_n is {:.3g} x the first structural mode of {} Hz that the gains' "
        "limits assume (`{}optimisation/`).",
        num(idc_row->at("parameters"), "omega_n_hz") / res, res, m.link);
  }
  if (!s.empty() || gl) md << "\n\n";
}

// The orientation's metrics of a machine with orientation (each run's "rotation"), beside
// table2.md's position metrics.
void rotation_table(std::ostream& md, const nlohmann::json& runs) {
  bool any = false;
  for (const auto& r : runs) any = any || r.contains("rotation");
  if (!any) return;
  md << "\nThe orientation's errors in the same runs (the components of the rotation vector "
        "log(R_d R^T), their own group with its own threshold, over the same window; MODEL.md "
        "section 10):\n\n| controller | masses x | e_max (mrad) | e_tol (mrad) | "
        "e_dot_max (mrad/s) | e_dot_tol (mrad/s) | loop (orientation) |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    if (!r.contains("rotation")) continue;
    if (r.at("status") != "ok") {
      md << fmt::format("| {} | {} | {} | | | | |\n", r.at("controller").get<std::string>(),
                        num(r, "uncertainty_factor"), r.at("status").get<std::string>());
      continue;
    }
    const auto& o = r.at("rotation");
    std::string verdict = "-";
    if (r.contains("stability") && r.at("stability").is_object() &&
        r.at("stability").contains("rotation"))
      verdict = r.at("stability").at("rotation").at("verdict").get<std::string>();
    md << fmt::format("| {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {} |\n",
                      r.at("controller").get<std::string>(), num(r, "uncertainty_factor"),
                      num(o, "e_max_mrad"), num(o, "e_tol_mrad"), num(o, "edot_max_mrad_s"),
                      num(o, "edot_tol_mrad_s"), verdict);
  }
  md << "\n";
}

}  // namespace

void table2(std::ostream& md, const MachineResults& m) {
  const fs::path& results = m.root;
  const auto runs = read_json(results / "table2" / "table2.json");
  const auto table = read_text(results / "table2" / "table2.md");
  if (!runs || !table) return;
  const auto run =
      heading_and_run(md, "### Table 2: tracking " + trajectory_label(m) + " under parameter error",
                      results / "table2");
  if (run)
    md << fmt::format("Produced by `{}` (configuration `{}`, recorded in `{}table2/run.json`).\n\n",
                      run->at("command").get<std::string>(),
                      run->at("config").at("file").get<std::string>(), m.link);
  // The metrics' constants and the model's w, as the run's configuration states them (the
  // defaults otherwise).
  const double settle = run ? config_number(*run, "metrics.settle_fraction").value_or(0.02) : 0.02;
  const double lead =
      run ? config_number(*run, "metrics.forced_response_lead_s").value_or(10.0) : 10.0;
  const double w_default = default_machine(m.type)->parameters()["model.mass_factor_w"];
  const double w = run ? config_number(*run, "model.mass_factor_w").value_or(w_default) : w_default;
  md << fmt::format(
      "The plant is the rigid-body prototype with the true parameters; each controller uses the "
      "simplified model at w = {} with every mass scaled by the factor. The controller sees "
      "the joints only and recovers the platform state by Newton-Raphson forward kinematics. "
      "Metrics (MODEL.md section 5): t_s is when the run's error minus the loop's forced "
      "response (the same loop started {} s earlier) stays below {} % of the forced response's "
      "peak; e_max and e_tol (range pooled over x, y, z) are taken over t >= t_s, or over the "
      "whole run when the loop has not settled.\n\n",
      w, lead, 100.0 * settle);
  gains_sentences(md, m, *runs);
  md << *table;
  rotation_table(md, *runs);

  // Which direction of the 20 % error is closer to the paper: mean |log(ours / paper)| over the
  // paper's rows and metrics.
  const std::optional<nlohmann::json> paper = paper_reference(m);
  std::map<double, std::pair<double, int>> dist;
  for (const auto& r : *runs) {
    if (!paper || r.at("status") != "ok") continue;
    const nlohmann::json* p = paper_row_of(*paper, r.at("controller").get<std::string>());
    if (!p) continue;
    auto& [sum, n] = dist[r.at("uncertainty_factor").get<double>()];
    for (const char* k : {"e_max_mm", "e_tol_mm", "edot_max_mm_s", "edot_tol_mm_s"}) {
      sum += std::abs(std::log(num(r, k) / num(*p, k)));
      ++n;
    }
  }
  if (!dist.empty()) {
    md << "Distance to the paper's Table 2 (mean |ln(ours / paper)| over its four rows and the "
          "four error metrics):";
    for (const auto& [f, sn] : dist)
      md << fmt::format(" masses x {}: {:.3f};", f, sn.first / sn.second);
    md << "\n\n";
  }

  // The tracking figures of this machine (pkmlab plot), captioned by their titles.
  std::string titles;
  for (const TrackingFigure& f : kTrackingFigures) {
    if (m.type != f.machine || !fs::exists(results / "figures" / (std::string(f.name) + ".png")))
      continue;
    md << fmt::format("![{0}]({1}figures/{0}.png)\n", f.name, m.link);
    titles += std::string(titles.empty() ? "" : "; ") + f.title;
  }
  if (!titles.empty())
    md << fmt::format(
        "\n{}: position error, {}velocity error and joint {}s against time{}; PDFs beside the "
        "PNGs.\n\n",
        titles,
        default_machine(m.type)->task_space().has_orientation()
            ? "orientation error, velocity error, angular "
            : "",
        joint_effort(m).word, paper ? ", as the paper draws them" : "");
  if (paper) paper_discussion(md, *runs, *paper, dist);
}

namespace {

// Where and why our numbers differ from the paper's, with the numbers of this run at the
// discussed factor and the paper's Table 2 (its rows in `paper`).
void paper_discussion(std::ostream& md, const nlohmann::json& runs, const nlohmann::json& paper,
                      const std::map<double, std::pair<double, int>>& dist) {
  const double f = kDiscussedFactor;
  const nlohmann::json* idc = find_run(runs, "IDC", f);
  const nlohmann::json* r1 = find_run(runs, "RIDC(1)", f);
  const nlohmann::json* r2 = find_run(runs, "RIDC(2)", f);
  const nlohmann::json* pb = find_run(runs, "PBRC", f);
  const nlohmann::json* rb = find_run(runs, "RIDC(bounds)", f);
  const nlohmann::json* pd = find_run(runs, "PD+G", f);
  auto param = [](const nlohmann::json* r, const char* k) -> std::optional<double> {
    if (!r || !r->contains("parameters") || !r->at("parameters").contains(k)) return std::nullopt;
    return r->at("parameters").at(k).get<double>();
  };
  // The share of the weight the controller's model leaves to the loop's stiffness.
  const std::string gravity =
      f < 1.0 ? fmt::format(
                    "underestimated gravity load: with the masses x {} the controller "
                    "compensates {:.0f} % of the weight and the remaining {:.0f} % is",
                    f, 100.0 * f, 100.0 * (1.0 - f))
              : fmt::format(
                    "overestimated gravity load: with the masses x {} the controller "
                    "compensates {:.0f} % of the weight and the excess {:.0f} % is",
                    f, 100.0 * f, 100.0 * (f - 1.0));
  md << "#### Where and why our numbers differ from the paper's\n\n";
  const nlohmann::json *p_idc = paper_row_of(paper, "IDC"), *p_r1 = paper_row_of(paper, "RIDC(1)"),
                       *p_r2 = paper_row_of(paper, "RIDC(2)"), *p_pb = paper_row_of(paper, "PBRC");
  if (idc && p_idc && param(idc, "omega_n_hz")) {
    const double wn = 2 * std::numbers::pi * *param(idc, "omega_n_hz");  // rad/s
    const double ts_pred = kSettle2PercentCriticalTimesOmega / wn;
    std::string ts_cmp = "not settled, unlike";
    if (!idc->at("t_s").is_null()) {
      const double rel = (num(*idc, "t_s") - ts_pred) / ts_pred;
      ts_cmp =
          fmt::format("{:.0f} % {} than", 100.0 * std::abs(rel), rel < 0.0 ? "shorter" : "longer");
    }
    md << fmt::format(
        "- **IDC** (e_max {:.2f} mm against {} mm; t_s {} against {} s). Its error includes the "
        "vertical offset left by the {} held by the stiffness M^_x K_P. A critically damped "
        "loop at omega_n = 2 pi {:.3g} Hz settles to 2 % in about {} / omega_n = {:.2f} s; "
        "this t_s is {} that.\n",
        num(*idc, "e_max_mm"), num(*p_idc, "e_max_mm"),
        idc->at("t_s").is_null() ? "not settled" : fmt::format("{:.3f} s", num(*idc, "t_s")),
        num(*p_idc, "t_s"), gravity, wn / (2.0 * std::numbers::pi),
        kSettle2PercentCriticalTimesOmega, ts_pred, ts_cmp);
  }
  if (r1 && r2 && p_r1 && p_r2 && param(r1, "M_M") && param(r2, "M_M")) {
    // RIDC(2) differs from RIDC(1) by its M_M only: its t_s against RIDC(1)'s.
    const bool s1 = !r1->at("t_s").is_null(), s2 = !r2->at("t_s").is_null();
    const bool slower = s1 && (!s2 || num(*r2, "t_s") > num(*r1, "t_s"));
    std::string p_text = "P";
    if (param(r1, "P_scale")) p_text = fmt::format("P = {} I", *param(r1, "P_scale"));
    md << fmt::format(
        "- **RIDC** with the paper's constants: RIDC(1) e_max {:.2f} mm (paper {}), RIDC(2) "
        "{:.2f} mm (paper {}), RIDC(2) t_s {} (paper {} s), RIDC(1) t_s {}. In the boundary "
        "layer the robust term r = rho mu / eps acts as a large extra gain on mu = B^T Q E, "
        "which for {} weighs e_dot more than e: an extra damping that can leave a slow mode. "
        "{}\n",
        num(*r1, "e_max_mm"), num(*p_r1, "e_max_mm"), num(*r2, "e_max_mm"), num(*p_r2, "e_max_mm"),
        s2 ? fmt::format("{:.2f} s", num(*r2, "t_s")) : std::string("not settled within the run"),
        num(*p_r2, "t_s"),
        s1 ? fmt::format("{:.3f} s", num(*r1, "t_s")) : std::string("not settled"), p_text,
        slower ? fmt::format("RIDC(2), with the larger M_M ({} against {}), settles later here.",
                             *param(r2, "M_M"), *param(r1, "M_M"))
               : fmt::format("Here RIDC(2) (M_M {} against {}) does not settle later than "
                             "RIDC(1).",
                             *param(r2, "M_M"), *param(r1, "M_M")));
  }
  if (rb && param(rb, "alpha") && param(r1, "alpha")) {
    // "Less conservative": every computed bound below the paper's.
    int below = 0;
    for (const char* k : {"X_M", "alpha", "M_M", "Phi"}) below += *param(rb, k) < *param(r1, k);
    md << fmt::format(
        "- **RIDC(bounds)**, not in the paper: the bounds of Eq. 42 computed along Eq. 21 for our "
        "prototype and this model error are X_M = {:.3f} m/s^2, alpha = {:.3f}, M_M = {:.3f} "
        "1/kg, Phi = {:.2f} N, against the paper's {:.2f}, {:.2f}, {:.2f}, {:.2f}: {} of the "
        "four below the paper's, with e_max {:.2f} mm and t_s {}.\n",
        *param(rb, "X_M"), *param(rb, "alpha"), *param(rb, "M_M"), *param(rb, "Phi"),
        *param(r1, "X_M"), *param(r1, "alpha"), *param(r1, "M_M"), *param(r1, "Phi"), below,
        num(*rb, "e_max_mm"),
        rb->at("t_s").is_null() ? "not settled" : fmt::format("{:.3f} s", num(*rb, "t_s")));
  }
  if (pb && p_pb && param(pb, "K") && param(pb, "Lambda") && param(pd, "kp")) {
    const double ratio = num(*p_pb, "e_max_mm") / num(*pb, "e_max_mm");
    md << fmt::format(
        "- **PBRC** e_max {:.3f} mm against the paper's {} mm: {} (the paper's / ours = "
        "{:.1f}). With K = {} and Lambda = {} its position stiffness Lambda K = {:.0f} N/m is "
        "{:.1f} times the K_P M^_x = {:.0f} N/m of IDC at home (the PD+G row's gain), so the "
        "same {:.0f} % gravity error leaves that much less offset. The paper's ADAMS plant, its "
        "leg shapes, its co-simulation interface (sampling, delays) and which of {} and {} is "
        "K are unknown; we do not tune to its numbers.\n",
        num(*pb, "e_max_mm"), num(*p_pb, "e_max_mm"),
        ratio >= 10.0  ? "an order of magnitude or more below"
        : ratio > 1.0  ? "below"
        : ratio == 1.0 ? "equal"
                       : "above",
        ratio, *param(pb, "K"), *param(pb, "Lambda"), *param(pb, "K") * *param(pb, "Lambda"),
        *param(pb, "K") * *param(pb, "Lambda") / *param(pd, "kp"), *param(pd, "kp"),
        100.0 * std::abs(1.0 - f), *param(pb, "K"), *param(pb, "Lambda"));
  }
  // Which direction of the error is closer to the paper, from the distance line.
  std::string closer;
  if (dist.size() > 1) {
    const auto best = std::min_element(dist.begin(), dist.end(), [](const auto& a, const auto& b) {
      return a.second.first / a.second.second < b.second.first / b.second.second;
    });
    closer = fmt::format(" (by the distance line, masses x {} is the closer)", best->first);
  }
  md << fmt::format(
      "- **Direction of the error.** The paper does not say whether its nominal masses are low "
      "or high; the factors {} are reported above{}.\n",
      factors_text(dist), closer);
  md << "- **Plant.** Our prototype's legs are uniform rods; the paper's ADAMS legs are not "
        "described. A different leg mass distribution changes the true gravity and inertia "
        "terms the controllers must overcome.\n\n";
}

}  // namespace

}  // namespace pkmlab::report
