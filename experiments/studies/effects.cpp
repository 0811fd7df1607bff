#include "experiments/studies/effects.hpp"

#include <fmt/core.h>

#include <filesystem>
#include <sstream>

#include "experiments/config/simulation.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/tracking_io.hpp"
#include "experiments/plots/plot.hpp"
#include "experiments/studies/table2.hpp"

namespace pkmlab {

// A case of the study: a named namespace, not an anonymous one, because EffectsStudy::Impl holds
// them (a unity build includes this file into another: -Wsubobject-linkage).
namespace effects_study {
struct Case {
  std::string key, label;
  SimulationConfig cfg;
};
}  // namespace effects_study

namespace {

namespace fs = std::filesystem;
using effects_study::Case;

// `base` with the effects `e` and the control mode `mode` (sampled sensing rides on the mode).
SimulationConfig with_effects(const SimulationConfig& base, const EffectsConfig& e,
                              ControlMode mode) {
  SimulationConfig c = base;
  set_effects(c, e);
  c.sim.mode = mode;
  return c;
}

std::vector<Case> cases_of(const SimulationConfig& cfg) {
  std::vector<Case> cases;
  cases.push_back({"ideal", "ideal (the paper's loop)",
                   with_effects(cfg, EffectsConfig{}, ControlMode::Continuous)});
  const bool sampled = cfg.sim.mode == ControlMode::Sampled;
  if (sampled)
    cases.push_back(
        {"sampled",
         fmt::format("sampled-data control at {:g} Hz (zero-order hold)", cfg.sim.control_rate_hz),
         with_effects(cfg, EffectsConfig{}, ControlMode::Sampled)});
  for (EffectGroup g : kEffectGroups) {
    if (!has_effect(cfg.effects, g)) continue;
    const ControlMode mode =
        g == EffectGroup::Sensing ? ControlMode::Sampled : ControlMode::Continuous;
    cases.push_back(
        {effect_key(g), effect_label(g), with_effects(cfg, only_effect(cfg.effects, g), mode)});
  }
  cases.push_back({"realistic", "the realistic machine (every effect)", cfg});
  return cases;
}

// |e| (mm) of a run against time.
Series error_norm(const std::string& label, const SimulationResult& r) {
  Series s;
  s.label = label;
  for (const Sample& x : r.samples) {
    s.x.push_back(x.t);
    s.y.push_back(1e3 * x.e.norm());
  }
  return s;
}

}  // namespace

struct EffectsStudy::Impl {
  std::string config_file;
  RunInfo provenance;  // the configuration (and its chain); the command is set per run
  SimulationConfig cfg;
  std::vector<double> factors;
  std::vector<Case> cases;
  std::vector<Table2Study> studies;
};

EffectsStudy::~EffectsStudy() = default;

EffectsStudy::EffectsStudy(const TomlTable& root, std::string config_file)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config_file = std::move(config_file);
  m.provenance = run_info({}, m.config_file, root);
  m.cfg = read_simulation_config(root);
  if (!m.cfg.effects.any())
    throw Error(
        fmt::format("{}: no [effects.*] section is on: the effects study compares "
                    "each effect with the ideal loop (docs/MODEL.md section 7)",
                    m.config_file));
  const TomlTable t2 = root.sub("table2");
  const TomlTable es = root.sub("effects_study");
  const TomlTable& rows_from = es.contains("rows") ? es : t2;
  const std::vector<std::string> rows =
      rows_from.string_set("rows", std::vector<std::string>{"idc", "pbrc"});
  for (const std::string& key : rows)
    if (!is_file_name(key)) throw rows_from.error("rows", "'" + key + "' " + kFileNameRule);
  m.factors = read_uncertainty_factors(es, "uncertainty_factors", std::vector<double>{0.8});
  read_uncertainty_factors(t2, "uncertainty_factors", std::vector<double>{});  // table2's, unused
  // Every case's study is built (and its controllers checked) before anything runs.
  m.cases = cases_of(m.cfg);
  m.studies.reserve(m.cases.size());
  for (const Case& c : m.cases) m.studies.emplace_back(root, c.cfg, rows, m.factors);
  root.finish();
}

EffectsStudyResult EffectsStudy::run(const std::string& out_dir,
                                     const std::string& command_line) const {
  const Impl& im = *impl_;
  const SimulationConfig& cfg = im.cfg;
  const std::vector<double>& factors = im.factors;
  const std::vector<Case>& cases = im.cases;
  const std::vector<Table2Study>& studies = im.studies;
  RunInfo info = im.provenance;
  info.command = command_line;
  const fs::path dir(out_dir);
  EffectsStudyResult res;
  std::vector<std::vector<TrackingOutcome>> outcomes(cases.size());
  std::ostringstream csv;
  csv << "case,controller,uncertainty_factor,status,failure,t_s,e_max_mm,e_tol_mm,edot_max_mm_s,"
         "edot_tol_mm_s,"
         "e_max_run_mm,"
      << kStabilityCsvColumns << ",peak_force_N,saturated_s," << kMarginCsvColumns << "\n";
  nlohmann::json all = nlohmann::json::array();
  for (std::size_t i = 0; i < cases.size(); ++i) {
    fmt::print("-- {}: {}\n", cases[i].key, cases[i].label);
    res.failures += studies[i].run((dir / cases[i].key).string(), info, &outcomes[i]);
    const auto& jobs = studies[i].jobs();
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const TrackingOutcome& o = outcomes[i][j];
      ++res.runs;
      csv << cases[i].key << ',' << csv_field(jobs[j].label) << ',' << format_double(jobs[j].factor)
          << ',' << run_status_csv_cells(o) << ',';
      nlohmann::json r = {{"case", cases[i].key},
                          {"controller", jobs[j].label},
                          {"key", jobs[j].key},
                          {"uncertainty_factor", jobs[j].factor},
                          {"status", o.ok() ? "ok" : "failed"}};
      csv << table2_csv_cells(o.ok() ? o.metrics : std::nullopt) << ','
          << stability_csv_cells(o.stability, o.run.ok) << ',';
      r["stability"] = stability_json(o.stability);
      r["margin"] = margin_json(o.margin);
      if (o.ok())
        r.update(table2_json(*o.metrics));
      else
        r["failure"] = {{"kind", o.failure_kind()}, {"message", o.failure_message()}};
      // A failed run's peak force and saturation are not results: empty cells.
      const double peak = peak_force(o.run);
      csv << (o.ok() ? format_double(peak) : std::string()) << ','
          << (o.ok() ? format_double(o.saturated_s) : std::string()) << ','
          << margin_csv_cells(o.margin) << '\n';
      if (o.ok()) {  // not results of a failed run
        r["peak_force_N"] = peak;
        if (o.saturated_s) r["saturated_time_s"] = *o.saturated_s;
      }
      all.push_back(r);
    }
  }

  // One figure per case: each row's |e| at the first factor, with the case and the ideal.
  const auto& jobs0 = studies[0].jobs();
  for (std::size_t i = 1; i < cases.size(); ++i) {
    std::vector<Panel> panels;
    for (std::size_t j = 0; j < jobs0.size(); ++j) {
      if (jobs0[j].factor != factors.front()) continue;
      Panel p;
      p.title = jobs0[j].label;
      // A loop that failed before its first output has no curve (its failure is in the files).
      if (!outcomes[0][j].run.samples.empty())
        p.series.push_back(error_norm("ideal", outcomes[0][j].run));
      const SimulationResult& r = outcomes[i][j].run;
      if (!r.samples.empty())
        p.series.push_back(error_norm(cases[i].key + (outcomes[i][j].ok() ? "" : " (failed)"), r));
      if (!p.series.empty()) panels.push_back(std::move(p));
    }
    if (panels.empty()) continue;
    plot_panels(panels, 2, "Time (s)", "|e| (mm)",
                fmt::format("{}: tracking error, controller masses x {}", cases[i].label,
                            format_double(factors.front())),
                (dir / "figures" / ("effect_" + cases[i].key)).string());
  }

  nlohmann::json case_list = nlohmann::json::array();
  for (const Case& c : cases)
    case_list.push_back(
        {{"key", c.key},
         {"label", c.label},
         {"control", c.cfg.sim.mode == ControlMode::Sampled ? "sampled" : "continuous"},
         {"effects", effects_json(c.cfg.effects, *cfg.machine.machine)}});
  write_text_atomic((dir / "effects.csv").string(), csv.str());
  write_json_atomic((dir / "effects.json").string(), {{"machine", cfg.machine.machine->type()},
                                                      {"plant", cfg.plant},
                                                      {"control_rate_hz", cfg.sim.control_rate_hz},
                                                      {"cases", case_list},
                                                      {"runs", all}});
  write_run_info(dir.string(), info, {{"failed_runs", res.failures}});
  return res;
}

}  // namespace pkmlab
