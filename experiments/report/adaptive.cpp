// REPORT.md: Slotine-Li adaptive control (docs/MODEL.md section 8.1), from a machine's adaptive/,
// adaptive_exciting/ and table2/ (its rows beside PBRC).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

// theta^ within this relative error of the plant's own theta is "converged".
constexpr double kConverged = 0.02;

// Whether the adaptive row `a` settles later than the PBRC row `p` (an unsettled row: never).
bool longer_transient(const nlohmann::json& a, const nlohmann::json& p) {
  return !a.at("t_s").is_null() && !p.at("t_s").is_null() &&
         a.at("t_s").get<double>() > p.at("t_s").get<double>();
}

std::string rank_text(bool below_after_ts, bool below_whole_run, bool longer) {
  if (below_after_ts == below_whole_run) return "";
  std::string s = " The two measures rank the controllers differently";
  s += longer ? ": the post-settling window leaves out the adaptive law's longer transient." : ".";
  return s;
}

// Table 2's PBRC and adaptive rows side by side, per factor.
void table2_beside(std::ostream& md, const fs::path& t2) {
  const auto runs = read_json(t2 / "table2.json");
  if (!runs) return;
  bool any = false;
  for (const auto& r : *runs) any = any || r.value("key", "") == "adaptive";
  if (!any) return;
  md << "Table 2 (`table2/table2.json`), PBRC and the adaptive controller on the rigid-body "
        "prototype:\n\n";
  md << "| controller | masses x | t_s (s) | e_max (mm), t >= t_s | max abs(e) (mm), whole run | "
        "e_tol (mm) | e_dot_max (mm/s) | e_dot_tol (mm/s) | loop |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const char* key : {"pbrc", "adaptive"})
    for (const auto& r : *runs) {
      if (r.value("key", "") != key) continue;
      if (r.at("status") != "ok") {
        md << fmt::format("| {} | {} | failed | | | | | | {} |\n",
                          r.at("controller").get<std::string>(),
                          r.at("uncertainty_factor").get<double>(), verdict_cell(r));
        continue;
      }
      md << fmt::format(
          "| {} | {} | {} | {:.4f} | {} | {:.4f} | {:.4f} | {:.4f} | {} |\n",
          r.at("controller").get<std::string>(), r.at("uncertainty_factor").get<double>(),
          ts_text(r), r.at("e_max_mm").get<double>(),
          r.contains("e_max_run_mm") ? fmt::format("{:.4f}", r.at("e_max_run_mm").get<double>())
                                     : "-",
          r.at("e_tol_mm").get<double>(), r.at("edot_max_mm_s").get<double>(),
          r.at("edot_tol_mm_s").get<double>(), verdict_cell(r));
    }
  md << "\n";
  // The comparison, from the numbers, with the window each measure is taken over.
  for (const auto& a : *runs) {
    if (a.value("key", "") != "adaptive" || a.at("status") != "ok" || !a.contains("e_max_run_mm"))
      continue;
    const double f = a.at("uncertainty_factor").get<double>();
    const nlohmann::json* p = find_row(*runs, "pbrc", f);
    if (p == nullptr || p->at("status") != "ok" || !p->contains("e_max_run_mm")) continue;
    const auto cmp = [](double x, double y) {
      return x < y ? "below" : x > y ? "above" : "equal to";
    };
    const double ea = a.at("e_max_mm").get<double>(), ep = p->at("e_max_mm").get<double>();
    const double ra = a.at("e_max_run_mm").get<double>(), rp = p->at("e_max_run_mm").get<double>();
    md << fmt::format(
        "Masses x {}: over t >= t_s the adaptive law's e_max is {:.4f} mm, {} PBRC's {:.4f} mm, "
        "but its t_s is {} against PBRC's {}; over the whole run its max abs(e) is {:.4f} mm, {} "
        "PBRC's {:.4f} mm.{}\n\n",
        f, ea, cmp(ea, ep), ep, ts_text(a), ts_text(*p), ra, cmp(ra, rp), rp,
        rank_text(ea < ep, ra < rp, longer_transient(a, *p)));
  }
}

void adaptive_machine(std::ostream& md, const fs::path& root, const std::string& link,
                      const std::string& heading) {
  const auto a = read_json(root / "adaptive" / "adaptive.json");
  if (!a) return;
  const auto run = heading_and_run(md, heading, root / "adaptive");
  if (run)
    md << fmt::format(
        "`{}` (configuration `{}`), along {}.\n\n", run->at("command").get<std::string>(),
        run->at("config").at("file").get<std::string>(), a->at("trajectory").get<std::string>());
  table2_beside(md, root / "table2");
  md << "theta^ at the end of each run against the true lumped values (the true masses at the "
        "model's w) and against what it can converge to on that plant: the lumped model's "
        "least-squares projection on the plant's own noise-free joint forces along the motion "
        "(on the simplified plant the true values; on the prototype the model reduction of "
        "docs/MODEL.md section 8.2); the metrics of the run with its forced response, theta^ "
        "held at theta^(0) during the lead:\n\n";
  md << "| plant | masses x | t_s (s) | e_max (mm), t >= t_s | max abs(e) (mm), whole run | "
        "parameter | true | theta^(0) | theta^(end) | theta^(end) / true | projection | "
        "theta^(end) / projection |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : a->at("runs")) {
    bool first = true;
    for (const auto& th : r.at("theta")) {
      md << fmt::format(
          "| {} | {} | {} | {} | {} | {} | {:.5g} | {:.5g} | {:.5g} | {:.4f} | {} | {} |\n",
          first ? r.at("plant").get<std::string>() : "",
          first ? fmt::format("{}", r.at("uncertainty_factor").get<double>()) : "",
          first && r.at("status") == "ok" ? ts_text(r) : "",
          first && r.at("status") == "ok" ? fmt::format("{:.4f}", r.at("e_max_mm").get<double>())
                                          : "",
          first && r.contains("e_max_run_mm")
              ? fmt::format("{:.4f}", r.at("e_max_run_mm").get<double>())
              : "",
          th.at("name").get<std::string>(), th.at("true").get<double>(),
          th.at("initial").get<double>(), th.at("final").get<double>(),
          th.at("final_over_true").get<double>(),
          th.contains("projection") ? fmt::format("{:.5g}", th.at("projection").get<double>())
                                    : "-",
          th.contains("final_over_projection")
              ? fmt::format("{:.4f}", th.at("final_over_projection").get<double>())
              : "-");
      first = false;
    }
  }
  md << "\n";
  for (const auto& r : a->at("runs")) {
    const std::string stem = fmt::format("{}_{}", r.at("plant").get<std::string>(),
                                         r.at("uncertainty_factor").get<double>());
    for (const char* f : {"adaptive_error_", "adaptive_theta_"})
      if (fs::exists(root / "figures" / (std::string(f) + stem + ".png")))
        md << fmt::format("![{0}{1}]({2}figures/{0}{1}.png)\n", f, stem, link);
  }
  md << "\n";
  // Where theta^ ended, from the numbers: against the lumped model's projection on the plant's
  // own data along the motion (what it can converge to; on the simplified plant its own theta),
  // or, in an older adaptive.json without it, against the lumped theta at the model's w.
  for (const auto& r : a->at("runs")) {
    double worst = 0.0;
    bool projected = true;
    for (const auto& th : r.at("theta")) {
      projected = projected && th.contains("final_over_projection");
      const double ratio = th.contains("final_over_projection")
                               ? th.at("final_over_projection").get<double>()
                               : th.at("final_over_true").get<double>();
      worst = std::max(worst, std::abs(ratio - 1.0));
    }
    const bool simplified = r.at("plant") == "simplified";
    std::string what = "the lumped model's theta at the model's w";
    if (projected)
      what = simplified ? "the plant's own theta (its projection)"
                        : "the lumped model's least-squares projection on the prototype's data";
    md << fmt::format(
        "- {} plant, masses x {}: after {:.3g} s theta^ is within {:.2f} % of {}{}.\n",
        r.at("plant").get<std::string>(), r.at("uncertainty_factor").get<double>(),
        r.value("t_final", 0.0), 100.0 * worst, what,
        worst < kConverged
            ? fmt::format(" (converged: within {:g} %)", 100.0 * kConverged)
            : fmt::format(" (not converged: not within {:g} % in this time; the motion does not "
                          "excite it enough, or theta^ seeks the values that cancel the tracking "
                          "error along this motion)",
                          100.0 * kConverged));
  }
  md << "\n";
}

}  // namespace

void adaptive(std::ostream& md, const MachineResults& m) {
  if (!fs::exists(m.root / "adaptive" / "adaptive.json")) return;
  const std::string traj = trajectory_label(m);
  md << "### Adaptive control (Slotine-Li) on the regressor\n\n";
  // The projection's box, as the machine's configuration states it.
  std::string box = "a box around theta_0";
  if (const auto run = read_json(m.root / "adaptive" / "run.json")) {
    const auto lo = config_number(*run, "controllers.adaptive.box_lower");
    const auto hi = config_number(*run, "controllers.adaptive.box_upper");
    if (lo && hi) box = fmt::format("[{}, {}] x theta_0", *lo, *hi);
  }
  md << fmt::format(
      "f_x = Y theta^ + K r, theta^' = Gamma Y^T r with theta^ as the simulator's controller "
      "states, Gamma = gamma diag(theta_0^2) (`gamma_scaling = \"theta0\"`, along {}) or "
      "gamma K diag(R)^-1 with R_jj the mean squared norm of the regressor's column j along "
      "the motion (`\"regressor\"`, the exciting motion), projection onto {} (docs/MODEL.md "
      "section 8.1).\n\n",
      traj, box);
  // Along the machine's own trajectory, then (where it was run) an exciting motion.
  adaptive_machine(md, m.root, m.link, "#### Along " + traj);
  std::string duration;  // the exciting motion's, from its runs
  const auto ex = read_json(m.root / "adaptive_exciting" / "adaptive" / "adaptive.json");
  if (ex && ex->contains("runs") && !ex->at("runs").empty())
    duration = fmt::format(" for {:.3g} s", ex->at("runs").at(0).value("t_final", 0.0));
  adaptive_machine(md, m.root / "adaptive_exciting", m.link + "adaptive_exciting/",
                   "#### An exciting motion" + duration + ", the gain normalised by the regressor");
}

}  // namespace pkmlab::report
