// REPORT.md: Fig. 15 and the w minimising PBRC's e_max (optimisation/w_control.json), and the
// gains tuned by NLopt under the machine's limits (optimisation/gains_*.json).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

// An evaluation's loop bandwidth: null where the controller declares no rule.
std::string bandwidth_text(const nlohmann::json& e, const char* unit) {
  return e.at("bandwidth_hz").is_null() ? "no rule"
                                        : fmt::format("{:.3f}{}", num(e, "bandwidth_hz"), unit);
}

std::string t2_cells(const nlohmann::json& t2) {
  return fmt::format("{} | {:.4f} | {:.4f} | {:.4f} | {:.4f}", ts_text(t2), num(t2, "e_max_mm"),
                     num(t2, "e_tol_mm"), num(t2, "edot_max_mm_s"), num(t2, "edot_tol_mm_s"));
}

std::string params_text(const nlohmann::json& p) {
  std::string s;
  for (auto it = p.begin(); it != p.end(); ++it)
    s += fmt::format(
        "{}{} = {}", s.empty() ? "" : ", ", it.key(),
        it->is_null() ? std::string("default") : fmt::format("{:.4g}", it->get<double>()));
  return s;
}

void w_control(std::ostream& md, const MachineResults& m) {
  const fs::path& results = m.root;
  const std::string& link = m.link;
  const auto w = read_json(results / "optimisation" / "w_control.json");
  if (!w) return;
  const nlohmann::json& j = *w;
  const auto& f = j.at("fig15");
  md << "### Fig. 15 and the controller's w (PBRC)\n\n";
  md << fmt::format(
      "Produced by `{}` (configuration `{}`). PBRC on the {} plant, controller masses x {}, with "
      "its model's w swept over [0, 1] ({} points, `{l}optimisation/w_control/fig15.csv`): e_max "
      "lies in [{:.4f}, {:.4f}] mm and e_tol in [{:.4f}, {:.4f}] mm; e_tol exceeds e_max by at "
      "most {:.4f} mm (the paper: within about 0.1 mm of each other).\n\n",
      j.at("run").at("command").get<std::string>(),
      j.at("run").at("config").at("file").get<std::string>(), j.at("plant").get<std::string>(),
      num(j, "uncertainty_factor"), f.at("points").get<int>(),
      f.at("e_max_mm_range").at(0).get<double>(), f.at("e_max_mm_range").at(1).get<double>(),
      f.at("e_tol_mm_range").at(0).get<double>(), f.at("e_tol_mm_range").at(1).get<double>(),
      num(f, "max_e_tol_minus_e_max_mm"), fmt::arg("l", link));
  const auto& at = j.at("table2_at_w");
  const auto& pw = j.at("paper_w");
  md << "| controller's w | t_s (s) | e_max (mm) | e_tol (mm) | e_dot_max (mm/s) | e_dot_tol "
        "(mm/s) "
        "|\n|---|---|---|---|---|---|\n";
  md << fmt::format("| {:.4f} ({}) | {} |\n", num(pw, "w"),
                    paper_reference(m) ? "the paper's" : "the model's", t2_cells(pw.at("table2")));
  md << fmt::format("| {:.4f} (NLopt: {}, {} evaluations, {}) | {} |\n\n", num(j, "w"),
                    j.at("algorithm").get<std::string>(), j.at("evaluations").get<int>(),
                    j.at("stopping_reason").get<std::string>(), t2_cells(at));
  figure_links(md, results / "figures", {"fig15", "convergence_w_control"}, link + "figures/");
  const nlohmann::json wb = j.contains("bounds") && j.at("bounds").contains("w")
                                ? j.at("bounds").at("w")
                                : nlohmann::json{{"lower", 0.0}, {"upper", 1.0}};
  md << fmt::format(
      "\ne_max is a maximum over time and components, non-smooth in w: DIRECT-L over [{}, {}] "
      "then COBYLA, as for the validation's minimax. Each evaluation is a full closed-loop "
      "run with its forced response.\n\n",
      num(wb, "lower"), num(wb, "upper"));
  // The w of the model (the validation's minimax w*), when its file is there.
  const auto wm = read_json(results / "optimisation" / "w.json");
  const double w_ctrl = num(j, "w"), fac = num(j, "uncertainty_factor");
  std::optional<double> w_model;
  if (wm && wm->contains("criteria")) w_model = num(wm->at("criteria").at("minimax"), "w");
  for (const auto& c : f.at("compare_factors")) {
    const double w_other = num(c, "grid_w_of_smallest_e_max");
    std::string s;
    if (w_model)
      s += fmt::format(
          "The best w for control ({:.4f}) is {} the best w for the model (the "
          "validation's w* = {:.4f}). ",
          w_ctrl, std::abs(w_ctrl - *w_model) < 1e-3 ? "close to" : "not", *w_model);
    s += fmt::format(
        "With every mass scaled by {}, a larger w moves leg mass onto the platform "
        "(m_p + {} w m_l), which {} the weight the controller's model {}: the optimum is w = "
        "{:.4f}. The same sweep with the masses scaled by {} (in `fig15.csv`, not optimised) "
        "has e_max in [{:.4f}, {:.4f}] mm with its smallest value on the grid at w = {}",
        fac, default_machine(m.type)->nq(), fac < 1.0 ? "offsets part of" : "adds to",
        fac < 1.0 ? "misses" : "overestimates", w_ctrl, num(c, "uncertainty_factor"),
        c.at("e_max_mm_range").at(0).get<double>(), c.at("e_max_mm_range").at(1).get<double>(),
        w_other);
    // The two factors' best w on opposite sides of the model's: w compensates the mass error.
    if (w_model && (w_ctrl - *w_model) * (w_other - *w_model) < 0.0)
      s += fmt::format(
          ", on the other side of the model's w* from the optimum at x {}: the "
          "controller's w compensates the parameter error, not the lumping",
          fac);
    md << s << ".\n\n";
  }
}

}  // namespace

std::vector<fs::path> gains_files(const fs::path& results) {
  std::vector<fs::path> files;
  const fs::path dir = results / "optimisation";
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && n.rfind("gains_", 0) == 0 && e.path().extension() == ".json")
      files.push_back(e.path());
  }
  // The paper's order: IDC, RIDC, PBRC, then any other.
  auto rank = [](const fs::path& p) {
    const std::string n = p.stem().string();
    const char* order[] = {"gains_idc", "gains_ridc", "gains_pbrc"};
    for (int k = 0; k < 3; ++k)
      if (n == order[k]) return k;
    return 3;
  };
  std::sort(files.begin(), files.end(), [&](const fs::path& a, const fs::path& b) {
    return std::make_pair(rank(a), a.string()) < std::make_pair(rank(b), b.string());
  });
  return files;
}

GainsSummary gains_tables(std::ostream& md, const fs::path& results, const std::string& heading,
                          const std::string& link, const std::string& trajectory) {
  const std::vector<fs::path> files = gains_files(results);
  if (files.empty()) return {};
  md << heading << "\n\n";
  bool first = true;
  GainsSummary out;
  std::string& optima = out.optima;
  std::string& papers = out.reference_bandwidths;
  for (const fs::path& p : files) {
    const nlohmann::json j = *read_json(p);
    if (j.at("optimum").at("feasible").get<bool>() && j.at("optimum").contains("table2"))
      optima += fmt::format("{}{} {:.3f} mm", optima.empty() ? "" : ", ",
                            j.at("controller").get<std::string>(),
                            num(j.at("optimum").at("table2"), "e_max_mm"));
    papers +=
        fmt::format("{}{} {}", papers.empty() ? "" : ", ", j.at("controller").get<std::string>(),
                    bandwidth_text(j.at("paper"), " Hz"));
    const auto& lim = j.at("limits");
    const auto& od = j.at("objective_definition");
    const std::string name = j.at("controller").get<std::string>();
    auto add = [](std::string& list, const std::string& x) {
      if (!list.empty()) list += ", ";
      list += x;
    };
    if (lim.value("bandwidth_enforced", true) &&
        num(j.at("paper"), "bandwidth_hz") > num(lim, "bandwidth_limit_hz"))
      add(out.over_limit, name);
    const auto& opt = j.at("optimum");
    const auto& ref = j.at("paper");
    if (opt.at("feasible").get<bool>() && opt.contains("table2") && ref.contains("table2") &&
        !opt.at("table2").at("t_s").is_null() && !ref.at("table2").at("t_s").is_null()) {
      const auto rel = [&](const char* k) {
        return std::abs(num(opt.at("table2"), k) / num(ref.at("table2"), k) - 1.0);
      };
      add(rel("t_s") > rel("e_max_mm") ? out.t_s_moved_more : out.e_max_moved_more, name);
    }
    if (first) {
      out.reference_label = j.value("reference_label", std::string("paper's gains"));
      out.uncertainty_factor = num(j, "uncertainty_factor");
      out.bandwidth_enforced = lim.value("bandwidth_enforced", true);
      out.bandwidth_limit_hz = lim.value("bandwidth_limit_hz", 0.0);
      out.structural_resonance_hz = lim.value("structural_resonance_hz", 0.0);
      md << fmt::format(
          "`pkmlab optimise-gains --controller NAME` (configuration `{}`). Objective: {} with "
          "metric {} and ts_weight {}. Constraints: {}; peak actuator force at most {} N; the "
          "closed loop must not fail. {}. Every evaluation is a full closed-loop run of {} on the "
          "{} "
          "plant (controller masses x {}) with its forced response. Algorithms: NLopt's original "
          "DIRECT-L (GN_ORIG_DIRECT_L: deterministic, bounded, and the only DIRECT that takes "
          "inequality constraints, treating infeasible points as undefined) over the box, then "
          "COBYLA (derivative-free, constrained, for the non-smooth e_max) from the best "
          "feasible point, in coordinates normalised to the box (log scale for gains spanning "
          "decades).\n\n",
          j.at("run").at("config").at("file").get<std::string>(),
          od.at("formula").get<std::string>(), od.at("metric").get<std::string>(),
          num(od, "ts_weight"),
          lim.value("bandwidth_enforced", true)
              ? fmt::format("loop bandwidth at most {} x the {} Hz structural resonance = {:.3f} "
                            "Hz",
                            num(lim, "bandwidth_fraction"), num(lim, "structural_resonance_hz"),
                            num(lim, "bandwidth_limit_hz"))
              : std::string("no bandwidth rule (bandwidth_limit = false: the structural mode in "
                            "the plant stands in for it)"),
          num(lim, "force_limit_N"), lim.at("constraints").get<std::string>(), trajectory,
          j.at("plant").get<std::string>(), num(j, "uncertainty_factor"));
      first = false;
    }
    const auto& pa = j.at("paper");
    const auto& op = j.at("optimum");
    const auto& o = j.at("optimisation");
    md << fmt::format("{}# {} (`{}`)\n\n", heading.substr(0, heading.find(' ')),
                      j.at("controller").get<std::string>(),
                      j.at("base_section").get<std::string>());
    md << fmt::format("Bandwidth rule: {}. NLopt: {}, {} evaluations, stopping reason {}.\n\n",
                      lim.at("bandwidth_rule").get<std::string>(),
                      o.at("algorithm").get<std::string>(), o.at("evaluations").get<int>(),
                      o.at("stopping_reason").get<std::string>());
    md << "| gains | parameters | J | feasible | bandwidth (Hz) | peak force (N) | t_s (s) | "
          "e_max (mm) | e_tol (mm) | e_dot_max (mm/s) | e_dot_tol (mm/s) | loop |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto* e : {&pa, &op}) {
      md << fmt::format("| {} | {} | {:.4f} | {} | {} | {:.2f} | {} | {} |\n",
                        e == &pa ? "the " + j.value("reference_label", std::string("paper's gains"))
                                 : std::string("NLopt's optimum"),
                        params_text(e->at("parameters")), num(*e, "objective"),
                        e->at("feasible").get<bool>() ? "yes" : "no", bandwidth_text(*e, ""),
                        num(*e, "peak_force_N"),
                        e->contains("table2") ? t2_cells(e->at("table2")) : "- | - | - | - | -",
                        verdict_cell(*e));
    }
    md << "\n" << fmt::format("Verdict: {}.\n\n", j.at("verdict").get<std::string>());
    const std::string fig = "convergence_" + p.stem().string();
    if (fs::exists(results / "figures" / (fig + ".png")))
      md << fmt::format("![{0}]({1}figures/{0}.png)\n\n", fig, link);
  }
  return out;
}

namespace {

// The sentences of "What the limits do" that follow the numbers of a GainsSummary.
std::string gravity_text(const GainsSummary& g) {
  if (g.uncertainty_factor == 1.0) return "";
  std::string s = fmt::format(
      "Their error includes the offset left by the {} gravity load (controller masses x {}; "
      "see Table 2), held by the loop's stiffness",
      g.uncertainty_factor < 1.0 ? "underestimated" : "overestimated", g.uncertainty_factor);
  if (g.bandwidth_enforced)
    s += fmt::format(
        ", and the bandwidth limit caps that stiffness alike for every controller "
        "(at IDC's m (2 pi {:.3g} Hz)^2 for a critically damped loop)",
        g.bandwidth_limit_hz);
  s += ".";
  return s;
}

std::string trade_text(const GainsSummary& g) {
  std::string s;
  if (!g.t_s_moved_more.empty())
    s += fmt::format(
        " Against the reference gains, the optima of {} change t_s more than e_max "
        "(relative changes)",
        g.t_s_moved_more);
  if (!g.e_max_moved_more.empty())
    s += fmt::format("{} {} e_max more than t_s",
                     s.empty() ? " Against the reference gains, the "
                                 "optima of"
                               : "; those of",
                     g.e_max_moved_more);
  if (!s.empty()) s += ".";
  return s;
}

}  // namespace

std::string over_limit_text(const GainsSummary& g, const std::string& pbrc_claim) {
  if (!g.bandwidth_enforced) return "";
  std::string s = fmt::format(
      "; the limit is {:.3f} Hz ({} x the {} Hz structural resonance)", g.bandwidth_limit_hz,
      g.structural_resonance_hz > 0.0 ? g.bandwidth_limit_hz / g.structural_resonance_hz : 0.0,
      g.structural_resonance_hz);
  if (g.over_limit.empty()) {
    s += ", which none of them exceeds";
    return s;
  }
  s += fmt::format(", which the reference gains of {} exceed", g.over_limit);
  if (g.over_limit.find("pbrc") != std::string::npos) {
    s += ": the robust terms in their boundary layers are high gains, and ";
    s += pbrc_claim;
    s += " a bandwidth the structural mode would not allow on the machine";
  }
  return s;
}

namespace {

void gains(std::ostream& md, const MachineResults& m) {
  const std::string traj = trajectory_label(m);
  const GainsSummary g =
      gains_tables(md, m.root, "### Gains tuned by NLopt under the machine's limits", m.link, traj);
  if (g.reference_bandwidths.empty()) return;
  // What the optimiser did to PBRC's robust term, from its file.
  std::string pbrc;
  const auto gp = read_json(m.root / "optimisation" / "gains_pbrc.json");
  if (gp && gp->at("optimum").at("feasible").get<bool>()) {
    const auto& a = gp->at("paper").at("parameters");
    const auto& b = gp->at("optimum").at("parameters");
    if (a.contains("d") && b.contains("d") && a.contains("K") && b.contains("K") &&
        a.at("d").is_number() && b.at("d").is_number() && a.at("K").is_number() &&
        b.at("K").is_number())
      pbrc = fmt::format(
          " Under the limit the optimiser takes PBRC's d from {} to {:.3g} and its K from {} to "
          "{:.4g}.",
          num(a, "d"), num(b, "d"), num(a, "K"), num(b, "K"));
  }
  md << fmt::format(
      "**What the limits do.** The feasible optima reach e_max of {}. {}{} The {} have loop "
      "bandwidths {}{} (PBRC's K_eff = K I + (d / eps) Y Y^T, with Y of the size of {}'s "
      "accelerations).{}\n\n",
      g.optima, gravity_text(g), trade_text(g), g.reference_label, g.reference_bandwidths,
      over_limit_text(g, "PBRC's small error in Table 2 is bought with"), traj, pbrc);
}

}  // namespace

void validation_and_optimisation(std::ostream& md, const MachineResults& m) {
  model_validation_w(md, m);
  w_control(md, m);
  gains(md, m);
}

}  // namespace pkmlab::report
