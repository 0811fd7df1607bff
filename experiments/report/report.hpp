// REPORT.md sections: one function per experiment, each reading its own result files under a
// machine's results folder (or the results directory) and writing nothing when they are absent.
// machine_section() lists a machine's, assemble() the whole report.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "experiments/io/tracking_io.hpp"

namespace pkmlab::report {

// The whole REPORT.md from the result files under `results`; `command_line` is recorded. Warns
// on stderr for each section whose files are absent; throws Error when none is there.
std::string assemble(const std::string& results, const std::string& command_line);
// Throws Error when `out` lies inside a subfolder of `results` (whose files the report reads).
void check_output(const std::string& results, const std::string& out);

// Parses a JSON result file; nullopt when absent, pkmlab::Error when malformed.
std::optional<nlohmann::json> read_json(const std::filesystem::path& p);
// Reads a text file whole; nullopt when absent.
std::optional<std::string> read_text(const std::filesystem::path& p);
// The row of a table2.json (an array of runs) with this controller key and uncertainty factor,
// or null.
const nlohmann::json* find_row(const nlohmann::json& runs, const std::string& key, double f);
// A number of the configuration a run.json echoes (run["config"]["text"], TOML), by its dotted
// path ("metrics.settle_fraction"); nullopt when absent, not a number or not parseable (a value
// left at its default is not in the text).
std::optional<double> config_number(const nlohmann::json& run, const std::string& dotted_path);
// A number of a JSON result by key (nlohmann's exception when absent or not a number).
double num(const nlohmann::json& j, const char* key);
// A row's settling time: "not settled" when t_s is null, else seconds to 3 decimals.
std::string ts_text(const nlohmann::json& row);
// "lower" / "higher" / "equal": a against b, for sentences generated from the values.
const char* compare_word(double a, double b, const char* lower = "lower",
                         const char* higher = "higher");

// Each registered machine's results folder, in the registry's order: <results>/<name>/ for
// every machine (docs/ARCHITECTURE.md); `link` is that folder relative to REPORT.md ("<name>/"),
// `label` the machine's display name (its registry label), `description` the registry's line.
// The sections below that take a MachineResults read its `root` and link their files as `link` +
// the file's path under it.
struct MachineResults {
  std::string type, label, link;
  std::filesystem::path root;
  std::string description;
};
std::vector<MachineResults> machine_results(const std::filesystem::path& results);
// What the report says of a machine from its registry entry (its default machine): the label of
// its default trajectory ("the machine's trajectory" in the sentences: Eq. 21, D1), and the
// effort of its actuated joints (force in N on a slide, torque in N m on a rotor).
std::string trajectory_label(const MachineResults& m);
struct Effort {
  std::string word, symbol, unit;  // "force", "f", "N" or "torque", "tau", "N m"
};
Effort joint_effort(const MachineResults& m);
// The published results this machine's runs reproduce, as its Table 2 records them (the "paper"
// object of <root>/table2/run.json: its citation, Table 2, Fig. 4's static force, the model
// validation's w and deviation; experiments/studies/table2_paper.hpp); nullopt when its results
// carry none. Every comparison with the paper in REPORT.md is written from it, and only then.
std::optional<nlohmann::json> paper_reference(const MachineResults& m);
// The JSON result file of a section, or nullopt when absent (nothing written); when present,
// the section's heading is written first ("<heading>\n\n").
std::optional<nlohmann::json> section_json(std::ostream& md, const std::filesystem::path& file,
                                           const std::string& heading);
// The run.json of the result folder `dir` (read first; nullopt when absent), after which the
// heading of its section is written ("<heading>\n\n").
std::optional<nlohmann::json> heading_and_run(std::ostream& md, const std::string& heading,
                                              const std::filesystem::path& dir);
// A machine's section of a study (<root>/<study>/<study>.json): that file's document, or nullopt
// (the section absent, nothing written); when present, the heading is written, then from the
// study's run.json when there "`<command>` (configuration `<file>`).".
std::optional<nlohmann::json> study_section(std::ostream& md, const std::filesystem::path& root,
                                            const std::string& study, const std::string& heading);
// A markdown table's header and rule: "| a | b |\n|---|---|\n".
void table_header(std::ostream& md, std::initializer_list<const char*> columns);
// Links each figure <dir>/<name>.png present, in the order given, as
// "![<alt><name>](<link><name>.png)\n" (`link`: that folder relative to REPORT.md).
void figure_links(std::ostream& md, const std::filesystem::path& dir,
                  std::initializer_list<const char*> names, const std::string& link,
                  const std::string& alt = "");

// One machine's section of REPORT.md (report/machine.cpp): "## <label>", then each subsection
// below that finds its files under the machine's folder, written by the same function for every
// machine; `skipped` gets one warning per subsection absent. Returns whether anything was
// written.
bool machine_section(std::ostream& md, const MachineResults& m, const std::string& results,
                     std::string& skipped);

// The subsections, in the order of the paper; each writes nothing when its files are absent.
// report/machines.cpp: the machine as `pkmlab draw` drew it, beside its parameters.
void machine_drawing(std::ostream& md, const MachineResults& m);
// report/inverse_dynamics.cpp: the prototype's and the model's forces along the trajectory.
void inverse_dynamics(std::ostream& md, const MachineResults& m);
void table2(std::ostream& md, const MachineResults& m);
// report/crosscheck.cpp: crosscheck/ (Simbody against our prototype) and Table 2 on both plants
// (table2/ beside table2_simbody/).
void simbody_crosscheck(std::ostream& md, const MachineResults& m);
// report/montecarlo.cpp: every study under montecarlo/ (summary, robust design, figures).
void montecarlo(std::ostream& md, const MachineResults& m);
// report/validation.cpp, report/optimisation.cpp: the model validation (Figs. 4-6, w by NLopt),
// Fig. 15 and the gains tuned by NLopt (optimisation/, model_validation/deviation/).
void validation_and_optimisation(std::ostream& md, const MachineResults& m);
void model_validation_w(std::ostream& md, const MachineResults& m);
// Issue 14 (report/adaptive.cpp, identification.cpp, workspace.cpp): the adaptive controller,
// the identification and w for control across the workspace.
void adaptive(std::ostream& md, const MachineResults& m);
void identification(std::ostream& md, const MachineResults& m);
void workspace(std::ostream& md, const MachineResults& m);
// Issue 13 (report/realistic.cpp): the realistic machine (<machine>/realistic/).
void realistic(std::ostream& md, const MachineResults& m);

// The tables of optimisation/gains_*.json under `results` (any machine) below `heading` (a
// markdown heading; one controller per subheading one level down), figures linked as
// `link` + "figures/..."; `trajectory` names the path the evaluations track. Returns the
// feasible optima's e_max and the reference gains' bandwidths as text (empty: no file).
struct GainsSummary {
  std::string optima, reference_bandwidths;
  // How the files name the reference gains ("paper's gains", "rule's gains"; the first file's).
  std::string reference_label;
  // From the same files, for the sentences that discuss them (the first file's limits).
  double uncertainty_factor = 1.0, bandwidth_limit_hz = 0.0, structural_resonance_hz = 0.0;
  bool bandwidth_enforced = false;
  // The controllers whose reference gains' bandwidth exceeds the limit ("ridc, pbrc").
  std::string over_limit;
  // The feasible optima whose relative change of t_s against the reference gains exceeds that
  // of e_max, and the others ("idc", ...).
  std::string t_s_moved_more, e_max_moved_more;
};
// The gains_*.json under <machine>/optimisation, in the paper's order (IDC, RIDC, PBRC, others).
std::vector<std::filesystem::path> gains_files(const std::filesystem::path& results);
// "; the limit is L Hz (f x the R Hz structural resonance), which the reference gains of <names>
// exceed[: ... <pbrc_claim>
// a bandwidth the structural mode would not allow on the machine]", from the summary.
std::string over_limit_text(const GainsSummary& g, const std::string& pbrc_claim);
GainsSummary gains_tables(std::ostream& md, const std::filesystem::path& results,
                          const std::string& heading, const std::string& link,
                          const std::string& trajectory);
// One Monte-Carlo study folder (summary.md, run.json, figures, timing.json), figures linked as
// `link` + "<file>.png".
void montecarlo_study(std::ostream& md, const std::filesystem::path& dir, const std::string& link);
// `pkmlab bench --out results/bench` (report/bench.cpp).
void bench(std::ostream& md, const std::filesystem::path& results);
// How long experiments/reproduce.sh took, from results/timings.json (report/timings.cpp).
void timings(std::ostream& md, const std::filesystem::path& results);
}  // namespace pkmlab::report
