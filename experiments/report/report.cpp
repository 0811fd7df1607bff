// REPORT.md from the result files of the runs (nothing typed in): the header, the readings of the
// paper (when some machine's results are set beside it), one section per registered machine
// (report/machine.cpp), then the sections of no machine (benchmarks, reproduction times).
#include "experiments/report/report.hpp"

#include <fmt/core.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/machines/registry.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace report {

std::optional<std::string> read_text(const fs::path& p) {
  return read_input_file_if_present(p.string(), kMaxResultBytes, "result file");
}

namespace {

// The results folder being reported on (assemble() sets it): provenance below it is checked
// against the machine its folder is for.
fs::path& report_root() {
  static fs::path root;
  return root;
}

// The machine a result folder holds, by the layout (docs/ARCHITECTURE.md): the first component
// of its path below the results folder when it names a machine type (<name>/table2); nullopt for
// the folders of no machine (bench/).
std::optional<std::string> machine_of_folder(const fs::path& p) {
  if (report_root().empty()) return std::nullopt;
  const fs::path rel = fs::absolute(p).lexically_normal().lexically_relative(
      fs::absolute(report_root()).lexically_normal());
  if (rel.empty()) return std::nullopt;
  for (const MachineType& t : machine_types())
    if (*rel.begin() == t.name) return t.name;
  return std::nullopt;
}

// A run.json (or F.run.json) whose configuration names another machine than its folder is for
// is refused: a report section must not describe one machine's data as another's.
void check_machine(const fs::path& p, const nlohmann::json& j) {
  if (!is_manifest_name(p.string())) return;
  const std::optional<std::string> recorded = machine_type_of_run(j);
  const std::optional<std::string> expected = machine_of_folder(p.parent_path());
  if (recorded && expected && *recorded != *expected)
    throw Error(fmt::format(
        "{}: holds results of the {} machine, but this folder is read as the {}'s; the {}'s "
        "results go under <results>/{}/",
        p.string(), *recorded, *expected, *recorded, *recorded));
}

}  // namespace

std::vector<MachineResults> machine_results(const fs::path& results) {
  std::vector<MachineResults> out;
  for (const MachineType& t : machine_types())
    out.push_back({t.name, t.label.empty() ? t.name : t.label, t.name + "/", results / t.name,
                   t.description});
  return out;
}

std::string trajectory_label(const MachineResults& m) {
  return default_machine(m.type)->default_trajectory()->label();
}

Effort joint_effort(const MachineResults& m) {
  // The joints' own unit: N on a slide, N m on a rotor (as `pkmlab plot` reads it).
  const std::string unit = default_machine(m.type)->joints().front().force_unit;
  if (unit == "N m") return {"torque", "tau", unit};
  return {"force", "f", unit};
}

std::optional<nlohmann::json> paper_reference(const MachineResults& m) {
  const auto run = read_json(m.root / "table2" / "run.json");
  if (!run || !run->contains("paper") || !run->at("paper").is_object()) return std::nullopt;
  return run->at("paper");
}

std::optional<nlohmann::json> section_json(std::ostream& md, const fs::path& file,
                                           const std::string& heading) {
  auto j = read_json(file);
  if (j) md << heading << "\n\n";
  return j;
}

std::optional<nlohmann::json> heading_and_run(std::ostream& md, const std::string& heading,
                                              const fs::path& dir) {
  auto run = read_json(dir / "run.json");
  md << heading << "\n\n";
  return run;
}

std::optional<nlohmann::json> study_section(std::ostream& md, const fs::path& root,
                                            const std::string& study, const std::string& heading) {
  auto j = read_json(root / study / (study + ".json"));
  if (!j) return j;
  const auto run = heading_and_run(md, heading, root / study);
  if (run)
    md << fmt::format("`{}` (configuration `{}`).\n\n", run->at("command").get<std::string>(),
                      run->at("config").at("file").get<std::string>());
  return j;
}

void table_header(std::ostream& md, std::initializer_list<const char*> columns) {
  std::string rule = "|";
  for (const char* c : columns) {
    md << "| " << c << ' ';
    rule += "---|";
  }
  md << "|\n" << rule << '\n';
}

void figure_links(std::ostream& md, const fs::path& dir, std::initializer_list<const char*> names,
                  const std::string& link, const std::string& alt) {
  for (const char* name : names)
    if (fs::exists(dir / (std::string(name) + ".png")))
      md << fmt::format("![{0}{1}]({2}{1}.png)\n", alt, name, link);
}

std::optional<nlohmann::json> read_json(const fs::path& p) {
  std::optional<nlohmann::json> j = read_json_input_if_present(p.string());
  if (j) check_machine(p, *j);
  return j;
}

const nlohmann::json* find_row(const nlohmann::json& runs, const std::string& key, double f) {
  for (const auto& r : runs)
    if (r.at("key") == key && r.at("uncertainty_factor").get<double>() == f) return &r;
  return nullptr;
}

std::optional<double> config_number(const nlohmann::json& run, const std::string& dotted_path) {
  if (!run.contains("config") || !run.at("config").contains("text")) return std::nullopt;
  const std::string text = run.at("config").at("text").get<std::string>();
#if TOML_EXCEPTIONS
  try {
    const toml::table t = toml::parse(text);
    return t.at_path(dotted_path).value<double>();
  } catch (const std::exception&) {
    return std::nullopt;
  }
#else
  const toml::parse_result res = toml::parse(text);
  if (!res) return std::nullopt;
  return res.table().at_path(dotted_path).value<double>();
#endif
}

double num(const nlohmann::json& j, const char* key) { return j.at(key).get<double>(); }

std::string ts_text(const nlohmann::json& row) {
  return row.at("t_s").is_null() ? "not settled" : fmt::format("{:.3f}", num(row, "t_s"));
}

const char* compare_word(double a, double b, const char* lower, const char* higher) {
  return a < b ? lower : a > b ? higher : "equal";
}

}  // namespace report

std::string report::assemble(const std::string& results, const std::string& command_line) {
  const fs::path dir(results);
  report_root() = dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error("report --results " + results +
                ": not a directory (run the studies first, e.g. "
                "experiments/reproduce.sh)");
  const std::vector<MachineResults> machines = machine_results(dir);
  // The paper that some machine's results are set beside (its Table 2 records it), if any.
  std::optional<nlohmann::json> paper;
  for (const MachineResults& m : machines)
    if (!paper) paper = paper_reference(m);
  std::ostringstream md;
  md << "# pkmlab reproduction report\n\n";
  if (paper) md << paper->at("citation").get<std::string>() << ". ";
  md << fmt::format(
      "pkmlab version `{}`; generated by `{}`. Every number below is read from the result "
      "files of this run.\n\n",
      pkmlab_version(), command_line);
  if (paper)
    md << "## Readings of the paper that are choices (MODEL.md)\n\n"
          "- Gravity along -y; rails d_i0 pointing outward and down (forces come out negative, "
          "as in the paper's figures).\n"
          "- Lumped masses m_p + 3 w m_l and m_s + (1 - w) m_l (Eqs. 6-7; the extraction "
          "printed 32 and 12).\n"
          "- M_l = w m_l I (consistent, default) or (m_l / 2) I as printed: option "
          "`model.ml_reading`.\n"
          "- Prototype legs: uniform rods (centre of mass at mid-length, inertia m_l l^2 / 12): "
          "options `prototype.leg_com_fraction`, `prototype.leg_inertia`.\n\n";
  // One section per registered machine, in the registry's order, each written by the same
  // functions (report/machine.cpp); then the sections of no machine.
  int written = 0;
  std::string skipped;
  for (const MachineResults& m : machines) written += machine_section(md, m, results, skipped);
  using Whole = void (*)(std::ostream&, const fs::path&);
  struct Section {
    const char* name;
    const char* reads;  // what its function looks for under the results folder
    Whole write;
  };
  static const Section sections[] = {
      {"benchmarks", "bench/bench.json", &report::bench},
      {"reproduction times", "timings.json", &report::timings},
  };
  for (const Section& s : sections) {
    const auto before = md.tellp();
    s.write(md, dir);
    if (md.tellp() != before) {
      ++written;
    } else {
      std::fprintf(stderr, "pkmlab: report: section '%s' skipped: no %s under %s\n", s.name,
                   s.reads, results.c_str());
      skipped += std::string(skipped.empty() ? "" : "; ") + s.reads;
    }
  }
  if (written == 0)
    throw Error("report --results " + results +
                ": none of the result files a report reads is there (" + skipped +
                "); run the studies first, e.g. experiments/reproduce.sh");
  return md.str();
}

void report::check_output(const std::string& results, const std::string& out) {
  // The report is written at the top of the results folder or outside it, never inside a
  // subfolder whose result files it reads (nor over one of them: AtomicFile refuses inputs).
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(fs::absolute(results), ec);
  const fs::path parent = fs::weakly_canonical(fs::absolute(fs::path(out)).parent_path(), ec);
  const auto [r, p] = std::mismatch(root.begin(), root.end(), parent.begin(), parent.end());
  if (r == root.end() && p != parent.end())
    throw Error("report --out " + out + ": inside '" + results +
                "', whose subfolders hold the result files the report reads; write it at the "
                "top of the results folder (e.g. " +
                (fs::path(results) / "REPORT.md").string() + ") or elsewhere");
}

}  // namespace pkmlab
