#include "experiments/io/tracking_io.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <vector>

#include "experiments/io/files.hpp"
#include "experiments/plots/plot.hpp"

namespace pkmlab {

std::vector<std::string> tracking_csv_header(const TaskSpace& space, int nq) {
  std::vector<std::string> h = {"t"};
  const std::vector<TaskCoordinate>& coords = space.coordinates();
  // (Appended, not prefix + name: GCC 12's -Wrestrict misfires on that operator+.)
  const auto column = [&](std::string_view prefix, const std::string& name) {
    std::string c(prefix);
    h.push_back(c.append(name));
  };
  for (const char* prefix : {"xd_", "x_"})
    for (const TaskCoordinate& c : coords) column(prefix, c.name);
  for (const char* prefix : {"e_", "edot_"})
    for (const TaskCoordinate& c : coords) column(prefix, c.rate_name);
  for (int i = 1; i <= nq; ++i) column("f", std::to_string(i));
  return h;
}

void write_timeseries_csv(const std::string& path, const SimulationResult& r,
                          const TaskSpace& space, int nq) {
  AtomicFile file(path);
  CsvWriter csv(file);
  csv.header(tracking_csv_header(space, nq));
  std::vector<double> row;
  for (const Sample& s : r.samples) {
    row.clear();
    row.push_back(s.t);
    for (const TaskPose* p : {&s.xd, &s.x}) {
      const TaskVector c = space.to_file(*p);
      row.insert(row.end(), c.data(), c.data() + c.size());
    }
    for (const TaskVector* v : {&s.e, &s.edot})
      row.insert(row.end(), v->data(), v->data() + v->size());
    row.insert(row.end(), s.f.data(), s.f.data() + s.f.size());
    csv.row(row);
  }
  file.commit();
}

namespace {

// The rotation's metrics in report units (mrad), as table2.json and metrics.json give them.
nlohmann::json rotation_json(const Table2Report::Rotation& r) {
  return {{"e_max_mrad", r.e_max_mrad},
          {"e_tol_mrad", r.e_tol_mrad},
          {"edot_max_mrad_s", r.edot_max_mrad_s},
          {"edot_tol_mrad_s", r.edot_tol_mrad_s},
          {"e_max_run_mrad", r.e_max_run_mrad}};
}

}  // namespace

nlohmann::json table2_json(const Table2Metrics& m) {
  const Table2Report r = to_report_units(m);
  nlohmann::json j = {{"settled", r.t_s_s.has_value()},
                      {"t_s", r.t_s_s ? nlohmann::json(*r.t_s_s) : nlohmann::json(nullptr)},
                      {"e_max_mm", r.e_max_mm},
                      {"e_tol_mm", r.e_tol_mm},
                      {"edot_max_mm_s", r.edot_max_mm_s},
                      {"edot_tol_mm_s", r.edot_tol_mm_s},
                      {"e_max_run_mm", r.e_max_run_mm}};
  if (r.rotation) j["rotation"] = rotation_json(*r.rotation);
  return j;
}

std::optional<double> metric_mm(const std::optional<Table2Metrics>& m,
                                double Table2Metrics::*field) {
  if (!m) return std::nullopt;
  return 1e3 * ((*m).*field);
}

std::string table2_csv_cells(const std::optional<Table2Metrics>& m) {
  if (!m) return ",,,,,";
  return format_double(m->t_s) + ',' + format_double(1e3 * m->e_max) + ',' +
         format_double(1e3 * m->e_tol) + ',' + format_double(1e3 * m->edot_max) + ',' +
         format_double(1e3 * m->edot_tol) + ',' + format_double(1e3 * m->e_max_run);
}

std::string rotation_csv_cells(const std::optional<Table2Metrics>& m) {
  if (!m || !m->rotation) return ",,,,";
  const ErrorExtrema& r = *m->rotation;
  return format_double(1e3 * r.e_max) + ',' + format_double(1e3 * r.e_tol) + ',' +
         format_double(1e3 * r.edot_max) + ',' + format_double(1e3 * r.edot_tol) + ',' +
         format_double(1e3 * r.e_max_run);
}

std::string run_status_csv_cells(const TrackingOutcome& o) {
  if (o.ok()) return "ok,";
  return "failed," + csv_field(o.failure_kind() + ": " + o.failure_message());
}

nlohmann::json stability_json(const StabilityVerdict& v) {
  const bool lc = v.verdict == Verdict::LimitCycle;
  nlohmann::json j = {{"verdict", verdict_name(v.verdict)},
          {"reason", v.reason},
          {"window_s", {v.window_start_s, v.window_end_s}},
          {"amplitude_mm", 1e3 * v.amplitude_m},
          {"amplitude_first_third_mm", 1e3 * v.amplitude_first_m},
          {"threshold_mm", 1e3 * v.threshold_m},
          {"frequency_hz", lc ? nlohmann::json(v.frequency_hz) : nlohmann::json(nullptr)},
          {"command_amplitude", v.command_amplitude},
          {"command_level", v.command_level},
          {"command_ratio", v.command_ratio},
          {"saturated_in_window_s", v.saturated_s}};
  if (v.rotation)
    j["rotation"] = {{"verdict", verdict_name(v.rotation->verdict)},
                     {"reason", v.rotation->reason},
                     {"amplitude_mrad", 1e3 * v.rotation->amplitude_rad},
                     {"amplitude_first_third_mrad", 1e3 * v.rotation->amplitude_first_rad},
                     {"threshold_mrad", 1e3 * v.rotation->threshold_rad}};
  return j;
}

std::string stability_csv_cells(const StabilityVerdict& v, bool run_ok) {
  const bool lc = v.verdict == Verdict::LimitCycle;
  return std::string(verdict_name(v.verdict)) + ',' + (lc ? format_double(v.frequency_hz) : "") +
         ',' + (run_ok ? format_double(1e3 * v.amplitude_m) : "") + ',' +
         (run_ok ? format_double(100.0 * v.command_ratio) : "");
}

nlohmann::json margin_json(const SampledMargin& m) {
  if (!m.computed) return nullptr;
  return {{"predicted", m.stable() ? "stable" : "unstable"},
          {"spectral_radius", m.spectral_radius},
          {"frequency_hz", m.frequency_hz},
          {"damping_ratio", m.damping_ratio},
          {"t_s", m.t_s},
          {"points_from_s", m.t_from_s},
          {"radius_limit", m.radius_limit},
          {"dimension", m.dimension},
          {"note", m.note}};
}

std::string margin_csv_cells(const SampledMargin& m) {
  if (!m.computed) return ",";
  return format_double(m.spectral_radius) + ',' + format_double(m.frequency_hz);
}

std::string margin_cell(const nlohmann::json& run) {
  if (!run.contains("margin") || !run.at("margin").is_object()) return "-";
  const nlohmann::json& m = run.at("margin");
  const double r = m.value("spectral_radius", 0.0);
  if (m.value("predicted", "") == "stable") return fmt::format("{:.4f}", r);
  return fmt::format("**{:.4f}** ({:.1f} Hz)", r, m.value("frequency_hz", 0.0));
}

std::string verdict_cell(const nlohmann::json& run) {
  if (!run.contains("stability") || !run.at("stability").is_object()) return "-";
  const nlohmann::json& s = run.at("stability");
  const std::string v = s.value("verdict", "");
  if (v == "limit_cycle")
    return s.contains("frequency_hz") && s.at("frequency_hz").is_number()
               ? fmt::format("**limit cycle** {:.1f} Hz", s.at("frequency_hz").get<double>())
               : "**limit cycle**";
  if (v == "diverged") return "**diverged**";
  return v.empty() ? "-" : v;
}

bool unstable(const nlohmann::json& run) {
  if (!run.contains("stability") || !run.at("stability").is_object()) return false;
  const std::string v = run.at("stability").value("verdict", "");
  return v == "limit_cycle" || v == "diverged";
}

double peak_force(const SimulationResult& r) {
  double m = 0;
  for (const Sample& s : r.samples) m = std::max(m, s.f.cwiseAbs().maxCoeff());
  return m;
}

// A run's solver counts as its JSON "solver" object: each key the field's name (the wall time,
// not reproducible, left out).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(SimulationStats, steps, rhs_evals, error_test_fails,
                                   nonlin_conv_fails, reinits, fk_calls, fk_iterations,
                                   control_updates)

void add_controller_parameters(nlohmann::json& j, const Controller& c) {
  for (const auto& [name, value] : c.parameters()) j["parameters"][name] = value;
  if (!j.contains("parameters")) return;
  for (const auto& [name, unit] : c.parameter_units())
    if (j.at("parameters").contains(name)) j["parameter_units"][name] = unit;
}

nlohmann::json outcome_json(const TrackingOutcome& o) {
  nlohmann::json j;
  j["status"] = o.ok() ? "ok" : "failed";
  if (o.ok()) {
    j["failure"] = nullptr;
  } else {
    const SimulationResult& failed = !o.run.ok ? o.run : *o.forced;
    j["failure"] = {{"kind", o.failure_kind()},
                    {"message", o.failure_message()},
                    {"t", failed.failure_t},
                    {"state", std::vector<double>(failed.failure_state.data(),
                                                  failed.failure_state.data() +
                                                      failed.failure_state.size())},
                    {"samples_written", o.run.samples.size()}};
  }
  if (o.metrics) {
    const Table2Metrics& m = *o.metrics;
    j["settled"] = m.t_s.has_value();
    j["t_s"] = m.t_s ? nlohmann::json(*m.t_s) : nlohmann::json(nullptr);
    j["e_max_mm"] = 1e3 * m.e_max;
    j["e_tol_mm"] = 1e3 * m.e_tol;
    j["edot_max_mm_s"] = 1e3 * m.edot_max;
    j["edot_tol_mm_s"] = 1e3 * m.edot_tol;
    j["transient_threshold_mm"] = 1e3 * m.transient_threshold;
    j["e_max_run_mm"] = 1e3 * m.e_max_run;
    if (const Table2Report r = to_report_units(m); r.rotation) {
      j["rotation"] = rotation_json(*r.rotation);
      j["rotation"]["transient_threshold_mrad"] = r.rotation->transient_threshold_mrad;
    }
  }
  j["stability"] = stability_json(o.stability);
  j["margin"] = margin_json(o.margin);
  if (o.ok()) {  // a failed run's forces and saturation are not results
    j["peak_force_N"] = peak_force(o.run);
    if (o.saturated_s) j["saturated_time_s"] = *o.saturated_s;
  }
  j["solver"] = o.run.stats;
  if (o.forced) j["solver_forced_response"] = o.forced->stats;
  return j;
}

}  // namespace pkmlab
