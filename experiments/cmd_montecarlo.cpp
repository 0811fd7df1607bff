// pkmlab montecarlo: a Monte-Carlo study of the closed loops (issue 5). Trials on --jobs threads
// and, under mpirun/srun, over the MPI ranks; one CSV row per trial and controller, written in
// trial order as trials complete (a killed run leaves a valid prefix: --resume continues it);
// summary.json / summary.md, figures, run.json; an optional robust design of one controller's
// gains (the 95th percentile of e_max over a common-random-number sample, NLopt through
// solvers/optimise.hpp).
#include <fmt/core.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "experiments/commands.hpp"
#include "experiments/io.hpp"
#include "experiments/montecarlo_study.hpp"
#include "experiments/plot_montecarlo.hpp"
#include "experiments/tracking_io.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---------------------------------------------------------------------------------------------
// Progress bar on a terminal (stderr), nothing otherwise.

class ProgressBar {
 public:
  ProgressBar(std::int64_t first, std::int64_t total, bool enabled)
      : first_(first), total_(total), tty_(enabled && ::isatty(STDERR_FILENO) == 1) {}
  void update(std::int64_t done_here, bool force = false) {
    if (!tty_) return;
    const auto now = Clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double elapsed = seconds_since(t0_);
    const double rate = elapsed > 0 ? static_cast<double>(done_here) / elapsed : 0.0;
    const std::int64_t done = first_ + done_here;
    const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1;
    const int width = 30;
    const int fill = static_cast<int>(frac * width);
    std::string bar(static_cast<std::size_t>(fill), '=');
    if (fill < width) bar += '>';
    bar.resize(width, ' ');
    const double left = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
    const auto s = static_cast<long>(left);
    std::fprintf(stderr, "\r[%s] %lld/%lld trials  %.1f trials/s  %ld:%02ld left   ", bar.c_str(),
                 static_cast<long long>(done), static_cast<long long>(total_), rate, s / 60,
                 s % 60);
    std::fflush(stderr);
    shown_ = true;
  }
  void finish(std::int64_t done_here) {
    if (!tty_) return;
    update(done_here, true);
    if (shown_) std::fputc('\n', stderr);
  }

 private:
  std::int64_t first_, total_;
  bool tty_;
  bool shown_ = false;
  Clock::time_point t0_ = Clock::now(), last_{};
};

// ---------------------------------------------------------------------------------------------
// trials.csv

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

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error("cannot read '" + p.string() + "'");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// The complete trials at the start of an existing trials.csv and the byte offset after them.
// Rows must come in order (trial 0 controller 0, trial 0 controller 1, ...). A killed run can
// leave only a partial last line (or an incomplete last trial): both are dropped. Anything else
// (another header, a malformed row followed by more rows) is refused.
struct CsvPrefix {
  std::int64_t trials = 0;
  std::size_t bytes = 0;  // 0: the header itself is missing or partial
};

CsvPrefix scan_trials_csv(const fs::path& path, const std::vector<StudyController>& ctrls) {
  const std::string text = read_file(path);
  const std::string header = trial_csv_header();
  CsvPrefix p;
  if (text.size() < header.size()) {
    if (header.compare(0, text.size(), text) != 0)
      throw Error(path.string() + ": not a trials.csv of this pkmlab (header differs)");
    return p;  // killed while writing the header
  }
  if (text.compare(0, header.size(), header) != 0)
    throw Error(path.string() + ": line 1: the header differs from this pkmlab's (" +
                std::to_string(trial_csv_columns().size()) +
                " columns from 'trial'); refusing "
                "to resume into it");
  const std::size_t ncols = trial_csv_columns().size();
  const std::size_t C = ctrls.size();
  std::size_t at = header.size(), row = 0, line_no = 1;
  p.bytes = at;
  while (at < text.size()) {
    ++line_no;
    const std::size_t nl = text.find('\n', at);
    bool valid = nl != std::string::npos;
    if (valid) {
      const std::vector<std::string> cells = split(text.substr(at, nl - at));
      valid = cells.size() == ncols && cells[0] == std::to_string(row / C) &&
              cells[1] == ctrls[row % C].key && (cells[2] == "ok" || cells[2] == "failed");
    }
    if (!valid) {
      // Only the last line of a killed run may be broken.
      if (nl != std::string::npos && nl + 1 < text.size())
        throw Error(fmt::format(
            "{}:{}: malformed row (expected trial {} controller '{}') followed by more rows; "
            "refusing to resume",
            path.string(), line_no, row / C, ctrls[row % C].key));
      break;
    }
    at = nl + 1;
    ++row;
    if (row % C == 0) {
      p.trials = static_cast<std::int64_t>(row / C);
      p.bytes = at;
    }
  }
  return p;
}

// The rows of a trials.csv as cells, with the column index.
struct TrialTable {
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& name) const {
    const auto& cols = trial_csv_columns();
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == name) return i;
    throw Error("trials.csv: no column '" + name + "'");
  }
};

TrialTable read_trials_csv(const fs::path& path) {
  const std::string text = read_file(path);
  std::istringstream in(text);
  std::string line;
  TrialTable t;
  std::getline(in, line);
  while (std::getline(in, line)) t.rows.push_back(split(line));
  return t;
}

double cell_number(const std::string& s, const fs::path& file, std::size_t row) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw Error(fmt::format("{}: row {}: '{}' is not a number", file.string(), row + 2, s));
  return v;
}

// ---------------------------------------------------------------------------------------------
// Summary

struct MetricDef {
  const char* column;
  const char* label;
};
const MetricDef kMetrics[] = {
    {"t_s_s", "t_s (s)"},
    {"e_max_mm", "e_max (mm)"},
    {"e_tol_mm", "e_tol (mm)"},
    {"edot_max_mm_s", "e_dot_max (mm/s)"},
    {"edot_tol_mm_s", "e_dot_tol (mm/s)"},
    {"peak_force_N", "peak force (N)"},
    {"rhs_evals", "RHS evaluations"},
};

nlohmann::json stats_json(const SampleStats& s) {
  return {{"n", s.n},   {"mean", s.mean}, {"std", s.std}, {"min", s.min},
          {"p5", s.p5}, {"p50", s.p50},   {"p95", s.p95}, {"max", s.max}};
}

std::string describe(const Distribution& d, bool relative, const std::string& unit,
                     double scale = 1.0) {
  const auto v = [&](double x) {
    return fmt::format("{:g}{}", (relative ? 100.0 : scale) * x, relative ? " %" : unit);
  };
  switch (d.kind) {
    case Distribution::Kind::Fixed:
      return "fixed";
    case Distribution::Kind::Uniform:
      if (relative && d.a == -d.b) return fmt::format("uniform +-{}", v(d.b));
      return fmt::format("uniform [{}, {}]", v(d.a), v(d.b));
    case Distribution::Kind::Normal:
      return fmt::format("normal, mean {}, sigma {}", v(d.a), v(d.b));
  }
  return "?";
}

std::vector<std::pair<std::string, std::string>> perturbation_lines(const StudyConfig& cfg) {
  const Perturbations& p = cfg.vary;
  std::vector<std::pair<std::string, std::string>> out;
  const auto add = [&](const std::string& what, const std::string& how) {
    if (how != "fixed") out.emplace_back(what, how);
  };
  add("m_p (true platform mass)", describe(p.m_p, true, ""));
  add("m_s (true slider mass)", describe(p.m_s, true, ""));
  add("m_l (true leg mass)", describe(p.m_l, true, ""));
  add("payload on the platform (true plant only)", describe(p.payload_kg, false, " kg"));
  if (p.leg_com_fraction) add("leg centre of mass c", describe(*p.leg_com_fraction, false, ""));
  add("leg inertia (after scaling with m_l)", describe(p.leg_inertia, true, ""));
  add("initial position error, each axis", describe(p.initial_position_m, false, " mm", 1e3));
  if (p.noise_sigma_m > 0)
    out.emplace_back("joint measurement noise",
                     fmt::format("white, sigma {:g} um, held {:g} ms", 1e6 * p.noise_sigma_m,
                                 1e3 * p.noise_hold_s));
  return out;
}

std::string g4(double v) { return fmt::format("{:.4g}", v); }

struct Summary {
  nlohmann::json json;
  std::string markdown;
  // Per controller: e_max (mm) of the ok trials with their trial's mass error and payload.
  std::vector<ControllerSample> emax, vs_mass, vs_payload;
};

Summary summarise(const StudyConfig& cfg, std::uint64_t seed, std::int64_t trials,
                  const fs::path& csv) {
  const TrialTable t = read_trials_csv(csv);
  const std::size_t C = cfg.controllers.size();
  if (t.rows.size() != static_cast<std::size_t>(trials) * C)
    throw Error(fmt::format("{}: {} rows, expected {} trials x {} controllers", csv.string(),
                            t.rows.size(), trials, C));
  const std::size_t c_status = t.col("status"), c_reason = t.col("reason"),
                    c_settled = t.col("settled"), c_mass = t.col("moving_mass_error_percent"),
                    c_payload = t.col("payload_kg"), c_emax = t.col("e_max_mm");
  Summary s;
  nlohmann::json& j = s.json;
  j["study"] = cfg.name;
  j["seed"] = seed;
  j["trials"] = trials;
  j["controller_mass_factor"] = cfg.controller_mass_factor;
  j["forced_response_lead_s"] = cfg.sim.forced_lead_s;
  j["plant"] = cfg.sim.plant;
  nlohmann::json pert = nlohmann::json::object();
  for (const auto& [what, how] : perturbation_lines(cfg)) pert[what] = how;
  j["perturbations"] = pert;
  j["percentiles"] = "linear between order statistics (Hyndman-Fan type 7); std with n - 1";
  j["controllers"] = nlohmann::json::array();

  std::ostringstream md;
  md << fmt::format("### Study `{}`: {} trials, seed {}\n\n", cfg.name, trials, seed);
  md << fmt::format(
      "Plant: the {} model with the drawn true parameters; controllers' model: the nominal "
      "masses x {:g} (w and M_l reading of the configuration). What varies from trial to trial "
      "(each independently):\n\n",
      cfg.sim.plant == "rigid" ? "rigid-body" : "simplified", cfg.controller_mass_factor);
  for (const auto& [what, how] : perturbation_lines(cfg)) md << "- " << what << ": " << how << "\n";
  md << fmt::format(
      "\nEach trial runs every controller on the same machine (common random numbers). Metrics "
      "as Table 2 (MODEL.md section 5; forced response started {:g} s before t = 0), over the "
      "trials that did not fail; t_s over the settled ones. A failed trial is counted under its "
      "reason and enters no statistic.\n\n",
      cfg.sim.forced_lead_s);
  md << "| controller | trials | ok | failed | failures by reason | not settled |\n"
        "|---|---|---|---|---|---|\n";
  std::ostringstream table;
  table << "| controller | metric | mean | std | p5 | p50 | p95 | max |\n"
           "|---|---|---|---|---|---|---|---|\n";

  for (std::size_t c = 0; c < C; ++c) {
    const StudyController& sc = cfg.controllers[c];
    std::map<std::string, std::int64_t> reasons;
    std::int64_t ok = 0, settled = 0;
    std::map<std::string, std::vector<double>> values;
    ControllerSample em{sc.label, {}, {}}, vm{sc.label, {}, {}}, vp{sc.label, {}, {}};
    for (std::size_t r = c; r < t.rows.size(); r += C) {
      const auto& row = t.rows[r];
      if (row[c_status] != "ok") {
        ++reasons[row[c_reason]];
        continue;
      }
      ++ok;
      const bool is_settled = row[c_settled] == "1";
      if (is_settled) ++settled;
      for (const MetricDef& m : kMetrics) {
        const std::size_t i = t.col(m.column);
        if (std::string(m.column) == "t_s_s" && !is_settled) continue;
        values[m.column].push_back(cell_number(row[i], csv, r));
      }
      const double e = cell_number(row[c_emax], csv, r);
      em.values.push_back(e);
      vm.values.push_back(e);
      vm.x.push_back(cell_number(row[c_mass], csv, r));
      vp.values.push_back(e);
      vp.x.push_back(cell_number(row[c_payload], csv, r));
    }
    nlohmann::json cj;
    cj["key"] = sc.key;
    cj["label"] = sc.label;
    cj["trials"] = trials;
    cj["ok"] = ok;
    cj["failed"] = trials - ok;
    cj["failures_by_reason"] = nlohmann::json::object();
    for (const auto& [reason, n] : reasons) cj["failures_by_reason"][reason] = n;
    cj["settled"] = settled;
    cj["not_settled"] = ok - settled;
    cj["metrics"] = nlohmann::json::object();
    for (const MetricDef& m : kMetrics) {
      const SampleStats st = sample_stats(values[m.column]);
      cj["metrics"][m.column] = stats_json(st);
      if (st.n > 0)
        table << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", sc.label, m.label,
                             g4(st.mean), g4(st.std), g4(st.p5), g4(st.p50), g4(st.p95),
                             g4(st.max));
      else
        table << fmt::format("| {} | {} | - | - | - | - | - | - |\n", sc.label, m.label);
    }
    j["controllers"].push_back(cj);
    std::string by_reason;
    for (const auto& [reason, n] : reasons)
      by_reason += (by_reason.empty() ? "" : ", ") + fmt::format("{} {}", reason, n);
    md << fmt::format("| {} | {} | {} | {} | {} | {} |\n", sc.label, trials, ok, trials - ok,
                      by_reason.empty() ? "-" : by_reason, ok - settled);
    if (!em.values.empty()) {
      s.emax.push_back(std::move(em));
      s.vs_mass.push_back(std::move(vm));
      s.vs_payload.push_back(std::move(vp));
    }
  }
  md << "\n" << table.str() << "\n";
  s.markdown = md.str();
  return s;
}

// ---------------------------------------------------------------------------------------------
// Robust design

struct DesignEval {
  std::vector<double> e_max_mm, peak_force_N;
  std::map<std::string, std::int64_t> failures;
};

constexpr double kFailedEmaxMm = 1e3;  // a failed trial's e_max in the percentile (a penalty)

// The controller `c` with gains x on trials [0, n) of the stream `seed`: e_max and peak force
// of each trial on the root (a failed trial: e_max = kFailedEmaxMm, peak force = +inf there).
DesignEval evaluate_design(const ProcessGroup& group, Study& study, const RunnerOptions& ro,
                           std::size_t c, std::uint64_t seed, std::int64_t n) {
  DesignEval ev;
  run_trials(
      group, 0, n, ro,
      [&](int w, std::int64_t k) -> std::string {
        const TrialOutcome o = study.run(w, c, study.draw(seed, k));
        if (!o.ok) return "failed," + o.reason;
        return "ok," + format_double(1e3 * o.metrics->e_max) + "," + format_double(o.peak_force_N);
      },
      [&](std::int64_t, std::string&& r) {
        const std::vector<std::string> cells = split(r);
        if (cells[0] == "ok") {
          ev.e_max_mm.push_back(std::strtod(cells[1].c_str(), nullptr));
          ev.peak_force_N.push_back(std::strtod(cells[2].c_str(), nullptr));
        } else {
          ++ev.failures[cells[1]];
        }
      });
  return ev;
}

// p95 over the sample with every failed trial at `penalty`.
double p95_with_failures(std::vector<double> v, std::int64_t failed, double penalty) {
  for (std::int64_t i = 0; i < failed; ++i) v.push_back(penalty);
  return sample_stats(std::move(v)).p95;
}

std::int64_t total(const std::map<std::string, std::int64_t>& m) {
  std::int64_t n = 0;
  for (const auto& [k, v] : m) n += v;
  return n;
}

std::string reasons_text(const std::map<std::string, std::int64_t>& m) {
  std::string s;
  for (const auto& [k, v] : m) s += fmt::format("{}{} {}", s.empty() ? "" : ", ", k, v);
  return s;
}

struct RobustOutcome {
  nlohmann::json json;
  std::string markdown;
};

RobustOutcome robust_design(const ProcessGroup& group, Study& study, const RunnerOptions& ro,
                            std::uint64_t seed, std::int64_t study_trials,
                            const fs::path& trials_csv, bool verbose) {
  const StudyConfig& cfg = study.config();
  const RobustDesignConfig& rd = *cfg.robust_design;
  std::size_t c = 0;
  while (cfg.controllers[c].key != rd.controller) ++c;
  const std::string label = cfg.controllers[c].label;
  // The design sample: its own trials (stream derive_key(seed, "RD")), so that the validation on
  // the study's trials is out of sample. The same trials at every evaluation (common random
  // numbers): the objective is a deterministic function of the gains.
  const std::uint64_t design_seed = rng::derive_key(seed, 0x5244);
  OptProblem prob;
  for (std::size_t i = 0; i < rd.parameters.size(); ++i)
    prob.parameters.push_back({rd.parameters[i], rd.lower[i], rd.upper[i], rd.log_scale});
  if (rd.max_peak_force_N) prob.constraint_names = {"p95_peak_force_minus_limit_N"};
  struct Record {
    std::vector<double> x;
    double p95_emax, p95_force;
    std::int64_t failed;
  };
  std::vector<Record> records;
  std::map<std::string, std::int64_t> failures;
  prob.evaluate = [&](const std::vector<double>& x) {
    study.override_controller(c, rd.parameters, x);
    const DesignEval ev = evaluate_design(group, study, ro, c, design_seed, rd.trials);
    double obj = 0, force = 0;
    const std::int64_t failed = total(ev.failures);
    failures = ev.failures;
    if (group.is_root()) {
      obj = p95_with_failures(ev.e_max_mm, failed, kFailedEmaxMm);
      force = failed > 0 ? 1e9 : sample_stats(ev.peak_force_N).p95;
    }
    group.broadcast(obj);
    group.broadcast(force);
    records.push_back({x, obj, force, failed});
    if (verbose) {
      std::string xs;
      for (std::size_t i = 0; i < x.size(); ++i)
        xs += fmt::format("{}{} = {:.6g}", i ? ", " : "", rd.parameters[i], x[i]);
      fmt::print("robust design {} #{}: {}: p95 e_max {:.5g} mm, p95 peak force {:.5g} N{}\n",
                 label, records.size(), xs, obj, force,
                 failed ? fmt::format(" ({} failed: {})", failed, reasons_text(failures)) : "");
      std::fflush(stdout);
    }
    OptValues v;
    v.objective = obj;
    if (rd.max_peak_force_N) v.constraints = {force - *rd.max_peak_force_N};
    return v;
  };
  OptStage stage;
  stage.algorithm = rd.algorithm;
  stage.max_evaluations = rd.max_evaluations;
  stage.initial_step = rd.initial_step;
  stage.xtol_abs = rd.xtol_abs;
  if (!rd.start.empty()) stage.x0 = rd.start;
  // The configured gains on the design sample: the baseline.
  study.reset_controllers();
  Record base{{}, 0.0, 0.0, 0};
  {
    const DesignEval ev = evaluate_design(group, study, ro, c, design_seed, rd.trials);
    base.failed = total(ev.failures);
    if (group.is_root()) {
      base.p95_emax = p95_with_failures(ev.e_max_mm, base.failed, kFailedEmaxMm);
      base.p95_force = base.failed > 0 ? 1e9 : sample_stats(ev.peak_force_N).p95;
    }
  }
  const OptResult res = optimise(prob, {stage}, seed);
  study.reset_controllers();
  const Record* best_rec = &records.front();
  for (const Record& r : records)
    if (r.x == res.x) best_rec = &r;

  RobustOutcome out;
  nlohmann::json& j = out.json;
  j["controller"] = rd.controller;
  j["label"] = label;
  j["objective"] = "p95 of e_max (mm) over the design sample; a failed trial counts as " +
                   format_double(kFailedEmaxMm) + " mm";
  if (rd.max_peak_force_N)
    j["constraint"] = fmt::format("p95 of the peak |f| <= {:g} N", *rd.max_peak_force_N);
  j["parameters"] = rd.parameters;
  j["lower"] = rd.lower;
  j["upper"] = rd.upper;
  j["scale"] = rd.log_scale ? "log" : "linear";
  j["algorithm"] = rd.algorithm;
  j["max_evaluations"] = rd.max_evaluations;
  j["design_trials"] = rd.trials;
  j["design_seed"] = design_seed;
  j["evaluations"] = res.evaluations;
  j["stopping_reason"] = res.stages.empty() ? "" : res.stages.back().stopping_reason;
  j["feasible"] = res.feasible;
  nlohmann::json best = nlohmann::json::object();
  for (std::size_t i = 0; i < rd.parameters.size(); ++i) best[rd.parameters[i]] = res.x[i];
  j["best"] = best;
  const Record& rb = *best_rec;
  j["best_p95_e_max_mm"] = rb.p95_emax;
  j["best_p95_peak_force_N"] = rb.p95_force;
  j["start"] = rd.start.empty() ? nlohmann::json("centre of the box") : nlohmann::json(rd.start);
  j["configured_p95_e_max_mm"] = base.p95_emax;
  j["configured_p95_peak_force_N"] = base.p95_force;
  j["configured_failed"] = base.failed;
  j["history"] = nlohmann::json::array();
  for (const Record& r : records)
    j["history"].push_back({{"x", r.x},
                            {"p95_e_max_mm", r.p95_emax},
                            {"p95_peak_force_N", r.p95_force},
                            {"failed", r.failed}});

  std::ostringstream md;
  md << fmt::format("### Robust design of {} ({})\n\n", label, rd.controller);
  std::string box, xs;
  for (std::size_t i = 0; i < rd.parameters.size(); ++i) {
    box += fmt::format("{}{} in [{:g}, {:g}]", i ? ", " : "", rd.parameters[i], rd.lower[i],
                       rd.upper[i]);
    xs += fmt::format("{}{} = {:.5g}", i ? ", " : "", rd.parameters[i], res.x[i]);
  }
  md << fmt::format(
      "The gains {} ({} scale) that minimise the 95th percentile of e_max over "
      "{} trials of the study's distribution, the same trials at every evaluation (common random "
      "numbers, drawn from their own stream so that the check below is out of sample){}. NLopt "
      "{} through solvers/optimise.hpp, deterministic, {} evaluations ({}).\n\n",
      box, rd.log_scale ? "log" : "linear", rd.trials,
      rd.max_peak_force_N ? fmt::format(", subject to p95 of the peak actuator force <= {:g} N",
                                        *rd.max_peak_force_N)
                          : "",
      rd.algorithm, res.evaluations, j["stopping_reason"].get<std::string>());
  md << "| gains | p95 e_max on the design sample (mm) | p95 peak force (N) |\n|---|---|---|\n";
  md << fmt::format("| configured (the study file's) | {} | {} |\n", g4(base.p95_emax),
                    g4(base.p95_force));
  md << fmt::format("| optimised: {} | {} | {} |\n\n", xs, g4(rb.p95_emax), g4(rb.p95_force));

  if (rd.validate) {
    // The optimum on the study's own trials, against the configured gains on the same trials.
    study.override_controller(c, rd.parameters, res.x);
    const DesignEval tuned = evaluate_design(group, study, ro, c, seed, study_trials);
    study.reset_controllers();
    if (group.is_root()) {
      std::vector<double> configured;
      std::int64_t base_failed = 0;
      const TrialTable t = read_trials_csv(trials_csv);
      const std::size_t C = cfg.controllers.size();
      for (std::size_t r = c; r < t.rows.size(); r += C) {
        if (t.rows[r][t.col("status")] == "ok")
          configured.push_back(cell_number(t.rows[r][t.col("e_max_mm")], trials_csv, r));
        else
          ++base_failed;
      }
      const SampleStats sb = sample_stats(configured), st = sample_stats(tuned.e_max_mm);
      nlohmann::json v;
      v["trials"] = study_trials;
      v["configured"] = {{"e_max_mm", stats_json(sb)}, {"failed", base_failed}};
      v["optimised"] = {{"e_max_mm", stats_json(st)},
                        {"peak_force_N", stats_json(sample_stats(tuned.peak_force_N))},
                        {"failed", total(tuned.failures)},
                        {"failures_by_reason", tuned.failures}};
      j["validation"] = v;
      md << fmt::format(
          "On the study's {} trials (out of sample): e_max p50 / p95 / max = {} / {} / {} mm "
          "with the configured gains ({} failed), {} / {} / {} mm with the optimised ones ({} "
          "failed{}).\n\n",
          study_trials, g4(sb.p50), g4(sb.p95), g4(sb.max), base_failed, g4(st.p50), g4(st.p95),
          g4(st.max), total(tuned.failures),
          tuned.failures.empty() ? "" : ": " + reasons_text(tuned.failures));
    }
  }
  bool at_bound = false;
  for (std::size_t i = 0; i < res.x.size(); ++i)
    at_bound = at_bound || std::abs(res.x[i] - rd.upper[i]) <= 1e-3 * rd.upper[i] ||
               std::abs(res.x[i] - rd.lower[i]) <= 1e-3 * std::abs(rd.lower[i]);
  if (at_bound)
    md << "The optimum lies on a bound of the search box: within these bounds the model "
          "penalises nothing else (no actuator saturation, no structural resonance); the bounds "
          "and the force constraint are the design decision.\n\n";
  out.markdown = md.str();
  return out;
}

// ---------------------------------------------------------------------------------------------

std::string study_fingerprint(const TomlTable& root, std::uint64_t seed) {
  nlohmann::json j;
  j["pkmlab_version"] = pkmlab_version();
  j["config_text"] = std::string(root.source_text());
  j["seed"] = seed;
  j["columns"] = trial_csv_columns();
  return j.dump();
}

// Process CPU time (all threads), s.
double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Timing {
  std::int64_t trials = 0;
  std::size_t controllers = 0;
  double wall_s = 0, cpu_s = 0;  // cpu_s: summed over the threads and ranks
  int jobs = 1, ranks = 1;
  double cores() const { return static_cast<double>(jobs) * ranks; }
  double loops() const { return static_cast<double>(trials) * static_cast<double>(controllers); }
};

void print_timing(const std::string& what, const Timing& t) {
  fmt::print(
      "{}: {} trials x {} controllers in {:.2f} s on {} rank(s) x {} thread(s): {:.1f} trials/s, "
      "{:.1f} closed loops/s = {:.1f} per core (wall); {:.1f} closed loops per CPU second (each "
      "= the 2 s run and its forced response)\n",
      what, t.trials, t.controllers, t.wall_s, t.ranks, t.jobs,
      static_cast<double>(t.trials) / t.wall_s, t.loops() / t.wall_s,
      t.loops() / t.wall_s / t.cores(), t.cpu_s > 0 ? t.loops() / t.cpu_s : 0.0);
}

nlohmann::json timing_json(const Timing& t) {
  return {{"note", "wall-clock and CPU time of this run; not reproducible (unlike the results)"},
          {"trials", t.trials},
          {"controllers", t.controllers},
          {"wall_s", t.wall_s},
          {"cpu_s", t.cpu_s},
          {"ranks", t.ranks},
          {"threads_per_rank", t.jobs},
          {"trials_per_s", static_cast<double>(t.trials) / t.wall_s},
          {"closed_loops_per_s", t.loops() / t.wall_s},
          {"closed_loops_per_s_per_core", t.loops() / t.wall_s / t.cores()},
          {"closed_loops_per_cpu_s", t.cpu_s > 0 ? t.loops() / t.cpu_s : 0.0}};
}

int replay_trial(Study& study, std::uint64_t seed, std::int64_t k, const fs::path& dir) {
  const TrialDraw d = study.draw(seed, k);
  fmt::print(
      "trial {} (seed {}): m_p {:.6g} kg, m_s {:.6g} kg, m_l {:.6g} kg, payload {:.6g} kg "
      "(moving-mass error {:+.3f} %), leg c {:.6g}, leg inertia {:.6g} kg m^2, x0 error "
      "[{:.4g}, {:.4g}, {:.4g}] mm\n",
      k, seed, d.masses.m_p, d.masses.m_s, d.masses.m_l, d.payload_kg, d.moving_mass_error_percent,
      d.leg_com_fraction, d.leg_inertia, 1e3 * d.initial_offset_m(0), 1e3 * d.initial_offset_m(1),
      1e3 * d.initial_offset_m(2));
  const fs::path out = dir / "replay" / ("trial_" + std::to_string(k));
  for (std::size_t c = 0; c < study.config().controllers.size(); ++c) {
    const StudyController& sc = study.config().controllers[c];
    TrackingOutcome keep;
    const TrialOutcome o = study.run(0, c, d, &keep);
    if (o.ok) {
      const Table2Metrics& m = *o.metrics;
      fmt::print("  {:10s} ok: t_s {}, e_max {:.5g} mm, e_tol {:.5g} mm, peak force {:.5g} N\n",
                 sc.label, m.t_s ? fmt::format("{:.3f} s", *m.t_s) : "not settled", 1e3 * m.e_max,
                 1e3 * m.e_tol, o.peak_force_N);
    } else {
      fmt::print("  {:10s} FAILED ({}, in {}): {}\n", sc.label, o.reason, o.failed_in, o.message);
    }
    if (o.failed_in != "machine")
      write_timeseries_csv((out / (sc.key + (o.ok ? ".csv" : ".failed.csv"))).string(), keep.run);
    fmt::print("    row: {}\n", trial_csv_row(d, sc.key, o));
  }
  fmt::print("wrote {}/\n", out.string());
  return 0;
}

// `communicating` turns true before the first collective call: errors before it are the same on
// every rank (the configuration), errors after it may be one rank's alone.
int run(ProcessGroup& group, const MonteCarloOptions& opt, const std::string& command_line,
        bool& communicating) {
  // Configuration: every rank reads and validates the same file (symmetric errors).
  const TomlTable root = TomlTable::load(opt.config);
  StudyConfig cfg = read_study_config(root);
  if (opt.trials) {
    if (*opt.trials < 1) throw Error(fmt::format("--trials {}: must be at least 1", *opt.trials));
    cfg.trials = *opt.trials;
  }
  if (opt.seed) {
    if (*opt.seed < 0) throw Error(fmt::format("--seed {}: must be non-negative", *opt.seed));
    cfg.seed = static_cast<std::uint64_t>(*opt.seed);
  }
  const int jobs = opt.jobs.value_or(default_jobs());
  if (jobs < 1 || jobs > 4096) throw Error(fmt::format("--jobs {}: must lie in [1, 4096]", jobs));
  if (opt.stop_after_trials && *opt.stop_after_trials < 1)
    throw Error("--stop-after-trials: must be at least 1");
  if (jobs > default_jobs())
    fmt::print(stderr,
               "pkmlab: warning: rank {}: {} worker threads on {} CPU(s) this process may use "
               "(an MPI launcher binds ranks to cores: mpirun --bind-to none, or give each rank "
               "its cores)\n",
               group.rank(), jobs, default_jobs());
  const bool design = cfg.robust_design.has_value() && !opt.no_robust_design;
  Study study(root, cfg, jobs);
  root.finish();
  const std::uint64_t seed = cfg.seed;
  const std::int64_t N = cfg.trials;
  const fs::path dir =
      opt.out_dir.empty() ? fs::path("results/montecarlo") / cfg.name : fs::path(opt.out_dir);
  RunnerOptions ro;
  ro.jobs = jobs;

  communicating = true;
  if (opt.replay) {
    if (*opt.replay < 0) throw Error("--replay: trial index must be non-negative");
    return group.is_root() ? replay_trial(study, seed, *opt.replay, dir) : 0;
  }

  if (opt.bench) {
    ProgressBar bar(0, N, group.is_root());
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    run_trials(
        group, 0, N, ro, [&](int w, std::int64_t k) { return study.csv_rows(w, seed, k); },
        [](std::int64_t, std::string&&) {}, [&](std::int64_t d) { bar.update(d); });
    const Timing t{
        N,           cfg.controllers.size(), seconds_since(t0), group.sum(cpu_seconds() - c0), jobs,
        group.size()};
    bar.finish(N);
    if (group.is_root()) print_timing("bench", t);
    return 0;
  }

  // The root prepares trials.csv: fresh, or the valid prefix of an earlier run (--resume).
  const fs::path csv = dir / "trials.csv";
  std::int64_t first = 0;
  std::string problem;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(nullptr, &std::fclose);
  if (group.is_root()) {
    try {
      const std::string fp = study_fingerprint(root, seed);
      const fs::path fp_file = dir / "study.json";
      if (opt.resume && fs::exists(csv)) {
        const std::optional<std::string> old =
            fs::exists(fp_file) ? std::optional<std::string>(read_file(fp_file)) : std::nullopt;
        if (!old || nlohmann::json::parse(*old).dump() != nlohmann::json::parse(fp).dump())
          throw Error(dir.string() +
                      ": --resume: trials.csv was written by another study file, seed or pkmlab "
                      "version (study.json differs); run without --resume to start afresh");
        const CsvPrefix p = scan_trials_csv(csv, cfg.controllers);
        if (p.trials > N)
          throw Error(
              fmt::format("{}: holds {} trials, more than the {} asked for: run with "
                          "--trials {} or without --resume",
                          csv.string(), p.trials, N, p.trials));
        first = p.trials;
        if (p.bytes == 0) {
          write_text_atomic(csv.string(), trial_csv_header());
        } else {
          fs::resize_file(csv, p.bytes);
        }
        if (first > 0) fmt::print("resuming {}: {} of {} trials done\n", csv.string(), first, N);
      } else {
        write_json_atomic(fp_file.string(), nlohmann::json::parse(fp));
        write_text_atomic(csv.string(), trial_csv_header());
      }
      // What this run will write anew: an earlier run's summary must not outlive its trials.
      for (const char* f : {"summary.json", "summary.md", "robust_design.json", "timing.json",
                            "emax_distribution.png", "emax_distribution.pdf",
                            "emax_vs_mass_error.png", "emax_vs_mass_error.pdf"}) {
        std::error_code ec;
        fs::remove(dir / f, ec);
      }
      out.reset(std::fopen(csv.string().c_str(), "ab"));
      if (!out) throw Error("cannot open '" + csv.string() + "' for appending");
    } catch (const std::exception& e) {
      problem = e.what();
      first = -1;
    }
  }
  group.broadcast(first);
  if (first < 0) {
    communicating = false;  // every rank knows: a clean exit
    if (group.is_root()) throw Error(problem);
    return 1;
  }

  const std::int64_t end = opt.stop_after_trials ? std::min(N, first + *opt.stop_after_trials) : N;
  ProgressBar bar(first, N, group.is_root());
  const auto t0 = Clock::now();
  const double c0 = cpu_seconds();
  run_trials(
      group, first, end, ro, [&](int w, std::int64_t k) { return study.csv_rows(w, seed, k); },
      [&](std::int64_t, std::string&& rows) {
        if (std::fwrite(rows.data(), 1, rows.size(), out.get()) != rows.size() ||
            std::fflush(out.get()) != 0)
          throw Error("cannot write '" + csv.string() + "'");
      },
      [&](std::int64_t d) { bar.update(d); });
  const Timing timing{
      end - first, cfg.controllers.size(), seconds_since(t0), group.sum(cpu_seconds() - c0), jobs,
      group.size()};
  bar.finish(end - first);
  if (group.is_root()) {
    const bool synced = ::fsync(::fileno(out.get())) == 0;
    if (std::fclose(out.release()) != 0 || !synced)
      throw Error("cannot write '" + csv.string() + "'");
  }
  if (end < N) {
    if (group.is_root())
      fmt::print(stderr,
                 "pkmlab: stopped after {} trials (--stop-after-trials): {} holds {} of {}; "
                 "continue with --resume\n",
                 end - first, csv.string(), end, N);
    return 4;
  }
  if (group.is_root() && end > first) print_timing("montecarlo", timing);

  std::optional<RobustOutcome> robust;
  if (design) robust = robust_design(group, study, ro, seed, N, csv, group.is_root());
  if (!group.is_root()) return 0;

  Summary s = summarise(cfg, seed, N, csv);
  std::string md = s.markdown;
  if (robust) {
    md += robust->markdown;
    write_json_atomic((dir / "robust_design.json").string(), robust->json);
    s.json["robust_design"] = robust->json;
  }
  write_json_atomic((dir / "summary.json").string(), s.json);
  write_text_atomic((dir / "summary.md").string(), md);
  std::vector<std::string> figures;
  if (!opt.no_figures && !s.emax.empty()) {
    const std::string title = fmt::format("Monte-Carlo study '{}': {} trials", cfg.name, N);
    plot_distribution(s.emax, "e_max (mm)", title + ", distribution of e_max",
                      (dir / "emax_distribution").string());
    std::vector<std::vector<ControllerSample>> panels = {s.vs_mass};
    std::vector<std::string> labels = {"moving-mass error of the controllers' model (%)"};
    if (!cfg.vary.payload_kg.zero_width()) {
      panels.push_back(s.vs_payload);
      labels.push_back("payload (kg)");
    }
    plot_scatter(panels, labels, "e_max (mm)", title + ", e_max against the mass error",
                 (dir / "emax_vs_mass_error").string());
    figures = {"emax_distribution", "emax_vs_mass_error"};
  }
  RunInfo info{command_line, opt.config, std::string(root.source_text()), seed};
  write_run_info(dir.string(), info,
                 {{"study", cfg.name},
                  {"trials", N},
                  {"figures", figures},
                  {"seed_note", "trial k draws from counter streams keyed by (seed, k) alone"}});
  if (end > first) write_json_atomic((dir / "timing.json").string(), timing_json(timing));
  fmt::print("wrote {}/: trials.csv, summary.json, summary.md{}{}, run.json\n", dir.string(),
             robust ? ", robust_design.json" : "",
             figures.empty() ? "" : ", emax_distribution.{png,pdf}, emax_vs_mass_error.{png,pdf}");
  return 0;
}

}  // namespace

int run_montecarlo(const MonteCarloOptions& opt, const std::string& command_line) {
  ProcessGroup group;
  bool communicating = false;
  if (group.size() == 1) return run(group, opt, command_line, communicating);
  // Several ranks: an error of the set-up is the same on every rank and reported by the root;
  // a later failure on one rank would leave the others waiting, so it ends them all.
  try {
    return run(group, opt, command_line, communicating);
  } catch (const std::exception& e) {
    if (!communicating) {
      if (group.is_root()) throw;
      return 1;
    }
    std::fprintf(stderr, "pkmlab: error on rank %d: %s\n", group.rank(), e.what());
    group.abort(1);
  }
}

}  // namespace pkmlab
