#include "experiments/io/trials_csv.hpp"

#include <fmt/core.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/io/tracking_io.hpp"

namespace pkmlab {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t at = 0;
  for (;;) {
    const std::size_t comma = line.find(',', at);
    out.push_back(line.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    if (comma == std::string::npos) return out;
    at = comma + 1;
  }
}

bool drawn_mass(const ParameterSpec& s) {
  return s.draw != DrawMode::None && s.kind == ParameterKind::Mass;
}
bool drawn_other(const ParameterSpec& s) {
  return s.draw != DrawMode::None && s.kind != ParameterKind::Mass;
}

}  // namespace

namespace {

bool drawn(const Distribution& d) { return !(d.kind == Distribution::Kind::Fixed && d.a == 0.0); }

}  // namespace

std::vector<std::pair<const char*, double>> trial_effect_cells(const EffectDraws& dr,
                                                               const EffectsConfig& e) {
  std::vector<std::pair<const char*, double>> c;
  const auto& p = e.plant;
  if (drawn(dr.friction)) c.emplace_back("friction_coulomb", p.actuated.coulomb);
  if (drawn(dr.passive_friction))
    c.emplace_back("passive_friction_coulomb", p.passive_rotation.enabled()
                                                   ? p.passive_rotation.coulomb
                                                   : p.passive_slide.coulomb);
  if (drawn(dr.actuator_bandwidth))
    c.emplace_back("actuator_bandwidth_hz", p.actuator.bandwidth_hz);
  if (drawn(dr.mode_frequency)) c.emplace_back("mode_frequency_hz", p.mode.frequency_hz);
  if (drawn(dr.mode_damping)) c.emplace_back("mode_damping_ratio", p.mode.damping_ratio);
  if (drawn(dr.encoder_resolution)) c.emplace_back("encoder_resolution", e.sensing.resolution);
  if (dr.delay_low >= 0)
    c.emplace_back("delay_periods", static_cast<double>(e.sensing.delay_periods));
  return c;
}

std::vector<std::string> trial_csv_columns(const ParameterSpecs& specs,
                                           const std::vector<std::string>& effect_columns,
                                           bool saturation, bool sampled, bool orientation) {
  std::vector<std::string> cols = {"trial",  "controller", "status",
                                   "reason", "failed_in",  "failure_t_s"};
  for (const ParameterSpec& s : specs)
    if (drawn_mass(s)) cols.push_back(s.column);
  cols.insert(cols.end(), {"payload_kg", "moving_mass_error_percent"});
  for (const ParameterSpec& s : specs)
    if (drawn_other(s)) cols.push_back(s.column);
  cols.insert(cols.end(), {"x0_error_x_mm", "x0_error_y_mm", "x0_error_z_mm"});
  if (orientation)
    cols.insert(cols.end(), {"x0_error_rx_mrad", "x0_error_ry_mrad", "x0_error_rz_mrad"});
  cols.insert(cols.end(), effect_columns.begin(), effect_columns.end());
  cols.insert(cols.end(), {"settled", "t_s_s", "e_max_mm", "e_tol_mm", "edot_max_mm_s",
                           "edot_tol_mm_s", "e_max_run_mm"});
  if (orientation)
    for (const std::string& c : split(kRotationCsvColumns)) cols.push_back(c);
  cols.insert(cols.end(),
              {"verdict", "osc_frequency_hz", "osc_amplitude_mm", "osc_command_percent",
               "peak_force_N", "steps", "rhs_evals", "error_test_fails", "nonlin_conv_fails",
               "fk_calls", "fk_iterations", "forced_steps", "forced_rhs_evals"});
  if (saturation) cols.push_back("saturated_s");
  if (sampled) cols.insert(cols.end(), {"margin_radius", "margin_frequency_hz"});
  return cols;
}

std::string trial_csv_header(const std::vector<std::string>& columns) {
  std::string h;
  for (const std::string& c : columns) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

std::vector<std::string> trial_csv_draw_cells(const TrialDraw& d) {
  const auto num = [](double v) { return format_double(v); };
  std::vector<std::string> c;
  const ParameterSpecs& specs = d.parameters.specs();
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (drawn_mass(specs[i])) c.push_back(num(d.parameters.at(i)));
  c.push_back(num(d.payload_kg));
  c.push_back(num(d.moving_mass_error_percent));
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (drawn_other(specs[i])) c.push_back(num(d.parameters.at(i)));
  for (Eigen::Index i = 0; i < d.initial_offset.size(); ++i)
    c.push_back(num(1e3 * d.initial_offset(i)));
  for (double v : d.effect_values) c.push_back(num(v));
  return c;
}

std::string trial_csv_row(const TrialDraw& d, const std::string& key, const TrialOutcome& o) {
  const auto num = [](double v) { return format_double(v); };
  std::string s = std::to_string(d.trial) + "," + key + "," + (o.ok ? "ok" : "failed") + "," +
                  o.reason + "," + o.failed_in + "," + (o.ok ? "" : num(o.failure_t)) + ",";
  for (const std::string& c : trial_csv_draw_cells(d)) s += c + ",";
  if (o.metrics) {
    const Table2Metrics& m = *o.metrics;
    s += std::string(m.t_s ? "1" : "0") + "," + (m.t_s ? num(*m.t_s) : "") + "," +
         num(1e3 * m.e_max) + "," + num(1e3 * m.e_tol) + "," + num(1e3 * m.edot_max) + "," +
         num(1e3 * m.edot_tol) + "," + num(1e3 * m.e_max_run) + ",";
  } else {
    s += ",,,,,,,";
  }
  if (d.initial_offset.size() > 3) s += rotation_csv_cells(o.metrics) + ",";
  s += stability_csv_cells(o.stability, o.failed_in != "machine" && o.failed_in != "run") + ",";
  s += (o.ok ? num(o.peak_force_N) : "") + ",";
  s += fmt::format("{},{},{},{},{},{},{},{}", o.run.steps, o.run.rhs_evals, o.run.error_test_fails,
                   o.run.nonlin_conv_fails, o.run.fk_calls, o.run.fk_iterations, o.forced.steps,
                   o.forced.rhs_evals);
  if (d.effects.plant.actuator.force_limit > 0.0) {
    s += ',';
    if (o.saturated_s) s += num(*o.saturated_s);
  }
  if (o.sampled) {
    s += ',';
    s += margin_csv_cells(o.margin);
  }
  return s;
}

std::string read_text_file(const std::filesystem::path& p) {
  return read_input_file(p.string(), kMaxResultBytes, "result file");
}

TrialsCsvPrefix scan_trials_csv(const std::filesystem::path& path,
                                const std::vector<std::string>& columns,
                                const std::vector<std::string>& keys, const RowCheck& check) {
  const std::string text = read_text_file(path);
  const std::string header = trial_csv_header(columns);
  TrialsCsvPrefix p;
  if (text.size() < header.size()) {
    if (header.compare(0, text.size(), text) != 0)
      throw Error(path.string() + ": not a trials.csv of this pkmlab (header differs)");
    return p;  // killed while writing the header
  }
  if (text.compare(0, header.size(), header) != 0)
    throw Error(path.string() + ": line 1: the header differs from this pkmlab's (" +
                std::to_string(columns.size()) +
                " columns from 'trial'); refusing "
                "to resume into it");
  const std::size_t ncols = columns.size();
  const std::size_t C = keys.size();
  std::size_t at = header.size(), row = 0, line_no = 1;
  p.bytes = at;
  while (at < text.size()) {
    ++line_no;
    const std::size_t nl = text.find('\n', at);
    bool valid = nl != std::string::npos;
    if (valid) {
      const std::vector<std::string> cells = split(text.substr(at, nl - at));
      valid = cells.size() == ncols && cells[0] == std::to_string(row / C) &&
              cells[1] == keys[row % C] && (cells[2] == "ok" || cells[2] == "failed");
    }
    if (!valid) {
      // Only the last line of a killed run may be broken.
      if (nl != std::string::npos && nl + 1 < text.size())
        throw Error(fmt::format(
            "{}:{}: malformed row (expected trial {} controller '{}') followed by more rows; "
            "refusing to resume",
            path.string(), line_no, row / C, keys[row % C]));
      break;
    }
    if (check) check(static_cast<std::int64_t>(row / C), line_no, split(text.substr(at, nl - at)));
    at = nl + 1;
    ++row;
    if (row % C == 0) {
      p.trials = static_cast<std::int64_t>(row / C);
      p.bytes = at;
    }
  }
  return p;
}

std::size_t TrialTable::col(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw Error("trials.csv: no column '" + name + "'");
}

double TrialTable::number(std::size_t row, std::size_t c) const {
  const std::string& s = rows.at(row).at(c);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw Error(fmt::format("{}: row {}: '{}' is not a number", path.string(), row + 2, s));
  return v;
}

namespace {

TrialTable parse_rows(std::istream& in, const std::vector<std::string>& columns,
                      const std::filesystem::path& origin, std::size_t first_line) {
  TrialTable t;
  t.path = origin;
  t.columns = columns;
  std::string line;
  while (std::getline(in, line)) {
    t.rows.push_back(split(line));
    if (t.rows.back().size() != columns.size())
      throw Error(fmt::format("{}:{}: {} cells, expected {}", origin.string(),
                              first_line + t.rows.size() - 1, t.rows.back().size(),
                              columns.size()));
  }
  return t;
}

}  // namespace

TrialTable read_trials_csv(const std::filesystem::path& path,
                           const std::vector<std::string>& columns) {
  const std::string text = read_text_file(path);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  if (line + "\n" != trial_csv_header(columns))
    throw Error(path.string() + ": line 1: the header differs from this study's columns");
  return parse_rows(in, columns, path, 2);
}

TrialTable parse_trial_rows(const std::string& rows, const std::vector<std::string>& columns,
                            const std::filesystem::path& origin) {
  std::istringstream in(rows);
  return parse_rows(in, columns, origin, 1);
}

}  // namespace pkmlab
