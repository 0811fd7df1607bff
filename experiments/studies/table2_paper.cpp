#include "experiments/studies/table2_paper.hpp"

#include <fmt/core.h>

#include <set>
#include <sstream>

#include "experiments/io/files.hpp"
#include "experiments/io/tracking_io.hpp"

namespace pkmlab {

std::optional<PaperTable2Row> paper_row(const std::string& label) {
  for (const auto& r : kPaperTable2)
    if (label == r.label) return r;
  return std::nullopt;
}

nlohmann::json paper_reference_json() {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : kPaperTable2)
    rows.push_back({{"controller", r.label},
                    {"t_s", r.t_s},
                    {"e_max_mm", r.e_max_mm},
                    {"e_tol_mm", r.e_tol_mm},
                    {"edot_max_mm_s", r.edot_max_mm_s},
                    {"edot_tol_mm_s", r.edot_tol_mm_s}});
  return {{"citation",
           "Li & Xu, \"Dynamic modeling and robust control of a 3-PRC translational parallel "
           "kinematic machine\", RCIM 25 (2009) 630-640"},
          {"simulation", "MATLAB/ADAMS co-simulation"},
          {"table2", rows},
          {"fig4_static_force_home_N", -25.0},
          {"validation", {{"w", 0.58}, {"deviation_within_percent", 1.25}}}};
}

namespace {
std::string num(const nlohmann::json& j, const char* key, int digits) {
  if (!j.contains(key) || j.at(key).is_null()) return "-";
  return fmt::format("{:.{}f}", j.at(key).get<double>(), digits);
}
std::string pair(const std::string& ours, std::optional<double> paper, int digits) {
  return paper ? fmt::format("{} ({:.{}f})", ours, *paper, digits) : ours;
}
}  // namespace

std::string table2_markdown(const nlohmann::json& runs, const std::string& plant,
                            bool beside_paper) {
  std::set<double> factors;
  for (const auto& r : runs) factors.insert(r.at("uncertainty_factor").get<double>());
  std::ostringstream md;
  for (double f : factors) {
    if (beside_paper)
      md << fmt::format("**{} plant, controller masses x {}** - ours (paper's in brackets)\n\n",
                        plant, f);
    else
      md << fmt::format("**{} plant, controller masses x {}**\n\n", plant, f);
    md << "| controller | t_s (s) | e_max (mm), t >= t_s | e_tol (mm) | e_dot_max (mm/s) | "
          "e_dot_tol (mm/s) | max abs(e) (mm), whole run | loop |\n"
          "|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : runs) {
      if (r.at("uncertainty_factor").get<double>() != f) continue;
      const std::string label = r.at("controller").get<std::string>();
      const auto p = beside_paper ? paper_row(label) : std::nullopt;
      if (r.at("status") != "ok") {
        md << fmt::format("| {} | failed: {} | | | | | | {} |\n", md_cell(label),
                          r.at("failure").at("kind").get<std::string>(), verdict_cell(r));
        continue;
      }
      const std::string ts = r.at("t_s").is_null() ? "not settled" : num(r, "t_s", 3);
      md << fmt::format(
          "| {} | {} | {} | {} | {} | {} | {} | {} |\n", md_cell(label),
          pair(ts, p ? std::optional(p->t_s) : std::nullopt, 1),
          pair(num(r, "e_max_mm", 3), p ? std::optional(p->e_max_mm) : std::nullopt, 1),
          pair(num(r, "e_tol_mm", 3), p ? std::optional(p->e_tol_mm) : std::nullopt, 1),
          pair(num(r, "edot_max_mm_s", 3), p ? std::optional(p->edot_max_mm_s) : std::nullopt, 1),
          pair(num(r, "edot_tol_mm_s", 3), p ? std::optional(p->edot_tol_mm_s) : std::nullopt, 1),
          r.contains("e_max_run_mm") ? num(r, "e_max_run_mm", 3) : "-", verdict_cell(r));
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace pkmlab
