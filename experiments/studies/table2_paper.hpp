// The paper's Table 2 (the reference our numbers are set beside) and its Markdown rendering.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace pkmlab {

struct PaperTable2Row {
  const char* label;
  double t_s, e_max_mm, e_tol_mm, edot_max_mm_s, edot_tol_mm_s;
};

// Li & Xu 2009, Table 2 (20 % parameter error, MATLAB/ADAMS co-simulation).
inline constexpr PaperTable2Row kPaperTable2[] = {
    {"IDC", 0.3, 4.8, 5.8, 5.6, 10.8},
    {"RIDC(1)", 0.8, 4.5, 5.3, 3.6, 6.8},
    {"RIDC(2)", 1.6, 3.9, 4.7, 3.2, 4.6},
    {"PBRC", 0.1, 1.4, 1.5, 3.7, 7.4},
};

std::optional<PaperTable2Row> paper_row(const std::string& label);

// The paper's published results that a machine's runs are set beside, as data: its citation, its
// simulation, Table 2 (kPaperTable2), its Fig. 4's static force at home and its model
// validation's w and largest deviation. The table2 study records it in table2/run.json
// ("paper") when it sets the rows beside the paper's (the paper's machine); REPORT.md compares
// with the paper exactly where a machine's results carry it, and reads the values from there.
nlohmann::json paper_reference_json();

// One table per uncertainty factor: ours beside the paper's for each row of `runs` (the array of
// outcome_json() objects written by `pkmlab table2`).
// `beside_paper`: the paper's values in brackets (the 3-PRC only; another machine's table stands
// alone).
std::string table2_markdown(const nlohmann::json& runs, const std::string& plant,
                            bool beside_paper = true);

}  // namespace pkmlab
