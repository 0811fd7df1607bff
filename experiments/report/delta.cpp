// REPORT.md: the Delta robot (docs/MODEL.md section 6), every number read from its folder delta/:
// inverse dynamics along D1, the model validation and w*, Table 2 on the rigid-body and the
// Simbody plants, the Simbody cross-check, the gains tuned by NLopt and the Monte-Carlo study.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/io/csv_read.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

// A torque that changes sign with less than this share of its range on one side crosses zero
// "barely".
constexpr double kBarely = 0.1;
// The factor of the Delta's figures and of the gains' rule shown (delta_table2.toml's first).
constexpr double kDeltaDiscussedFactor = 0.8;

std::string vec3(const nlohmann::json& v, const char* f) {
  return fmt::format(fmt::runtime(std::string("[{:") + f + "}, {:" + f + "}, {:" + f + "}]"),
                     v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>());
}

void delta_inverse_dynamics(std::ostream& md, const fs::path& d) {
  const auto run = section_json(md, d / "model_validation" / "forces.csv.run.json",
                                "### Inverse dynamics along D1");
  if (!run) return;
  const auto& r = *run;
  md << fmt::format(
      "`{}` wrote `delta/model_validation/forces.csv` (joint torques in N m, {} Hz, "
      "t in [0, 2] s).\n\n",
      r.at("command").get<std::string>(), num(r, "rate_hz"));
  md << "| quantity | value |\n|---|---|\n";
  if (fs::exists(d / "kinematics" / "trajectory.csv")) {
    CsvReadOptions o;
    o.require_columns = {"t", "q1", "q2", "q3"};
    const CsvTable k = read_csv((d / "kinematics" / "trajectory.csv").string(), o);
    if (k.rows() > 0 && *k.at(0, "t") == 0.0)
      md << fmt::format(
          "| q at p = (0, 0, -1), the start of D1 (rad; deg) | {:.6f}, {:.6f}, "
          "{:.6f}; {:.4f} deg |\n",
          *k.at(0, "q1"), *k.at(0, "q2"), *k.at(0, "q3"),
          *k.at(0, "q1") * 180.0 / std::numbers::pi);
  }
  md << fmt::format("| static torque at p = (0, 0, -1), prototype (N m) | {:.4f} |\n",
                    num(r, "static_force_home_prototype_N"));
  md << fmt::format("| static torque at p = (0, 0, -1), model at w = {} (N m) | {:.4f} |\n",
                    num(r, "mass_factor_w"), num(r, "static_force_home_model_N"));
  for (int i = 0; i < 3; ++i)
    md << fmt::format("| prototype tau{} range along D1 (N m) | [{:.3f}, {:.3f}] |\n", i + 1,
                      r.at("prototype_force_min_N").at(i).get<double>(),
                      r.at("prototype_force_max_N").at(i).get<double>());
  // Which torques change sign along D1, and by how much (the smaller sign's share of the
  // range; "barely" below kBarely).
  std::string crossing, shares;
  int crossing_arms = 0;
  for (int i = 0; i < 3; ++i) {
    const double lo = r.at("prototype_force_min_N").at(i).get<double>();
    const double hi = r.at("prototype_force_max_N").at(i).get<double>();
    if (!(lo < 0.0 && hi > 0.0)) continue;
    const double share = std::min(-lo, hi) / (hi - lo);
    crossing += fmt::format("{}arm {} {}", crossing.empty() ? "" : ", ", i + 1,
                            share < kBarely ? "barely" : "widely");
    shares += fmt::format("{}{:.0f} %", shares.empty() ? "" : ", ", 100.0 * share);
    ++crossing_arms;
  }
  if (crossing_arms > 0) {
    crossing += "; the smaller sign's share of the range: ";
    crossing += shares;
  }
  if (crossing_arms > 0)
    md << fmt::format(
        "\nThe torques cross zero along D1 ({}), so the deviation in percent of the "
        "instantaneous torque that the 3-PRC's validation uses is meaningless there; the Delta's "
        "validation divides by each leg's peak |tau| instead.\n\n",
        crossing);
  else
    md << "\nNo torque crosses zero along D1; the Delta's validation divides by each leg's peak "
          "|tau| all the same.\n\n";
}

void delta_validation(std::ostream& md, const fs::path& d) {
  const auto w = read_json(d / "optimisation" / "w.json");
  if (!w) return;
  const auto per_leg = read_json(d / "optimisation" / "w_per_leg.json");
  const auto& j = *w;
  md << "### Model validation and w* (Figs. 4-6 for the Delta)\n\n";
  md << fmt::format(
      "`{}`. Deviation: {}, {} samples at {} Hz.\n\n", j.at("run").at("command").get<std::string>(),
      j.at("deviation").get<std::string>(), j.at("samples").get<int>(), num(j, "rate_hz"));
  md << "| w | how | largest |deviation| (%) | RMS deviation (%) | deviation range (%) |\n"
        "|---|---|---|---|---|\n";
  auto row = [&](const nlohmann::json& c, const std::string& how) {
    md << fmt::format("| {:.4f} | {} | {:.4f} | {:.4f} | [{:.4f}, {:.4f}] |\n", num(c, "w"), how,
                      num(c, "deviation_max_abs_percent"), num(c, "deviation_rms_percent"),
                      num(c, "deviation_min_percent"), num(c, "deviation_max_percent"));
  };
  const auto& cr = j.at("criteria");
  for (const char* k : {"minimax", "rms"})
    if (cr.contains(k))
      row(cr.at(k), fmt::format("w* for the {} criterion (NLopt {}, {} evaluations)", k,
                                cr.at(k).at("algorithm").get<std::string>(),
                                cr.at(k).at("evaluations").get<int>()));
  row(j.at("fig4_w"), "even split (exact in statics for bars with c = 0.5)");
  row(j.at("paper_w"), "Codourey's lumping (one third of the forearm at the platform)");
  md << "\n";
  if (per_leg)
    for (const char* k : {"minimax", "rms"})
      if (per_leg->at("criteria").contains(k)) {
        const auto& c = per_leg->at("criteria").at(k);
        md << fmt::format(
            "One w per leg ({}): w = [{:.4f}, {:.4f}, {:.4f}], objective {:.4f} % against "
            "{:.4f} % for the common w.\n",
            k, num(c.at("x"), "w1"), num(c.at("x"), "w2"), num(c.at("x"), "w3"),
            num(c, "objective"), num(c, "common_w_objective"));
      }
  // Why w* is what it is, from the prototype's numbers: two point masses w m at C_i and
  // (1 - w) m at B_i carry the centroidal inertia w (1 - w) m l2^2 about the bar's centre of
  // mass at c = w; the statics of a bar with c = 0.5 want w = 0.5, its inertia w (1 - w) =
  // I / (m l2^2).
  const auto& p = j.at("prototype");
  const double c = num(p, "forearm_com_fraction");
  const double i_bar = num(p, "bar_inertia_kg_m2");
  const double ml2 = num(p, "bar_inertia_of_two_point_masses_at_c_kg_m2") / (c * (1.0 - c));
  const double ratio = i_bar / ml2;
  const double w_inertia = 0.5 * (1.0 - std::sqrt(1.0 - 4 * ratio));
  // Where w* lies against the two: the trade between inertia and gravity along D1.
  std::string between;
  for (const char* k : {"minimax", "rms"}) {
    if (!cr.contains(k)) continue;
    const double ws = num(cr.at(k), "w");
    if (!between.empty()) between += "; ";
    between += fmt::format("w* ({}) = {:.4f} lies {}", k, ws,
                           (ws - w_inertia) * (ws - c) < 0.0 ? "between the two" : "outside them");
  }
  if (!between.empty()) between += ".";
  md << fmt::format(
      "\n**Why w* is what it is.** A lumping puts w m at C_i and (1 - w) m at B_i: these two point "
      "masses have the bar's centre of mass at c = w and its centroidal inertia w (1 - w) m "
      "l2^2. The prototype's bars have c = {} (statics wants w = {}) but a centroidal inertia "
      "of {} kg m^2, {:.3f} of m l2^2 = {:.4f} kg m^2, where the even split would carry "
      "{:.4f} kg m^2: the inertia wants w (1 - w) = {:.4f}, w = {:.3f}. {}",
      c, c, i_bar, ratio, ml2, c * (1.0 - c) * ml2, ratio, w_inertia, between);
  if (j.contains("forearm_com_fraction_for_target")) {
    const auto& t = j.at("forearm_com_fraction_for_target");
    const double ct = num(t.at("minimax"), "c");
    md << fmt::format(
        " Codourey's w = {:.4g} would be the best split (minimax) for bars whose centre of mass "
        "sits at c = {:.3f} of their length from the elbow (RMS: {:.3f}), their inertia kept: "
        "a forearm {} at its platform end than the prototype's (c = {}).",
        num(t, "target_w"), ct, num(t.at("rms"), "c"), ct > c ? "heavier" : "lighter", c);
  }
  md << "\n\n";
  figure_links(md, d / "figures", {"fig4", "fig5", "fig6", "convergence_w"}, "delta/figures/",
               "delta ");
  md << "\n";
}

void delta_table2(std::ostream& md, const fs::path& d) {
  const auto runs = read_json(d / "table2" / "table2.json");
  const auto table = read_text(d / "table2" / "table2.md");
  if (!runs || !table) return;
  md << "### Table 2 for the Delta on D1\n\n";
  const auto run = read_json(d / "table2" / "run.json");
  if (run)
    md << fmt::format("`{}` (configuration `{}`).\n\n", run->at("command").get<std::string>(),
                      run->at("config").at("file").get<std::string>());
  // The gains' rule, from the parameters the runs used.
  for (const auto& r : *runs) {
    if (r.at("uncertainty_factor").get<double>() != kDeltaDiscussedFactor) continue;
    const auto& p = r.at("parameters");
    if (r.at("key") == "idc")
      md << fmt::format(
          "Gains by rule: IDC, RIDC and PD+G at omega_n = 2 pi {:.3g} Hz, zeta = {}; ",
          num(p, "omega_n_hz"), num(p, "zeta"));
    if (r.at("key") == "pbrc")
      md << fmt::format(
          "PBRC with Lambda = {} 1/s and K = {} N s/m = Lambda m_eff (m_eff = {:.2f} "
          "kg, the mean diagonal of M_x at home: the position stiffness Lambda K is "
          "IDC's K_P m_eff), d = {} (20 % of the model's parameter vector), eps = {}. ",
          num(p, "Lambda"), num(p, "K"), num(p, "K") / num(p, "Lambda"), num(p, "d"),
          num(p, "eps"));
  }
  // The rule's bandwidth (IDC's omega_n) against the structural mode the gains' limits assume.
  const auto gl = read_json(d / "optimisation" / "gains_idc.json");
  const nlohmann::json* idc_row = find_row(*runs, "idc", kDeltaDiscussedFactor);
  if (gl && idc_row && idc_row->contains("parameters") &&
      gl->at("limits").value("structural_resonance_hz", 0.0) > 0.0) {
    const double res = num(gl->at("limits"), "structural_resonance_hz");
    md << fmt::format(
        "The rule's bandwidth is {:.3g} x an assumed first structural mode of {} Hz (none is "
        "published for this Delta; the mode of `delta/optimisation/`'s limits). ",
        num(idc_row->at("parameters"), "omega_n_hz") / res, res);
  }
  md << "The controllers' model is the simplified one at w = 0.5 with every mass scaled by the "
        "factor; the plant is the rigid-body prototype.\n\n";
  md << *table;
  const auto sb = read_json(d / "table2_simbody" / "table2.json");
  if (sb) {
    double worst = 0;
    int compared = 0;
    for (const auto& a : *runs)
      for (const auto& b : *sb)
        if (a.at("key") == b.at("key") &&
            a.at("uncertainty_factor") == b.at("uncertainty_factor") && a.at("status") == "ok" &&
            b.at("status") == "ok") {
          for (const char* k : {"e_max_mm", "e_tol_mm", "edot_max_mm_s", "edot_tol_mm_s"})
            worst = std::max(worst, std::abs(num(a, k) - num(b, k)) / std::abs(num(a, k)));
          ++compared;
        }
    md << fmt::format(
        "On the Simbody plant (`delta/table2_simbody/`, the same controllers), the {} runs agree "
        "with the rigid-body prototype's to a largest relative difference of {:.1e} over the four "
        "error metrics.\n\n",
        compared, worst);
  }
  figure_links(md, d / "figures", {"delta_idc", "delta_ridc", "delta_pbrc", "delta_pd"},
               "delta/figures/");
  md << fmt::format(
      "\nPosition error, velocity error and joint torques against time (masses x {}).\n\n",
      kDeltaDiscussedFactor);
}

void delta_crosscheck(std::ostream& md, const fs::path& d) {
  const auto cc = read_json(d / "crosscheck" / "crosscheck.json");
  if (!cc) return;
  const auto& id = cc->at("inverse_dynamics");
  const auto& st = cc->at("static_home");
  const auto& fw = cc->at("forward_dynamics");
  const auto& en = cc->at("energy");
  md << "### Simbody cross-check\n\n"
        "Simbody model: the platform on a Translation mobilizer, one Pin per upper arm, the "
        "gearbox a rotor on its own Pin geared to the arm by a coordinate coupler (the reflected "
        "inertia is Simbody's, not ours), each of a forearm pair's two bars on a Ball mobilizer at "
        "the elbow and closed to the platform by a Ball constraint; each bar's free spin about "
        "its own axis carries no torque and stays at zero.\n\n";
  md << "| check | result |\n|---|---|\n";
  md << fmt::format(
      "| torques along D1 ({} samples): max difference | {:.1e} N m (relative: "
      "{:.1e} prescribed, {:.1e} solved) |\n",
      id.at("samples").get<long>(), num(id, "max_abs_diff_N"), num(id, "max_rel_diff_prescribed"),
      num(id, "max_rel_diff_solved"));
  md << fmt::format("| static torques at home, rigid / Simbody (N m) | {} / {} |\n",
                    vec3(st.at("rigid_N"), ".6f"), vec3(st.at("simbody_N"), ".6f"));
  md << fmt::format(
      "| open loop {} s, same torques: max position difference | {:.1e} m (both on "
      "CVODE), {:.1e} m (Simbody's own integrator) |\n",
      num(fw, "duration_s"), num(fw, "same_integrator_max_position_diff_m"),
      num(fw, "own_integrator_max_position_diff_m"));
  md << fmt::format(
      "| energy with zero torque over {} s | drift {:.1e} of the peak kinetic "
      "energy {:.2f} J |\n\n",
      num(en, "duration_s"), num(en, "relative_drift"), num(en, "max_kinetic_J"));
}

}  // namespace

void delta(std::ostream& md, const MachineResults& m) {
  const fs::path& d = m.root;
  std::error_code ec;
  if (!fs::is_directory(d, ec)) return;
  std::ostringstream body;
  delta_inverse_dynamics(body, d);
  delta_validation(body, d);
  delta_table2(body, d);
  delta_crosscheck(body, d);
  const GainsSummary g =
      gains_tables(body, d, "### Gains tuned by NLopt under the Delta's limits", "delta/", "D1");
  if (!g.reference_bandwidths.empty()) {
    // What the optimiser did to PBRC's robust term, from its file.
    std::string pbrc;
    const auto gp = read_json(d / "optimisation" / "gains_pbrc.json");
    if (gp && gp->at("optimum").at("feasible").get<bool>()) {
      const auto& a = gp->at("paper").at("parameters");
      const auto& b = gp->at("optimum").at("parameters");
      if (a.contains("d") && b.contains("d") && a.contains("K") && b.contains("K"))
        pbrc = fmt::format(
            " Under the limit the optimiser takes PBRC's d from {} to {:.3g} and "
            "its K from {} to {:.4g}.",
            num(a, "d"), num(b, "d"), num(a, "K"), num(b, "K"));
    }
    body << fmt::format(
        "**What the limits do.** The feasible optima reach e_max of {}; the rule's gains have "
        "loop bandwidths {}{} (PBRC's K_eff = K I + (d / eps) Y Y^T, with Y of the size of D1's "
        "accelerations).{}\n\n",
        g.optima, g.reference_bandwidths,
        over_limit_text(g,
                        "as on the 3-PRC, PBRC's small error in the Delta's Table 2 is bought "
                        "with"),
        pbrc);
  }
  std::vector<fs::path> studies;
  if (fs::is_directory(d / "montecarlo", ec))
    for (const auto& e : fs::directory_iterator(d / "montecarlo", ec))
      if (e.is_directory() && fs::exists(e.path() / "summary.md")) studies.push_back(e.path());
  std::sort(studies.begin(), studies.end());
  for (const fs::path& s : studies) {
    body << "### Monte Carlo on the Delta\n\n";
    montecarlo_study(body, s, "delta/montecarlo/" + s.filename().string() + "/");
  }
  if (body.tellp() == 0) return;
  md << "## The Delta robot: the paper's methodology on a second machine\n\n"
        "The 3-DOF translational Delta of docs/MODEL.md section 6 (the published variant of the "
        "Autonox RL5-1450 studied by CIIRC), through the same machine interface as the 3-PRC: "
        "the same simulator, controllers, metrics, optimisers and Monte Carlo, on the test path "
        "D1, p(t) = [0.20 sin(2 pi t), 0.10 sin(4 pi t), -1.00 + 0.05 (1 - cos(2 pi t))] m. "
        "Every result is under `results/delta/`.\n\n";
  md << body.str();
}

}  // namespace pkmlab::report
