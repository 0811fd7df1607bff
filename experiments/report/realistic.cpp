// REPORT.md: a machine's realistic machine (docs/MODEL.md section 7.6), when it has one: its
// Table 2 beside the ideal one, the values of its effects, each effect alone (pkmlab
// effects), the Monte-Carlo distributions beside the ideal study's, the gains optimised with the
// structural mode in the plant beside those under the bandwidth rule, and the paper's 6 Hz as a
// drive mode.
#include <fmt/core.h>

#include <filesystem>
#include <map>
#include <vector>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

std::string value_cell(const nlohmann::json& j, const char* key, const char* fmt_spec = "{:.4f}") {
  if (!j.contains(key) || j.at(key).is_null()) return "-";
  return fmt::format(fmt::runtime(fmt_spec), j.at(key).get<double>());
}

std::string t_s(const nlohmann::json& r) {
  if (r.value("status", "") != "ok") return "failed";
  if (!r.contains("t_s") || r.at("t_s").is_null()) return "not settled";
  return fmt::format("{:.3f}", r.at("t_s").get<double>());
}

// The margin computed before each run against the run's verdict, from the rows' values.
void margin_agreement(std::ostream& md, const nlohmann::json& rows, const std::string& what) {
  int with = 0, agree = 0;
  std::string disagree;
  for (const auto& r : rows) {
    if (!r.contains("margin") || !r.at("margin").is_object() || !r.contains("stability")) continue;
    const std::string v = r.at("stability").value("verdict", "");
    if (v != "stable" && v != "limit_cycle") continue;
    ++with;
    const bool predicted_stable = r.at("margin").value("predicted", "") == "stable";
    if (predicted_stable == (v == "stable")) {
      ++agree;
    } else {
      if (!disagree.empty()) disagree += ", ";
      disagree += fmt::format("{} x{} ({}, rho {:.4f})", r.at("controller").get<std::string>(),
                              r.at("uncertainty_factor").get<double>(), v,
                              r.at("margin").value("spectral_radius", 0.0));
    }
  }
  if (with == 0) return;
  std::string tail;
  if (!disagree.empty()) {
    tail = "; not on ";
    tail += disagree;
  }
  md << fmt::format(
      "The margin computed before each run (the spectral radius rho of the loop's one-period "
      "map, linearised about the ideal loop's operating point; docs/MODEL.md section 5.12; bold: "
      "predicted unstable) agrees with the run's verdict on {} of the {} {} rows with a "
      "stable or limit-cycle verdict{}.\n\n",
      agree, with, what, tail);
}

void side_by_side(std::ostream& md, const nlohmann::json& ideal, const nlohmann::json& real,
                  const std::string& what = "realistic") {
  md << fmt::format(
      "| controller | factor | ideal t_s (s) | ideal e_max (mm) | ideal e_tol (mm) | {0} t_s "
      "(s) | {0} e_max (mm) | {0} e_tol (mm) | peak command | saturated (s) | {0} loop | "
      "margin (rho) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      what);
  for (const auto& r : real) {
    const nlohmann::json none = nlohmann::json::object();
    const nlohmann::json* found =
        find_row(ideal, r.at("key").get<std::string>(), r.at("uncertainty_factor").get<double>());
    const nlohmann::json& i = found ? *found : none;
    md << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                      r.at("controller").get<std::string>(),
                      r.at("uncertainty_factor").get<double>(), i.empty() ? "-" : t_s(i),
                      value_cell(i, "e_max_mm"), value_cell(i, "e_tol_mm"), t_s(r),
                      value_cell(r, "e_max_mm"), value_cell(r, "e_tol_mm"),
                      value_cell(r, "peak_force_N", "{:.1f}"),
                      value_cell(r, "saturated_time_s", "{:.3f}"), verdict_cell(r), margin_cell(r));
  }
  md << "\n";
  margin_agreement(md, real, what);
  // The finding, from the verdicts: which rows are oscillations, not tracking errors.
  std::vector<std::string> lc;
  for (const auto& r : real)
    if (unstable(r))
      lc.push_back(fmt::format("{} x{} ({})", r.at("controller").get<std::string>(),
                               r.at("uncertainty_factor").get<double>(), verdict_cell(r)));
  if (lc.empty()) {
    md << fmt::format("Every {} row is a stable loop (docs/MODEL.md section 5.11).\n\n", what);
  } else {
    std::string list;
    for (std::size_t k = 0; k < lc.size(); ++k) {
      list.append(k == 0 ? "" : k + 1 == lc.size() ? " and " : ", ");
      list.append(lc[k]);
    }
    md << fmt::format(
        "{} of the {} {} rows are not stable loops: {}. Their e_max, e_tol and t_s are those "
        "of a loop in a sustained oscillation (docs/MODEL.md section 5.11), not a stable loop's "
        "tracking error.\n\n",
        lc.size(), real.size(), what, list);
  }
}

// The convergence check's verdicts (pkmlab table2 / montecarlo --convergence), from the rows'
// "convergence" objects: how many converged, and each other loop with the spread of its e_max
// (a limit cycle's, a chattering loop's) or of the metric that moved most.
void convergence_note(std::ostream& md, const nlohmann::json& rows, const std::string& what,
                      const std::string& link) {
  int checked = 0, converged = 0;
  double worst_e_um = 0, worst_edot = 0;  // over the converged loops
  std::vector<std::string> others;
  const auto spread = [](const nlohmann::json& m, const char* k, const char* unit) {
    const auto& e = m.at(k);
    if (!e.at("value").is_number() || !e.at("tight").is_number())
      return fmt::format("{} settled at one tolerance only", k);
    const double a = e.at("value").get<double>(), b = e.at("tight").get<double>();
    const std::string name(k);
    return fmt::format("{} {:.4f} to {:.4f} {}", name.substr(0, name.find("_mm")), std::min(a, b),
                       std::max(a, b), unit);
  };
  for (const auto& r : rows) {
    const nlohmann::json& c = r.contains("convergence") ? r.at("convergence") : r;
    if (!c.is_object() || !c.contains("metrics") || !c.contains("status")) continue;
    ++checked;
    const std::string status = c.value("status", "");
    const auto& m = c.at("metrics");
    if (c.value("converged", false)) {
      ++converged;
      for (const char* k : {"e_max_mm", "e_tol_mm"})
        if (m.contains(k)) worst_e_um = std::max(worst_e_um, 1e3 * m.at(k).value("change", 0.0));
      for (const char* k : {"edot_max_mm_s", "edot_tol_mm_s"})
        if (m.contains(k) && m.at(k).at("value").is_number())
          worst_edot = std::max(worst_edot, 100.0 * m.at(k).value("change", 0.0) /
                                                std::max(1e-12, m.at(k).at("value").get<double>()));
      continue;
    }
    const std::string id = r.contains("uncertainty_factor")
                               ? fmt::format("x{}", r.at("uncertainty_factor").get<double>())
                               : fmt::format("trial {}", r.value("trial", 0));
    std::string text;
    if (status == "metrics_moved") {
      // The metric furthest beyond its limit, with its spread.
      const char* worst = nullptr;
      double ratio = -1;
      for (const auto& [k, e] : m.items()) {
        const double change = e.at("change").is_number() ? e.at("change").get<double>() : 1e300;
        if (change / e.value("limit", 1.0) > ratio) {
          ratio = change / e.value("limit", 1.0);
          worst = k.c_str();
        }
      }
      if (worst != nullptr) text = spread(m, worst, m.at(worst).value("unit", "").c_str());
    } else if (m.contains("e_max_mm")) {
      text = spread(m, "e_max_mm", "mm");
    }
    others.push_back(fmt::format("{} {} ({}{}{})", r.value("controller", "?"), id, status,
                                 text.empty() ? "" : ": ", text));
  }
  if (checked == 0) return;
  // At most eight named here; convergence.md lists every loop.
  constexpr std::size_t kNamed = 8;
  const std::size_t named = std::min(others.size(), kNamed);
  std::string list;
  for (std::size_t k = 0; k < named; ++k)
    list += (k == 0 ? "" : k + 1 == named && named == others.size() ? " and " : ", ") + others[k];
  if (others.size() > named) list += fmt::format(" and {} more", others.size() - named);
  md << fmt::format(
      "Convergence in the integrator's tolerance ([convergence.md]({}convergence.md): every "
      "{} loop again at rtol and atol / 10; limits 1 um in e_max and e_tol, 1 % or 0.01 mm/s "
      "in edot, one output sample in t_s): {} of {} converged",
      link, what, converged, checked);
  if (converged > 0)
    md << fmt::format(
        ", the largest change among them {:.3g} um in e_max or e_tol and {:.3g} % in edot",
        worst_e_um, worst_edot);
  md << (others.empty() ? std::string(".")
                        : ". Not converged (`limit_cycle`: an oscillation; `metrics_moved`: a "
                          "stable loop whose figures moved beyond a limit, shown with their "
                          "spread): " +
                              list + ".")
     << "\n\n";
}

void effect_values(std::ostream& md, const nlohmann::json& effects) {
  md << "| effect | value |\n|---|---|\n";
  for (const auto& [group, values] : effects.items()) {
    if (!values.is_object()) continue;
    std::string text;
    const auto add = [&](const std::string& prefix, const nlohmann::json& o) {
      for (const auto& [k, v] : o.items())
        if (!v.is_object()) text += (text.empty() ? "" : ", ") + prefix + k + " = " + v.dump();
    };
    add("", values);
    for (const auto& [k, v] : values.items())
      if (v.is_object()) add(k + ".", v);
    md << fmt::format("| {} | {} |\n", group, text);
  }
  md << fmt::format("\n(SI units; joint quantities in {} and the matching forces.)\n\n",
                    effects.value("joint_unit", "?"));
}

void per_effect(std::ostream& md, const nlohmann::json& e, const std::string& link) {
  const auto& cases = e.at("cases");
  std::vector<std::string> controllers;
  std::map<std::string, std::map<std::string, const nlohmann::json*>> cell;
  for (const auto& r : e.at("runs")) {
    const std::string c = r.at("controller").get<std::string>() + " x" +
                          fmt::format("{}", r.at("uncertainty_factor").get<double>());
    if (cell.find(c) == cell.end()) controllers.push_back(c);
    cell[c][r.at("case").get<std::string>()] = &r;
  }
  md << "e_max (mm), each case alone on the ideal loop (`failed`: the loop left the workspace or "
        "the integrator gave up; a limit cycle's e_max is an oscillating loop's):\n\n"
        "| controller |";
  for (const auto& c : cases) md << " " << c.at("key").get<std::string>() << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < cases.size(); ++k) md << "---|";
  md << "\n";
  for (const std::string& c : controllers) {
    md << "| " << c << " |";
    for (const auto& cs : cases) {
      const auto it = cell[c].find(cs.at("key").get<std::string>());
      if (it == cell[c].end()) {
        md << " - |";
      } else {
        const nlohmann::json& r = *it->second;
        md << " " << (r.value("status", "") == "ok" ? value_cell(r, "e_max_mm") : "failed");
        if (unstable(r)) md << " " << verdict_cell(r);
        md << " |";
      }
    }
    md << "\n";
  }
  md << "\n";
  for (const auto& c : cases) {
    const std::string key = c.at("key").get<std::string>();
    if (key == "ideal") continue;
    md << fmt::format("![{0}]({1}effects/figures/effect_{0}.png)\n", key, link);
  }
  md << "\n";
}

void montecarlo_side_by_side(std::ostream& md, const nlohmann::json& ideal,
                             const nlohmann::json& real) {
  std::map<std::string, const nlohmann::json*> by_key;
  for (const auto& c : ideal.at("controllers")) by_key[c.at("key").get<std::string>()] = &c;
  md << fmt::format(
      "| controller | ideal: stable / trials | ideal e_max p50 (mm) | ideal p95 | realistic: "
      "stable / limit cycles / trials | realistic e_max p50 (mm) | realistic p95 | realistic max "
      "|\n"
      "|---|---|---|---|---|---|---|---|\n");
  for (const auto& c : real.at("controllers")) {
    const auto it = by_key.find(c.at("key").get<std::string>());
    const auto& rm = c.at("metrics").at("e_max_mm");
    std::string ideal_cells = "- | - | -";
    if (it != by_key.end()) {
      const auto& im = it->second->at("metrics").at("e_max_mm");
      ideal_cells = fmt::format(
          "{} / {} | {} | {}", it->second->value("stable", it->second->at("ok").get<int>()),
          it->second->at("trials").get<int>(), value_cell(im, "p50"), value_cell(im, "p95"));
    }
    md << fmt::format("| {} | {} | {} / {} / {} | {} | {} | {} |\n",
                      c.at("label").get<std::string>(), ideal_cells,
                      c.value("stable", c.at("ok").get<int>()), c.value("limit_cycles", 0),
                      c.at("trials").get<int>(), value_cell(rm, "p50"), value_cell(rm, "p95"),
                      value_cell(rm, "max"));
  }
  md << "\n(e_max over the stable trials only: a limit cycle's is an oscillating loop's.)\n\n";
}

// How the optimum moves: each controller's optimum on the ideal machine (under the bandwidth
// rule) beside the realistic machine's (the mode in the plant), both on their own machine.
void gains_moves(std::ostream& md, const fs::path& ideal, const fs::path& real) {
  const std::vector<fs::path> files = gains_files(real);
  if (files.empty()) return;
  const auto params = [](const nlohmann::json& o) {
    std::string t;
    for (const auto& [k, v] : o.at("parameters").items())
      t += fmt::format("{}{} = {:.4g}", t.empty() ? "" : ", ", k, v.get<double>());
    return t;
  };
  const auto e_max = [](const nlohmann::json& o) {
    return o.contains("table2") ? fmt::format("{:.4f}", o.at("table2").at("e_max_mm").get<double>())
                                : std::string("-");
  };
  md << "How the optimum moves (each on its own machine, controller masses x 0.8):\n\n"
        "| controller | ideal machine, bandwidth rule | e_max (mm) | realistic machine, mode in "
        "the "
        "plant | e_max (mm) |\n|---|---|---|---|---|\n";
  for (const fs::path& f : files) {
    const auto r = read_json(f);
    const auto i = read_json(ideal / "optimisation" / f.filename());
    if (!r) continue;
    md << fmt::format("| {} | {} | {} | {} | {} |\n", r->at("controller").get<std::string>(),
                      i ? params(i->at("optimum")) : "-", i ? e_max(i->at("optimum")) : "-",
                      params(r->at("optimum")), e_max(r->at("optimum")));
  }
  md << "\n";
}

// One machine's realistic study (<machine>/realistic/) beside its ideal one (<machine>/table2/,
// <machine>/montecarlo/default/).
void realistic_section(std::ostream& md, const MachineResults& r) {
  const struct {
    fs::path realistic, ideal_table2, ideal_montecarlo;
    std::string link;  // the realistic folder, relative to REPORT.md
  } m{r.root / "realistic", r.root / "table2", r.root / "montecarlo" / "default",
      r.link + "realistic/"};
  const auto real_t2 = read_json(m.realistic / "table2" / "table2.json");
  const auto effects = read_json(m.realistic / "effects" / "effects.json");
  if (!real_t2 && !effects) return;
  // The heading names a structural mode only where the realistic machine has one.
  bool mode = true;
  if (effects)
    for (const auto& c : effects->at("cases"))
      if (c.at("key") == "realistic") mode = c.at("effects").contains("structural_mode");
  md << fmt::format("### The realistic machine: friction, actuators, {}sampled sensing\n\n",
                    mode ? "a structural mode, " : "");
  md << "What the paper left out (docs/MODEL.md section 7), switched on together at values "
        "typical of the hardware (section 7.6), on the plant only: the controllers keep their "
        "models. Each effect is then switched on alone (`pkmlab effects`), on the same axes as "
        "the ideal loop. Every row carries its loop's stability verdict (docs/MODEL.md section "
        "5.11): a limit cycle's e_max, e_tol and t_s are an oscillation's, and Monte Carlo keeps "
        "them out of its statistics. Each study is also checked for convergence in the "
        "integrator's tolerance (`--convergence`, docs/MODEL.md section 7.7): a loop that is "
        "not converged (a limit cycle, or a stable loop that chatters on the quantised velocity) "
        "is named with the spread of its figures, which are then one realisation.\n\n";
  if (real_t2) {
    const auto run = read_json(m.realistic / "table2" / "run.json");
    const auto ideal = read_json(m.ideal_table2 / "table2.json");
    if (run)
      md << fmt::format(
          "`{}`, beside the ideal Table 2 (`{}`). \"peak command\" is the largest "
          "commanded force or torque; the actuators apply at most their limit.\n\n",
          run->at("command").get<std::string>(), (m.ideal_table2 / "table2.json").string());
    side_by_side(md, ideal ? *ideal : nlohmann::json::array(), *real_t2);
    convergence_note(md, *real_t2, "row's", m.link + "table2/");
  }
  if (effects) {
    for (const auto& c : effects->at("cases"))
      if (c.at("key") == "realistic") {
        md << "The realistic machine's effects (docs/MODEL.md section 7.6 gives each value's "
              "source):\n\n";
        effect_values(md, c.at("effects"));
      }
    per_effect(md, *effects, m.link);
  }
  const auto mc_real = read_json(m.realistic / "montecarlo" / "summary.json");
  const auto mc_ideal = read_json(m.ideal_montecarlo / "summary.json");
  if (mc_real) {
    md << fmt::format("Monte Carlo, the ideal study (`{}`) beside the realistic one:\n\n",
                      (m.ideal_montecarlo / "summary.json").string());
    montecarlo_side_by_side(md, mc_ideal ? *mc_ideal : nlohmann::json{{"controllers", {}}},
                            *mc_real);
    montecarlo_study(md, m.realistic / "montecarlo", m.link + "montecarlo/");
    if (const auto conv = read_json(m.realistic / "montecarlo" / "convergence.json"))
      convergence_note(md, *conv, "checked trial's", m.link + "montecarlo/");
  }
  if (fs::exists(m.realistic / "optimisation")) {
    gains_moves(md, r.root, m.realistic);
    gains_tables(md, m.realistic,
                 "#### Gains optimised on the realistic machine (the mode in the plant, no "
                 "bandwidth rule; the ideal machine's, under the rule, are above)",
                 m.link, "the test path");
  }
  const auto mode6 = read_json(m.realistic / "mode_6hz" / "table2.json");
  if (mode6) {
    md << "The paper's 6 Hz resonance as each drive's mode (`mode_6hz.toml`: the ideal loop, "
          "the mode alone, linear scale on the slider, 5 % damping):\n\n";
    side_by_side(md, read_json(m.ideal_table2 / "table2.json").value_or(nlohmann::json::array()),
                 *mode6, "6 Hz mode");
  }
}

}  // namespace

void realistic(std::ostream& md, const MachineResults& m) { realistic_section(md, m); }

}  // namespace pkmlab::report
