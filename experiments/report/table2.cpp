// REPORT.md: Table 2 and the tracking figures.
#include <fmt/core.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "experiments/report/report.hpp"
#include "experiments/studies/table2_paper.hpp"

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

double val(const nlohmann::json& r, const char* k) { return r.at(k).get<double>(); }

}  // namespace

void table2(std::ostream& md, const fs::path& results) {
  const auto runs = read_json(results / "table2" / "table2.json");
  const auto table = read_text(results / "table2" / "table2.md");
  if (!runs || !table) return;
  const auto run = read_json(results / "table2" / "run.json");
  md << "## Table 2: tracking Eq. 21 under parameter error\n\n";
  if (run)
    md << fmt::format("Produced by `{}` (configuration `{}`, recorded in `table2/run.json`).\n\n",
                      run->at("command").get<std::string>(),
                      run->at("config").at("file").get<std::string>());
  md << "The plant is the rigid-body prototype with the true parameters; each controller uses the "
        "simplified model at w = 0.58 with every mass scaled by the factor. The controller sees "
        "the joints only and recovers the platform state by Newton-Raphson forward kinematics. "
        "Metrics (MODEL.md section 5): t_s is when the run's error minus the loop's forced "
        "response (the same loop started 10 s earlier) stays below 2 % of the forced response's "
        "peak; e_max and e_tol (range pooled over x, y, z) are taken over t >= t_s, or over the "
        "whole run when the loop has not settled.\n\n";
  md << *table;

  // Which direction of the 20 % error is closer to the paper: mean |log(ours / paper)| over the
  // paper's rows and metrics.
  std::map<double, std::pair<double, int>> dist;
  for (const auto& r : *runs) {
    if (r.at("status") != "ok") continue;
    const auto p = paper_row(r.at("controller").get<std::string>());
    if (!p) continue;
    auto& [sum, n] = dist[r.at("uncertainty_factor").get<double>()];
    const double ours[] = {val(r, "e_max_mm"), val(r, "e_tol_mm"), val(r, "edot_max_mm_s"),
                           val(r, "edot_tol_mm_s")};
    const double paper[] = {p->e_max_mm, p->e_tol_mm, p->edot_max_mm_s, p->edot_tol_mm_s};
    for (int k = 0; k < 4; ++k) {
      sum += std::abs(std::log(ours[k] / paper[k]));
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

  for (const char* fig : {"fig9", "fig11", "fig12", "fig14"})
    if (fs::exists(results / "figures" / (std::string(fig) + ".png")))
      md << fmt::format("![{0}](figures/{0}.png)\n", fig);
  md << "\nFigs. 9, 11, 12 and 14 (masses x 0.8): position error, velocity error and actuator "
        "forces against time, as the paper draws them; PDFs beside the PNGs.\n\n";

  // Discussion, with the numbers of this run.
  const nlohmann::json* idc = find_run(*runs, "IDC", 0.8);
  const nlohmann::json* r1 = find_run(*runs, "RIDC(1)", 0.8);
  const nlohmann::json* r2 = find_run(*runs, "RIDC(2)", 0.8);
  const nlohmann::json* pb = find_run(*runs, "PBRC", 0.8);
  const nlohmann::json* rb = find_run(*runs, "RIDC(bounds)", 0.8);
  const nlohmann::json* pd = find_run(*runs, "PD+G", 0.8);
  auto param = [](const nlohmann::json* r, const char* k) -> std::optional<double> {
    if (!r || !r->contains("parameters") || !r->at("parameters").contains(k)) return std::nullopt;
    return r->at("parameters").at(k).get<double>();
  };
  md << "### Where and why our numbers differ from the paper's\n\n";
  if (idc)
    md << fmt::format(
        "- **IDC** (e_max {:.2f} mm against 4.8 mm; t_s {} against 0.3 s). Its error is mostly the "
        "vertical offset left by the underestimated gravity load: with the masses x 0.8 the "
        "controller compensates 80 % of the weight and the remaining 20 % is held by the "
        "stiffness M^_x K_P. Its settling time follows from omega_n = 2 pi 3 Hz alone "
        "(about 5.8 / omega_n = 0.31 s for a critically damped loop).\n",
        val(*idc, "e_max_mm"),
        idc->at("t_s").is_null() ? "not settled" : fmt::format("{:.3f} s", val(*idc, "t_s")));
  if (r1 && r2)
    md << fmt::format(
        "- **RIDC** with the paper's constants: RIDC(1) e_max {:.2f} mm (paper 4.5), RIDC(2) "
        "{:.2f} mm (paper 3.9), RIDC(2) t_s {} (paper 1.6 s). In the boundary layer the robust "
        "term r = rho mu / eps acts as a large extra gain on mu = B^T Q E, which for P = 10 I "
        "weighs e_dot about ten times more than e: a strong extra damping that leaves a slow "
        "mode, so the larger M_M of RIDC(2) settles slowly.\n",
        val(*r1, "e_max_mm"), val(*r2, "e_max_mm"),
        r2->at("t_s").is_null() ? "not settled within 2 s"
                                : fmt::format("{:.2f} s", val(*r2, "t_s")));
  if (rb && param(rb, "alpha") && param(r1, "alpha"))
    md << fmt::format(
        "- **RIDC(bounds)**, not in the paper: the bounds of Eq. 42 computed along Eq. 21 for our "
        "prototype and this model error are X_M = {:.3f} m/s^2, alpha = {:.3f}, M_M = {:.3f} "
        "1/kg, Phi = {:.2f} N, against the paper's {:.2f}, {:.2f}, {:.2f}, {:.2f}: a far less "
        "conservative design, with e_max {:.2f} mm and t_s {}.\n",
        *param(rb, "X_M"), *param(rb, "alpha"), *param(rb, "M_M"), *param(rb, "Phi"),
        *param(r1, "X_M"), *param(r1, "alpha"), *param(r1, "M_M"), *param(r1, "Phi"),
        val(*rb, "e_max_mm"),
        rb->at("t_s").is_null() ? "not settled" : fmt::format("{:.3f} s", val(*rb, "t_s")));
  if (pb && param(pb, "K") && param(pb, "Lambda") && param(pd, "kp"))
    md << fmt::format(
        "- **PBRC** e_max {:.3f} mm against the paper's 1.4 mm: an order of magnitude below, as "
        "MODEL.md anticipates. With K = {} and Lambda = {} its position stiffness Lambda K = "
        "{:.0f} N/m is {:.1f} times the K_P M^_x = {:.0f} N/m of IDC at home (the PD+G row's "
        "gain), so the same 20 % gravity error leaves that much less offset. The paper's ADAMS "
        "plant, its leg shapes, its co-simulation interface (sampling, delays) and which of 150 "
        "and 200 is K are unknown; we do not tune to its numbers.\n",
        val(*pb, "e_max_mm"), *param(pb, "K"), *param(pb, "Lambda"),
        *param(pb, "K") * *param(pb, "Lambda"),
        *param(pb, "K") * *param(pb, "Lambda") / *param(pd, "kp"), *param(pd, "kp"));
  md << "- **Direction of the error.** The paper does not say whether its nominal masses are 20 % "
        "low or high; both are reported above (the distance line says which is closer).\n"
        "- **Plant.** Our prototype's legs are uniform rods; the paper's ADAMS legs are not "
        "described. A different leg mass distribution changes the true gravity and inertia "
        "terms the controllers must overcome.\n\n";
}

}  // namespace pkmlab::report
