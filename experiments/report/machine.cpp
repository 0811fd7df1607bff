// REPORT.md: one machine's section, the same subsections for every registered machine, each
// written by one function from the files under the machine's folder <results>/<name>/.
#include <fmt/core.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

#include "core/machines/registry.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

using Subsection = void (*)(std::ostream&, const MachineResults&);

struct MachineSubsection {
  const char* name;
  const char* reads;  // what its function looks for (under the machine's folder)
  Subsection write;
};

// In the order of the paper. A new study: one function (report.hpp) and one line here.
constexpr MachineSubsection kSubsections[] = {
    {"machines", "draw/run.json", &machine_drawing},
    {"inverse dynamics", "model_validation/forces.csv.run.json", &inverse_dynamics},
    {"Table 2", "table2/table2.json, table2/table2.md", &table2},
    {"model validation and optimisation", "optimisation/w.json, w_control.json, gains_*.json",
     &validation_and_optimisation},
    {"Simbody cross-check", "crosscheck/crosscheck.json, table2_simbody/", &simbody_crosscheck},
    {"Monte Carlo", "montecarlo/<study>/summary.md", &montecarlo},
    {"adaptive control", "adaptive/adaptive.json", &adaptive},
    {"identification", "identification/identification.json", &identification},
    {"w across the workspace", "workspace_w/workspace_w.json", &workspace},
    {"realistic machine", "realistic/ (table2, effects, montecarlo, optimisation, mode_6hz)",
     &realistic},
};

// The section's opening: the machine as the registry names it, where its results are, the
// trajectory its studies follow, and whether its results are set beside a paper's.
void opening(std::ostream& md, const MachineResults& m) {
  md << fmt::format("## {}\n\n", m.label);
  md << fmt::format(
      "{} (registry name `{}`), through the same machine interface, simulator, controllers, "
      "metrics, optimisers and Monte Carlo as every machine; its studies follow its trajectory, "
      "{}. Every result below is under `results/{}`.",
      m.description, m.type, default_machine(m.type)->default_trajectory()->description(), m.link);
  if (const auto paper = paper_reference(m))
    md << fmt::format(" Its results are set beside the paper's ({}, {}).",
                      paper->at("citation").get<std::string>(),
                      paper->at("simulation").get<std::string>());
  md << "\n\n";
}

}  // namespace

bool machine_section(std::ostream& md, const MachineResults& m, const std::string& results,
                     std::string& skipped) {
  std::ostringstream body;
  std::error_code ec;
  const bool present = fs::is_directory(m.root, ec);
  for (const MachineSubsection& s : kSubsections) {
    const auto before = body.tellp();
    if (present) s.write(body, m);
    if (body.tellp() != before) continue;
    const std::string reads = m.link + "(" + s.reads + ")";
    std::fprintf(stderr, "pkmlab: report: section '%s' skipped: no %s under %s\n", s.name,
                 reads.c_str(), results.c_str());
    skipped += std::string(skipped.empty() ? "" : "; ") + reads;
  }
  if (body.tellp() == 0) return false;
  opening(md, m);
  md << body.str();
  return true;
}

}  // namespace pkmlab::report
