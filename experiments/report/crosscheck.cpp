// REPORT.md: the Simbody cross-check (<machine>/crosscheck/) and Table 2 on both plants
// (<machine>/table2/ beside <machine>/table2_simbody/), issue 6.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include "experiments/io/files.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

// A relative difference below this is round-off (double precision through a few hundred
// operations).
constexpr double kRoundOff = 1e-12;
// 1e-08 as 1e-8.
std::string short_number(double x) {
  std::string s = fmt::format("{:g}", x);
  for (const char* z : {"e-0", "e+0"}) {
    const auto k = s.find(z);
    if (k != std::string::npos) s.erase(k + 2, 1);
  }
  return s;
}

// The largest relative difference between the plants that tests/simbody/test_simbody_table2.cpp
// accepts.
constexpr double kTestTolerance = 0.01;

void crosscheck_section(std::ostream& md, const fs::path& results, const std::string& link) {
  const auto cc = read_json(results / "crosscheck" / "crosscheck.json");
  if (!cc) return;
  const auto run = read_json(results / "crosscheck" / "run.json");
  const auto& a = cc->at("assembly");
  const auto& id = cc->at("inverse_dynamics");
  const auto& st = cc->at("static_home");
  const auto& fw = cc->at("forward_dynamics");
  const auto& en = cc->at("energy");
  md << "## Cross-check: our prototype against a Simbody multibody model\n\n";
  if (run)
    md << fmt::format("Produced by `{}` (recorded in `{}crosscheck/run.json`).\n\n",
                      run->at("command").get<std::string>(), link);
  md << "The paper validates its model on ADAMS; our rigid-body prototype is our own code, so it "
        "is checked here against Simbody 3.7, an engine nobody here wrote, modelled the way a "
        "multibody user would: the platform on a Translation mobilizer, each limb a Slider along "
        "its rail then the leg on a Pin about s_i0, and each C joint closed by a point-on-line "
        "constraint (the leg's lower end stays on the line through B'_i along s_i0); 9 "
        "mobilities less 6 constraint equations leave 3 degrees of freedom. Masses, the legs' "
        "centre of mass and their inertia about s_i0 come from the same configuration as our "
        "prototype (each leg a physical rod of small radius, as Simbody's inertia checks require). "
        "Inverse dynamics on Simbody prescribes the sliders' accelerations and reads the "
        "prescribed-motion forces (their sign, opposite to the applied force, is checked on one "
        "body in `tests/simbody`); as a second route it solves Simbody's forward dynamics for the "
        "slider forces.\n\n";
  md << "| check | result |\n|---|---|\n";
  md << fmt::format(
      "| assembly at home (sliders locked at d = 0, started {:.1f} mm off) | constraint error "
      "{:.1e} m, platform {:.1e} m from home |\n",
      1e3 * num(a, "start_offset_m"), num(a, "constraint_error_m"), num(a, "platform_error_m"));
  md << fmt::format(
      "| forces along Eq. 21, max relative difference ({} samples) | {:.1e} (prescribed motion), "
      "{:.1e} (solved for f); max {:.1e} N |\n",
      id.at("samples").get<long>(), num(id, "max_rel_diff_prescribed"),
      num(id, "max_rel_diff_solved"), num(id, "max_abs_diff_N"));
  md << fmt::format("| static force at home, rigid / Simbody (N) | {:.4f} / {:.4f} |\n",
                    st.at("rigid_N").at(0).get<double>(), st.at("simbody_N").at(0).get<double>());
  md << fmt::format(
      "| open loop, {} s, same forces, both on CVODE ({} rtol {:g}): max position / velocity "
      "difference | {:.1e} m / {:.1e} m/s |\n",
      num(fw, "duration_s"), fw.at("cvode").at("method").get<std::string>(),
      fw.at("cvode").at("rtol").get<double>(), num(fw, "same_integrator_max_position_diff_m"),
      num(fw, "same_integrator_max_velocity_diff_m_s"));
  md << fmt::format(
      "| open loop, Simbody on its own Runge-Kutta-Merson (accuracy {:g}) against ours on "
      "CVODE | {:.1e} m / {:.1e} m/s (Simbody's constraint error at most {:.1e} m) |\n",
      fw.at("simbody_integrator").at("accuracy").get<double>(),
      num(fw, "own_integrator_max_position_diff_m"),
      num(fw, "own_integrator_max_velocity_diff_m_s"), num(fw, "simbody_max_constraint_error_m"));
  md << fmt::format(
      "| free motion (f = 0), {} s on Simbody's integrator: energy drift / largest kinetic "
      "energy | {:.1e}; Simbody's T + V minus ours at the same states: {:.1e} J |\n\n",
      num(en, "duration_s"), num(en, "relative_drift"), num(en, "max_diff_simbody_vs_rigid_J"));
  figure_links(md, results / "crosscheck", {"forces_difference", "forward_difference"},
               link + "crosscheck/");
  // The sentences follow the numbers: round-off is a relative force difference below
  // kRoundOff; the integrator's own error is the open loop's drift from Eq. 21.
  const double rel_f = num(id, "max_rel_diff_prescribed");
  const double same = num(fw, "same_integrator_max_position_diff_m");
  const double drift = num(fw, "max_drift_from_eq21_m");
  md << fmt::format(
      "\nThe two prototypes {}: their forces differ by {:.0e} of the force. Through one "
      "integrator their motions differ by {:.0e} m, {} that integrator's own error (tiny "
      "differences in the right-hand side change CVODE's step sequence); on two integrators by "
      "{:.0e} m. For scale, our own run departs from Eq. 21 by {:.0e} m under forces that "
      "should keep it there exactly: the integration error of an open loop that nothing "
      "corrects. This checks the equations of motion of our prototype, not its choice of leg: "
      "the paper's ADAMS legs are not described, and both prototypes share uniform rods.\n\n",
      rel_f < kRoundOff ? "are the same mechanism to round-off"
                        : fmt::format("differ by more than round-off ({:.0e})", kRoundOff),
      rel_f, same, same < drift ? "below" : "not below",
      num(fw, "own_integrator_max_position_diff_m"), drift);
}

void table2_both_plants(std::ostream& md, const fs::path& results, const std::string& link) {
  const auto rigid = read_json(results / "table2" / "table2.json");
  const auto simbody = read_json(results / "table2_simbody" / "table2.json");
  if (!rigid || !simbody) return;
  const auto run = heading_and_run(md, "## Table 2 on both plants: our prototype and Simbody",
                                   results / "table2_simbody");
  if (run)
    md << fmt::format(
        "The controllers of Table 2 acting on the Simbody prototype (`{}`, recorded in "
        "`{}table2_simbody/run.json`), sensed through the joints as on ours: each cell is ours / "
        "Simbody's. The last column is the largest relative difference over the row's "
        "metrics.\n\n",
        run->at("command").get<std::string>(), link);
  std::set<double> factors;
  for (const auto& r : *rigid) factors.insert(r.at("uncertainty_factor").get<double>());
  double worst = 0;
  std::string worst_where;
  for (const double f : factors) {
    md << fmt::format("**controller masses x {}**\n\n", f);
    md << "| controller | t_s (s) | e_max (mm) | e_tol (mm) | e_dot_max (mm/s) | "
          "e_dot_tol (mm/s) | max rel. diff. |\n|---|---|---|---|---|---|---|\n";
    for (const auto& a : *rigid) {
      if (a.at("uncertainty_factor").get<double>() != f) continue;
      const std::string key = a.at("key").get<std::string>();
      const std::string label = a.at("controller").get<std::string>();
      const nlohmann::json* b = find_row(*simbody, key, f);
      if (!b || a.at("status") != "ok" || b->at("status") != "ok") {
        md << fmt::format("| {} | {} | | | | | |\n", md_cell(label),
                          b ? "failed on one plant" : "not run on Simbody");
        continue;
      }
      double row_worst = 0;
      std::string cells;
      for (const char* k : {"e_max_mm", "e_tol_mm", "edot_max_mm_s", "edot_tol_mm_s"}) {
        const double x = num(a, k), y = num(*b, k);
        row_worst = std::max(row_worst, std::abs(y - x) / std::abs(x));
        cells += fmt::format(" {:.3f} / {:.3f} |", x, y);
      }
      if (!a.at("t_s").is_null() && !b->at("t_s").is_null())
        row_worst = std::max(row_worst, std::abs(num(*b, "t_s") - num(a, "t_s")) / num(a, "t_s"));
      if (row_worst > worst) {
        worst = row_worst;
        worst_where = fmt::format("{} at masses x {}", label, f);
      }
      md << fmt::format("| {} | {} / {} |{} {:.1e} |\n", md_cell(label), ts_text(a), ts_text(*b),
                        cells, row_worst);
    }
    md << "\n";
  }
  std::string tol = "the integrators' tolerance";
  if (run) {
    const auto rtol = config_number(*run, "simulation.rtol");
    if (rtol)
      tol = fmt::format("{:.0f} times the integrators' relative tolerance (rtol {})", worst / *rtol,
                        short_number(*rtol));
  }
  const bool inside = worst < kTestTolerance;
  md << fmt::format(
      "The largest relative difference between the two plants over every row and metric is "
      "{:.1e} ({}): {}, {} the {:g} % the tests require.{} Speed: `build/release/solvers/"
      "simbody/pkmlab_bench_plants` times one Table-2 IDC run on each plant and prints the "
      "ratio.\n\n",
      worst, worst_where.empty() ? "-" : worst_where, tol,
      worst < 0.1 * kTestTolerance ? "far inside"
      : inside                     ? "inside"
                                   : "outside",
      100.0 * kTestTolerance,
      inside ? " Within that tolerance the controllers see the same machine on both; the "
               "differences from the paper's Table 2 are therefore not an artefact of our "
               "prototype's equations."
             : "");
}

}  // namespace

void simbody_crosscheck(std::ostream& md, const MachineResults& m) {
  crosscheck_section(md, m.root, m.link);
  table2_both_plants(md, m.root, m.link);
}

}  // namespace pkmlab::report
