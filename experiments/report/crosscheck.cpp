// REPORT.md: the Simbody cross-check (<machine>/crosscheck/: the model as its crosscheck.json
// describes it) and Table 2 on both plants (<machine>/table2/ beside <machine>/table2_simbody/),
// issue 6.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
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

// "[a, b, c]" (6 decimals), every joint's value (three for the 3-DOF machines, six for the
// hexapod).
std::string joint_values(const nlohmann::json& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i)
    out += fmt::format("{}{:.6f}", i == 0 ? "" : ", ", v.at(i).get<double>());
  return out + "]";
}

void crosscheck_section(std::ostream& md, const MachineResults& m,
                        const std::optional<nlohmann::json>& paper) {
  const fs::path& results = m.root;
  const std::string& link = m.link;
  const auto cc = read_json(results / "crosscheck" / "crosscheck.json");
  if (!cc) return;
  const auto run = read_json(results / "crosscheck" / "run.json");
  const Effort e = joint_effort(m);
  const std::string traj = trajectory_label(m);
  const auto& id = cc->at("inverse_dynamics");
  const auto& st = cc->at("static_home");
  const auto& fw = cc->at("forward_dynamics");
  const auto& en = cc->at("energy");
  md << "### Cross-check: our prototype against a Simbody multibody model\n\n";
  if (run)
    md << fmt::format("Produced by `{}` (recorded in `{}crosscheck/run.json`).\n\n",
                      run->at("command").get<std::string>(), link);
  md << fmt::format(
      "{}Our rigid-body prototype is our own code, so it is checked here against Simbody 3.7, an "
      "engine nobody here wrote, modelled the way a multibody user would{} Inverse dynamics on "
      "Simbody prescribes the actuated joints' accelerations and reads the prescribed-motion "
      "{}s (their sign, opposite to the applied {}, is checked on one body in `tests/simbody`); "
      "as a second route it solves Simbody's forward dynamics for the joint {}s.\n\n",
      paper ? "The paper validates its model on ADAMS. " : "",
      cc->contains("simbody_model") ? ": " + cc->at("simbody_model").get<std::string>() : ".",
      e.word, e.word, e.word);
  md << "| check | result |\n|---|---|\n";
  if (cc->contains("assembly")) {
    const auto& a = cc->at("assembly");
    md << fmt::format(
        "| assembly at home (actuated joints locked at home, started {:.1f} mm off) | constraint "
        "error {:.1e} m, platform {:.1e} m from home |\n",
        1e3 * num(a, "start_offset_m"), num(a, "constraint_error_m"), num(a, "platform_error_m"));
  }
  md << fmt::format(
      "| {}s along {}, max relative difference ({} samples) | {:.1e} (prescribed motion), "
      "{:.1e} (solved for {}); max {:.1e} {} |\n",
      e.word, traj, id.at("samples").get<long>(), num(id, "max_rel_diff_prescribed"),
      num(id, "max_rel_diff_solved"), e.symbol, num(id, "max_abs_diff_N"), e.unit);
  md << fmt::format("| static {}s at home, rigid / Simbody ({}) | {} / {} |\n", e.word, e.unit,
                    joint_values(st.at("rigid_N")), joint_values(st.at("simbody_N")));
  md << fmt::format(
      "| open loop, {} s, same {}s, both on CVODE ({} rtol {:g}): max position / velocity "
      "difference | {:.1e} m / {:.1e} m/s |\n",
      num(fw, "duration_s"), e.word, fw.at("cvode").at("method").get<std::string>(),
      fw.at("cvode").at("rtol").get<double>(), num(fw, "same_integrator_max_position_diff_m"),
      num(fw, "same_integrator_max_velocity_diff_m_s"));
  md << fmt::format(
      "| open loop, Simbody on its own Runge-Kutta-Merson (accuracy {:g}) against ours on "
      "CVODE | {:.1e} m / {:.1e} m/s (Simbody's constraint error at most {:.1e} m) |\n",
      fw.at("simbody_integrator").at("accuracy").get<double>(),
      num(fw, "own_integrator_max_position_diff_m"),
      num(fw, "own_integrator_max_velocity_diff_m_s"), num(fw, "simbody_max_constraint_error_m"));
  if (fw.contains("own_integrator_max_rotation_diff_rad"))  // a platform with orientation
    md << fmt::format(
        "| open loop, the platform's rotation: max angle / angular velocity difference, same "
        "integrator; Simbody's own | {:.1e} rad / {:.1e} rad/s; {:.1e} rad / {:.1e} rad/s |\n",
        num(fw, "same_integrator_max_rotation_diff_rad"),
        num(fw, "same_integrator_max_angular_velocity_diff_rad_s"),
        num(fw, "own_integrator_max_rotation_diff_rad"),
        num(fw, "own_integrator_max_angular_velocity_diff_rad_s"));
  md << fmt::format(
      "| free motion ({} = 0), {} s on Simbody's integrator: energy drift / largest kinetic "
      "energy | {:.1e} of {:.2f} J; Simbody's T + V minus ours at the same states: {:.1e} J "
      "|\n\n",
      e.symbol, num(en, "duration_s"), num(en, "relative_drift"), num(en, "max_kinetic_J"),
      num(en, "max_diff_simbody_vs_rigid_J"));
  figure_links(md, results / "crosscheck", {"forces_difference", "forward_difference"},
               link + "crosscheck/");
  // The sentences follow the numbers: round-off is a relative force difference below
  // kRoundOff; the integrator's own error is the open loop's drift from the trajectory.
  const double rel_f = num(id, "max_rel_diff_prescribed");
  const double same = num(fw, "same_integrator_max_position_diff_m");
  double drift = 0.0;
  bool has_drift = false;
  for (const auto& [k, v] : fw.items())
    if (k.rfind("max_drift_from_", 0) == 0 && v.is_number())
      drift = v.get<double>(), has_drift = true;
  md << fmt::format(
      "\nThe two prototypes {}: their {}s differ by {:.0e} of the {}. Through one integrator "
      "their motions differ by {:.0e} m{}; on two integrators by {:.0e} m.",
      rel_f < kRoundOff ? "are the same mechanism to round-off"
                        : fmt::format("differ by more than round-off ({:.0e})", kRoundOff),
      e.word, rel_f, e.word, same,
      has_drift ? fmt::format(", {} that integrator's own error (tiny differences in the "
                              "right-hand side change CVODE's step sequence)",
                              same < drift ? "below" : "not below")
                : std::string(),
      num(fw, "own_integrator_max_position_diff_m"));
  if (has_drift)
    md << fmt::format(
        " For scale, our own run departs from {} by {:.0e} m under {}s that should keep it "
        "there exactly: the integration error of an open loop that nothing corrects.",
        traj, drift, e.word);
  md << " This checks the equations of motion of our prototype, not its choice of distal links";
  if (paper)
    md << ": the paper's ADAMS legs are not described, and both prototypes share uniform rods";
  md << ".\n\n";
}

void table2_both_plants(std::ostream& md, const fs::path& results, const std::string& link,
                        bool beside_paper) {
  const auto rigid = read_json(results / "table2" / "table2.json");
  const auto simbody = read_json(results / "table2_simbody" / "table2.json");
  if (!rigid || !simbody) return;
  const auto run = heading_and_run(md, "### Table 2 on both plants: our prototype and Simbody",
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
  double worst = 0, worst_errors = 0;  // over every metric; over the four error metrics
  int compared = 0;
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
      worst_errors = std::max(worst_errors, row_worst);
      ++compared;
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
      "The {} runs on both plants agree to a largest relative difference of {:.1e} over the four "
      "error metrics. The largest relative difference between the two plants over every row and "
      "metric is "
      "{:.1e} ({}): {}, {} the {:g} % the tests require.{} Speed: `build/release/solvers/"
      "simbody/pkmlab_bench_plants` times one Table-2 IDC run on each plant and prints the "
      "ratio.\n\n",
      compared, worst_errors, worst, worst_where.empty() ? "-" : worst_where, tol,
      worst < 0.1 * kTestTolerance ? "far inside"
      : inside                     ? "inside"
                                   : "outside",
      100.0 * kTestTolerance,
      !inside        ? ""
      : beside_paper ? " Within that tolerance the controllers see the same machine on both; the "
                       "differences from the paper's Table 2 are therefore not an artefact of our "
                       "prototype's equations."
                     : " Within that tolerance the controllers see the same machine on both.");
}

}  // namespace

void simbody_crosscheck(std::ostream& md, const MachineResults& m) {
  const std::optional<nlohmann::json> paper = paper_reference(m);
  crosscheck_section(md, m, paper);
  table2_both_plants(md, m.root, m.link, paper.has_value());
}

}  // namespace pkmlab::report
