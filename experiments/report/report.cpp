// REPORT.md from the result files of the runs (nothing typed in): the header, the readings,
// and the sections of report.hpp in the order of the paper.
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
// of its path below the results folder when it names a machine type (delta/table2); nullopt for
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
    out.push_back({t.name, t.label.empty() ? t.name : t.label, t.name + "/", results / t.name});
  return out;
}

std::vector<MachineResults> machines_with(const fs::path& results, const fs::path& file) {
  std::vector<MachineResults> machines = machine_results(results);
  if (std::none_of(machines.begin(), machines.end(),
                   [&](const MachineResults& m) { return fs::exists(m.root / file); }))
    machines.clear();
  return machines;
}

void machine_sections(std::ostream& md, const fs::path& results, const fs::path& file,
                      const std::string& heading, MachineSection section) {
  const std::vector<MachineResults> machines = machines_with(results, file);
  if (machines.empty()) return;
  md << heading;
  for (const MachineResults& m : machines) section(md, m.root, m.link, "### " + m.label);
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

void model_validation(std::ostream& md, const MachineResults& m) {
  const fs::path& dir = m.root;
  const auto run =
      section_json(md, dir / "model_validation" / "forces.csv.run.json",
                   "## Inverse dynamics along Eq. 21 (prototype and simplified model)");
  if (!run) return;
  const auto& r = *run;
  md << fmt::format(
      "`{}` wrote `{l}model_validation/forces.csv`: the actuator forces of the rigid-body "
      "prototype "
      "(legs as uniform rods, centre of mass at mid-length) and of the simplified model at "
      "w = {} (M_l reading: {}), at {} Hz for t in [0, 2] s.\n\n",
      r.at("command").get<std::string>(), r.at("mass_factor_w").get<double>(),
      r.at("ml_reading").get<std::string>(), r.at("rate_hz").get<double>(), fmt::arg("l", m.link));
  md << "| quantity | value |\n|---|---|\n";
  md << fmt::format("| static force at home, prototype (N) | {:.4f} |\n",
                    r.at("static_force_home_prototype_N").get<double>());
  md << fmt::format("| static force at home, simplified model (N) | {:.4f} |\n",
                    r.at("static_force_home_model_N").get<double>());
  const auto& lo = r.at("prototype_force_min_N");
  const auto& hi = r.at("prototype_force_max_N");
  for (int i = 0; i < 3; ++i)
    md << fmt::format("| prototype f{} range (N) | [{:.3f}, {:.3f}] |\n", i + 1,
                      lo.at(i).get<double>(), hi.at(i).get<double>());
  md << fmt::format(
      "| model deviation 100 (f_model - f_prototype) / f_prototype (%) | "
      "[{:.3f}, {:.3f}] |\n\n",
      r.at("deviation_percent_min").get<double>(), r.at("deviation_percent_max").get<double>());
  // The paper's own readings (its Fig. 4 and Section 3.3), then our prototype's, from the
  // validation's result file when it is there.
  md << "The paper reads -25 N at home in its Fig. 4 and finds deviations within 1.25 % at "
        "w = 0.58 against ADAMS";
  const auto w = read_json(dir / "optimisation" / "w.json");
  if (w && w->contains("prototype") && w->contains("criteria")) {
    const double c = w->at("prototype").at("leg_com_fraction").get<double>();
    md << fmt::format(
        "; with legs whose centre of mass is at c = {} of their length, statics splits each "
        "leg's weight between its ends in proportion to where its centre of mass lies, so the "
        "lumped gravity term is exact at w = c = {}, and our prototype's own best w (below) is "
        "w* = {:.4f} for the largest deviation (MODEL.md, section 3).\n\n",
        c, c, w->at("criteria").at("minimax").at("w").get<double>());
  } else {
    md << " (MODEL.md, section 3).\n\n";
  }
}

}  // namespace report

std::string report::assemble(const std::string& results, const std::string& command_line) {
  const fs::path dir(results);
  report_root() = dir;
  std::ostringstream md;
  md << "# pkmlab reproduction report\n\n";
  md << fmt::format(
      "Li & Xu, \"Dynamic modeling and robust control of a 3-PRC translational "
      "parallel kinematic machine\", RCIM 25 (2009) 630-640. pkmlab version `{}`; "
      "generated by `{}`. Every number below is read from the result files of "
      "this run.\n\n",
      pkmlab_version(), command_line);
  md << "## Readings of the paper that are choices (MODEL.md)\n\n"
        "- Gravity along -y; rails d_i0 pointing outward and down (forces come out negative, as "
        "in the paper's figures).\n"
        "- Lumped masses m_p + 3 w m_l and m_s + (1 - w) m_l (Eqs. 6-7; the extraction printed "
        "32 and 12).\n"
        "- M_l = w m_l I (consistent, default) or (m_l / 2) I as printed: option "
        "`model.ml_reading`.\n"
        "- Prototype legs: uniform rods (centre of mass at mid-length, inertia m_l l^2 / 12): "
        "options `prototype.leg_com_fraction`, `prototype.leg_inertia`.\n\n";
  // The sections, in the order of the paper. A new experiment: one function and one line here.
  // A section of one machine reads that machine's folder <results>/<name>/ (MachineResults);
  // the paper's sections are the 3-PRC's, the methodology on a second machine the Delta's. The
  // sections after them loop over every registered machine themselves.
  using Whole = void (*)(std::ostream&, const fs::path&);
  using OfMachine = void (*)(std::ostream&, const MachineResults&);
  struct Section {
    const char* name;
    const char* reads;    // what its function looks for (under the machine's folder)
    const char* machine;  // the machine type whose folder it reads, or nullptr: all
    Whole whole;          // a section of the whole results folder, or
    OfMachine of;         // a section of `machine`'s folder
  };
  static const Section sections[] = {
      {"machines", "<machine>/draw/run.json", nullptr, &report::machines, nullptr},
      {"inverse dynamics", "model_validation/forces.csv.run.json", "prc3", nullptr,
       &report::model_validation},
      {"Table 2", "table2/table2.json, table2/table2.csv", "prc3", nullptr, &report::table2},
      {"model validation and optimisation", "optimisation/w.json, w_control.json, gains_*.json",
       "prc3", nullptr, &report::validation_and_optimisation},
      {"Simbody cross-check", "crosscheck/crosscheck.json, table2_simbody/", "prc3", nullptr,
       &report::simbody_crosscheck},
      {"Monte Carlo", "montecarlo/<study>/summary.json", "prc3", nullptr, &report::montecarlo},
      {"Delta robot", "model_validation, optimisation, table2, crosscheck, montecarlo", "delta",
       nullptr, &report::delta},
      {"adaptive control", "<machine>/adaptive/adaptive.json", nullptr, &report::adaptive, nullptr},
      {"identification", "<machine>/identification/identification.json", nullptr,
       &report::identification, nullptr},
      {"w across the workspace", "<machine>/workspace_w/workspace_w.json", nullptr,
       &report::workspace, nullptr},
      {"realistic machine",
       "<machine>/realistic/ (table2, effects, montecarlo, optimisation, mode_6hz)", nullptr,
       &report::realistic, nullptr},
      {"benchmarks", "bench/bench.json", nullptr, &report::bench, nullptr},
      {"reproduction times", "timings.json", nullptr, &report::timings, nullptr},
  };
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error("report --results " + results +
                ": not a directory (run the studies first, e.g. "
                "experiments/reproduce.sh)");
  const std::vector<MachineResults> machines = machine_results(dir);
  int written = 0;
  std::string skipped;
  for (const Section& s : sections) {
    const auto before = md.tellp();
    std::string reads = s.reads;
    if (s.whole) {
      s.whole(md, dir);
    } else {
      const auto m = std::find_if(machines.begin(), machines.end(),
                                  [&](const MachineResults& r) { return r.type == s.machine; });
      if (m == machines.end()) continue;  // a machine this build does not register
      s.of(md, *m);
      reads = m->link + "(" + reads + ")";
    }
    if (md.tellp() != before) {
      ++written;
    } else {
      std::fprintf(stderr, "pkmlab: report: section '%s' skipped: no %s under %s\n", s.name,
                   reads.c_str(), results.c_str());
      skipped += std::string(skipped.empty() ? "" : "; ") + reads;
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
