// REPORT.md: w for control across the workspace (docs/MODEL.md section 8.4), from
// a machine's workspace_w/. Every sentence that states a
// finding is generated from workspace_w.json's values, with the conditions it holds under.
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "experiments/io/guard.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

using nlohmann::json;

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  int n = 0;
  void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v), ++n; }
  std::string text(const char* fmt3 = "{:.3f}") const {
    if (n == 0) return "none";
    const std::string a = fmt::format(fmt::runtime(fmt3), lo),
                      b = fmt::format(fmt::runtime(fmt3), hi);
    if (a == b) return a;
    return fmt::format("{} to {}", a, b);
  }
  bool inside(double v) const { return n > 0 && v >= lo && v <= hi; }
};

std::string centre_mm(const json& c) {
  const auto& p = c.at("centre_m");
  return fmt::format("({:.0f}, {:.0f}, {:.0f})", 1e3 * p[0].get<double>(), 1e3 * p[1].get<double>(),
                     1e3 * p[2].get<double>());
}

// The circles: what they ask of the machine.
void circles_table(std::ostream& md, const json& j) {
  const std::string u = j.at("force_unit").get<std::string>();
  md << fmt::format(
      "| # | centre (mm) | speed (m/s) | peak acceleration (m/s^2) | peak inertial force ({0}) | "
      "peak gravity force ({0}) | inertial / gravity |\n|---|---|---|---|---|---|---|\n",
      u);
  for (const auto& c : j.at("circles"))
    md << fmt::format("| {} | {} | {} | {:.3g} | {:.3g} | {:.3g} | {:.3f} |\n",
                      c.at("index").get<int>(), centre_mm(c), num(c, "speed_m_s"),
                      num(c, "peak_acceleration_m_s2"), num(c, "peak_inertial_force"),
                      num(c, "peak_gravity_force"), num(c, "inertial_over_gravity"));
  md << "\n";
  for (double v : j.at("speeds_m_s").get<std::vector<double>>()) {
    Range acc, ratio;
    for (const auto& c : j.at("circles"))
      if (num(c, "speed_m_s") == v) {
        acc.add(num(c, "peak_acceleration_m_s2"));
        ratio.add(num(c, "inertial_over_gravity"));
      }
    md << fmt::format(
        "At {} m/s (peak acceleration {} m/s^2) the peak inertial joint force is {} times the "
        "peak gravity force (the true prototype along the circle, the largest joint).\n",
        v, acc.text("{:.3g}"), ratio.text("{:.3f}"));
  }
  md << "\n";
}

// Per case: where w* lies, and why.
void case_sentences(std::ostream& md, const json& j) {
  const auto& cases = j.at("cases");
  const auto& members = j.at("members");
  table_header(md, {"case", "w*", "interior", "w minimising the worst e_max (grid)",
                    "worst e_max there (mm)"});
  for (const auto& c : cases) {
    const auto r = c.at("w_star_range");
    md << fmt::format("| {} | {:.3f} to {:.3f} | {} of {} | {} | {:.4f} |\n",
                      c.at("label").get<std::string>(), r[0].get<double>(), r[1].get<double>(),
                      c.at("interior").get<int>(), c.at("trajectories").get<int>(),
                      num(c, "grid_w_minimising_worst"), num(c, "grid_min_worst_e_max_mm"));
  }
  md << "\n";
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    int n_in = 0, n_lo = 0, n_hi = 0, n_min_inside = 0;
    Range stat_min, slope_lo, slope_hi;
    for (const auto& m : members) {
      if (m.at("case").get<std::size_t>() != ci) continue;
      const std::string p = m.at("place").get<std::string>();
      const double sm = num(m, "static_minimiser_w");
      stat_min.add(sm);
      n_min_inside += sm >= 0 && sm <= 1 ? 1 : 0;
      if (p == "interior") ++n_in;
      if (p == "lower_bound") ++n_lo, slope_lo.add(num(m, "slope_low_mm"));
      if (p == "upper_bound") ++n_hi, slope_hi.add(num(m, "slope_high_mm"));
    }
    std::string s = fmt::format(
        "- {}: w* interior on {}, at w = 0 on {}, at w = 1 on {} of {} circles; the static error "
        "(affine in w) is smallest at w = {} ({} of {} inside [0, 1])",
        cases[ci].at("label").get<std::string>(), n_in, n_lo, n_hi, stat_min.n, stat_min.text(),
        n_min_inside, stat_min.n);
    if (n_lo > 0)
      s += fmt::format("; at w = 0 e_max's slope over the first grid step is {} mm per unit w",
                       slope_lo.text("{:+.3g}"));
    if (n_hi > 0)
      s += fmt::format("; at w = 1 its slope over the last grid step is {} mm per unit w",
                       slope_hi.text("{:+.3g}"));
    md << s << ".\n";
  }
  md << "\n";
}

// Per case and circle: w*, and the static and dynamic parts of e_max there.
void members_table(std::ostream& md, const json& j) {
  const auto& cases = j.at("cases");
  const auto& circles = j.at("circles");
  table_header(md, {"case", "circle", "speed (m/s)", "w*", "place", "e_max at w* (mm)",
                    "static (mm)", "dynamic (mm)", "static minimiser w"});
  for (const auto& m : j.at("members")) {
    const auto& c = circles.at(m.at("circle").get<std::size_t>());
    md << fmt::format("| {} | {} {} | {} | {:.3f} | {} | {:.4f} | {:.4f} | {:.4f} | {:.3f} |\n",
                      cases.at(m.at("case").get<std::size_t>()).at("key").get<std::string>(),
                      m.at("circle").get<int>(), centre_mm(c), num(c, "speed_m_s"),
                      num(m, "w_star"), m.at("place").get<std::string>(), num(m, "e_max_mm"),
                      num(m, "static_mm"), num(m, "dynamic_mm"), num(m, "static_minimiser_w"));
  }
  md << "\n";
  // The split, per case and speed.
  for (std::size_t ci = 0; ci < cases.size(); ++ci)
    for (double v : j.at("speeds_m_s").get<std::vector<double>>()) {
      Range st, dy;
      int dyn_larger = 0;
      for (const auto& m : j.at("members")) {
        const auto& c = circles.at(m.at("circle").get<std::size_t>());
        if (m.at("case").get<std::size_t>() != ci || num(c, "speed_m_s") != v) continue;
        st.add(num(m, "static_mm"));
        dy.add(num(m, "dynamic_mm"));
        dyn_larger += num(m, "dynamic_mm") > num(m, "static_mm") ? 1 : 0;
      }
      if (ci == 0 || cases[ci].at("uniform").get<bool>())
        md << fmt::format(
            "- {}, {} m/s: at w* the static part is {} mm and the dynamic part {} mm; the dynamic "
            "part is the larger on {} of {} circles.\n",
            cases[ci].at("label").get<std::string>(), v, st.text("{:.4f}"), dy.text("{:.4f}"),
            dyn_larger, st.n);
    }
  double aff = 0, stat = 0;
  for (const auto& m : j.at("members")) {
    aff = std::max(aff, num(m, "static_affinity_mm"));
    for (const auto& h : m.at("hold_e_max_mm")) stat = std::max(stat, h.get<double>());
  }
  md << fmt::format(
      "\nThe hold's equilibrium error is affine in w to within {:.3g} mm (the hold at w = 1/2 "
      "against the midpoint of w = 0 and 1, every case and centre), against static errors of up "
      "to {:.4f} mm.\n\n",
      aff, stat);
}

void identification(std::ostream& md, const json& j) {
  const json& id = j.at("identification");
  const auto& first = j.at("cases").at(0);
  const auto wr = first.at("w_star_range");
  Range primary;
  primary.add(wr[0].get<double>());
  primary.add(wr[1].get<double>());
  Range stat_min;
  for (const auto& m : j.at("members"))
    if (m.at("case").get<int>() == 0) stat_min.add(num(m, "static_minimiser_w"));
  const auto& pc = j.at("prototype_c");
  const double c = num(pc, "value");
  md << fmt::format(
      "The prototype's own centre-of-mass fraction c = {} (`{}`, the w at which a two-point-mass "
      "leg has the prototype's centre of mass) lies {} the w* of {} ({}); the static error of "
      "that case is smallest at w = {}.\n\n",
      c, pc.at("parameter").get<std::string>(), primary.inside(c) ? "inside" : "outside",
      first.at("label").get<std::string>(), primary.text(), stat_min.text());
  if (!id.at("present").get<bool>()) {
    md << fmt::format(
        "`pkmlab identify`'s result (`{}` under this machine's results) was absent when this "
        "study ran: no comparison with the identified w.\n\n",
        id.at("file").get<std::string>());
    return;
  }
  md << fmt::format("From `pkmlab identify` (`{}`), beside w* of {}:\n\n",
                    id.at("file").get<std::string>(), first.at("label").get<std::string>());
  table_header(md, {"identification case", "quantity", "w", "against w* of the primary case"});
  for (const auto& [key, e] : id.at("cases").items())
    for (const char* q : {"best_fit_w_absolute", "best_fit_w_validation_rms", "base_implied_w"})
      if (e.contains(q)) {
        const double w = e.at(q).get<double>();
        md << fmt::format("| {} | {} | {:.4f} | {} |\n",
                          e.contains("label") ? e.at("label").get<std::string>() : key, q, w,
                          primary.inside(w) ? "inside its range"
                          : w < primary.lo  ? "below its range"
                                            : "above its range");
      }
  md << "\n";
}

void workspace_machine(std::ostream& md, const fs::path& root, const std::string& link,
                       const std::string& heading) {
  const auto w = study_section(md, root, "workspace_w", heading);
  if (!w) return;
  const auto& j = *w;
  std::string labels;
  for (const auto& c : j.at("cases"))
    labels += (labels.empty() ? "" : "; ") + c.at("label").get<std::string>();
  md << fmt::format(
      "{} on the {} plant; {} {}s of radius {} m about the vertical, speeds {} m/s; the "
      "controller's models: {}. e_max on {} values of w per model and circle, w* by NLopt from "
      "its best grid point; the static part of e_max from the same loop holding the circle's "
      "centre, the dynamic part the circle's error less that static error (docs/MODEL.md 8.4); "
      "{} closed-loop runs.\n\n",
      j.at("controller").get<std::string>(), j.at("plant").get<std::string>(),
      j.at("circles").size(), j.at("trajectory").get<std::string>(), j.at("radius_m").get<double>(),
      j.at("speeds_m_s").dump(), labels, j.at("grid_points").get<int>(),
      j.at("closed_loop_runs").get<long>());
  circles_table(md, j);
  case_sentences(md, j);
  members_table(md, j);
  const auto& r = j.at("robust");
  const auto& p = j.at("paper_w");
  md << "Over every model and circle:\n\n";
  table_header(md, {"quantity", "w", "worst e_max (mm)", "mean e_max (mm)"});
  md << fmt::format("| robust w (worst, then mean within {} %) | {:.4f} | {:.4f} | {:.4f} |\n",
                    100 * r.at("tolerance").get<double>(), num(r, "w"), num(r, "worst_e_max_mm"),
                    num(r, "mean_e_max_mm"));
  md << fmt::format("| w minimising the worst e_max | {:.4f} | {:.4f} | |\n",
                    num(r, "w_minimising_worst"), num(r, "min_worst_e_max_mm"));
  md << fmt::format("| the model's configured w | {} | {:.4f} | {:.4f} |\n\n", num(p, "w"),
                    num(p, "worst_e_max_mm"), num(p, "mean_e_max_mm"));
  const double gain = num(p, "worst_e_max_mm") - num(r, "worst_e_max_mm");
  if (gain > 0)
    md << fmt::format(
        "The robust w = {:.3f} lowers the worst e_max over the set by {:.4f} mm against the "
        "model's configured w = {}.\n\n",
        num(r, "w"), gain, num(p, "w"));
  else
    md << fmt::format(
        "The robust w = {:.3f} does not lower the worst e_max over the set below that of the "
        "model's configured w = {}.\n\n",
        num(r, "w"), num(p, "w"));
  identification(md, j);
  figure_links(md, root / "figures", {"fig15_workspace", "w_static_dynamic", "w_star_map"},
               link + "figures/");
  md << "\n";
}

}  // namespace

void workspace(std::ostream& md, const MachineResults& m) {
  workspace_machine(md, m.root, m.link,
                    "### w for control across the workspace (Fig. 15 over trajectories and "
                    "models)");
}

}  // namespace pkmlab::report
