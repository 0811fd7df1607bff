// A Monte-Carlo study run: trials on threads and, under mpirun/srun, over the MPI ranks; one CSV
// row per trial and controller, written in trial order as trials complete (a killed run leaves a
// valid prefix: --resume continues it); summary.json / summary.md, figures, run.json; the
// optional robust design; --bench and --replay.
#include "experiments/studies/montecarlo/run.hpp"

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "experiments/config/limits.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/io/tracking_io.hpp"
#include "experiments/io/trials_csv.hpp"
#include "experiments/plots/montecarlo.hpp"
#include "experiments/studies/montecarlo/robust_design.hpp"
#include "experiments/studies/montecarlo/study.hpp"
#include "experiments/studies/montecarlo/summary.hpp"
#include "experiments/studies/stopwatch.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

std::string study_fingerprint(const TomlTable& root, std::uint64_t seed,
                              const std::vector<std::string>& columns) {
  nlohmann::json j;
  j["pkmlab_version"] = pkmlab_version();
  j["config_text"] = std::string(root.source_text());
  if (root.files().size() > 1) {  // a composed configuration: every file of its chain
    nlohmann::json files = nlohmann::json::array();
    for (const TomlTable::File& f : root.files()) files.push_back(f.text);
    j["config_files"] = std::move(files);
  }
  j["seed"] = seed;
  j["columns"] = columns;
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

int replay_trial(Study& study, std::uint64_t seed, std::int64_t k, const fs::path& dir,
                 const MonteCarloOptions& opt, const TomlTable& root,
                 const std::string& command_line) {
  // The replay's own set: dir/replay/trial_K, whole, with its run.json.
  const fs::path out = dir / "replay" / ("trial_" + std::to_string(k));
  OutputSession session(out.string(), "montecarlo-replay", command_line);
  const TrialDraw d = study.draw(seed, k);
  std::string drawn;
  const ParameterSpecs& specs = d.parameters.specs();
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (specs[i].draw != DrawMode::None)
      drawn += fmt::format("{} {:.6g}{}{}, ", specs[i].vary_key, d.parameters.at(i),
                           specs[i].unit.empty() ? "" : " ", specs[i].unit);
  const TaskVector& x0 = d.initial_offset;
  fmt::print(
      "trial {} (seed {}): {}payload {:.6g} kg (moving-mass error {:+.3f} %), x0 error "
      "[{:.4g}, {:.4g}, {:.4g}] mm{}\n",
      k, seed, drawn, d.payload_kg, d.moving_mass_error_percent, 1e3 * x0(0), 1e3 * x0(1),
      1e3 * x0(2),
      x0.size() > 3
          ? fmt::format(", [{:.4g}, {:.4g}, {:.4g}] mrad", 1e3 * x0(3), 1e3 * x0(4), 1e3 * x0(5))
          : std::string());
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
      write_timeseries_csv((out / (sc.key + (o.ok ? ".csv" : ".failed.csv"))).string(), keep.run,
                           study.machine());
    fmt::print("    row: {}\n", trial_csv_row(d, sc.key, o));
  }
  RunInfo info = run_info(command_line, opt.config, root, seed);
  write_run_info(out.string(), info,
                 {{"study", study.config().name},
                  {"trial", k},
                  {"trials", study.config().trials},
                  {"seed_note", "trial k draws from counter streams keyed by (seed, k) alone"}});
  session.commit();
  fmt::print("wrote {}/\n", out.string());
  return 0;
}

// `communicating` turns true before the first collective call: errors before it are the same on
// every rank (the configuration), errors after it may be one rank's alone.
int run(ProcessGroup& group, const MonteCarloOptions& opt, const std::string& command_line,
        Progress& progress, bool& communicating) {
  // Configuration: every rank reads and validates the same file (symmetric errors).
  const TomlTable root = TomlTable::load(opt.config);
  StudyConfig cfg = read_study_config(root);
  if (opt.trials) {
    if (*opt.trials < 1 || *opt.trials > limits::kMaxTrials)
      throw Error(fmt::format("--trials {}: must lie in [1, {}]", *opt.trials, limits::kMaxTrials));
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
  const fs::path dir = default_output(opt.out_dir, machine_type_of(root),
                                      (fs::path("montecarlo") / cfg.name).string());
  RunnerOptions ro;
  ro.jobs = jobs;

  if (opt.replay) {
    if (*opt.replay < 0 || *opt.replay >= N)
      throw Error(fmt::format("--replay {}: the study has trials 0 to {} (--trials {})",
                              *opt.replay, N - 1, N));
    if (opt.bench)
      throw Error("--replay writes the trial's files, --bench writes nothing: give one");
    if (opt.resume) throw Error("--replay and --resume: give one");
  }
  communicating = true;
  if (opt.replay)
    return group.is_root() ? replay_trial(study, seed, *opt.replay, dir, opt, root, command_line)
                           : 0;

  const bool is_root = group.is_root();
  if (opt.bench) {
    if (is_root) progress.start(0, N);
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    run_trials(
        group, 0, N, ro, [&](int w, std::int64_t k) { return study.csv_rows(w, seed, k); },
        [](std::int64_t, std::string&&) {}, [&](std::int64_t d) { progress.update(d); });
    const Timing t{
        N,           cfg.controllers.size(), seconds_since(t0), group.sum(cpu_seconds() - c0), jobs,
        group.size()};
    if (is_root) progress.finish(N);
    if (is_root) print_timing("bench", t);
    return 0;
  }

  // The root prepares trials.csv: fresh, or the valid prefix of an earlier run (--resume).
  const fs::path csv = dir / "trials.csv";
  std::int64_t first = 0;
  std::string problem;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(nullptr, &std::fclose);
  std::optional<OutputLock> lock;  // the root's, for the whole run: one writer per study folder
  std::size_t resume_bytes = 0;    // the valid prefix of a resumed trials.csv
  if (group.is_root()) {
    try {
      lock.emplace(dir.string(), "montecarlo", command_line);
      recover_output_set(dir.string(), "montecarlo");
      const std::string fp = study_fingerprint(root, seed, study.csv_columns());
      const fs::path fp_file = dir / "study.json";
      if (opt.resume && fs::exists(csv)) {
        const std::optional<std::string> old =
            fs::exists(fp_file) ? std::optional<std::string>(read_text_file(fp_file))
                                : std::nullopt;
        if (!old || nlohmann::json::parse(*old).dump() != nlohmann::json::parse(fp).dump())
          throw Error(dir.string() +
                      ": --resume: trials.csv was written by another study file, seed or pkmlab "
                      "version (study.json differs); run without --resume to start afresh");
        std::vector<std::string> keys;
        for (const StudyController& c : cfg.controllers) keys.push_back(c.key);
        // Every kept row must be the draw this study makes for its (seed, trial): a row copied
        // from a study of another seed or configuration is refused, not resumed.
        std::int64_t drawn_for = -1;
        std::vector<std::string> expected;
        const auto same_draw = [&](std::int64_t k, std::size_t line,
                                   const std::vector<std::string>& cells) {
          if (k != drawn_for) {
            expected = trial_csv_draw_cells(study.draw(seed, k));
            drawn_for = k;
          }
          for (std::size_t i = 0; i < expected.size(); ++i)
            if (6 + i >= cells.size() || cells[6 + i] != expected[i])
              throw Error(fmt::format(
                  "{}:{}: trial {}'s '{}' is {}, but this study (seed {}) draws {} for it: the "
                  "row is not this study's; run without --resume to start afresh",
                  csv.string(), line, k, study.csv_columns()[6 + i],
                  6 + i < cells.size() ? cells[6 + i] : "missing", seed, expected[i]));
        };
        const TrialsCsvPrefix p = scan_trials_csv(csv, study.csv_columns(), keys, same_draw);
        resume_bytes = p.bytes;
        if (p.trials > N)
          throw Error(
              fmt::format("{}: holds {} trials, more than the {} asked for: run with "
                          "--trials {} or without --resume",
                          csv.string(), p.trials, N, p.trials));
        first = p.trials;
        if (p.bytes == 0) write_text_atomic(csv.string(), trial_csv_header(study.csv_columns()));
        if (first > 0) fmt::print("resuming {}: {} of {} trials done\n", csv.string(), first, N);
      } else {
        write_json_atomic(fp_file.string(), nlohmann::json::parse(fp));
        write_text_atomic(csv.string(), trial_csv_header(study.csv_columns()));
      }
      // What this run will write anew: an earlier run's summary must not outlive its trials.
      // The manifest first: a reader who finds no run.json knows the set is not complete.
      for (const char* f :
           {"run.json", "summary.json", "summary.md", "robust_design.json", "timing.json",
            "convergence.json", "convergence.md", "emax_distribution.png", "emax_distribution.pdf",
            "emax_vs_mass_error.png", "emax_vs_mass_error.pdf"}) {
        std::error_code ec;
        fs::remove(dir / f, ec);
      }
      // Appended to, never through a link (a trials.csv planted as a link to another file is
      // refused), and cut back to the valid prefix through the same descriptor.
      const int fd = open_own_regular_file(csv.string(), O_WRONLY, "trials file");
      if (resume_bytes > 0 && ::ftruncate(fd, static_cast<off_t>(resume_bytes)) != 0) {
        const int err = errno;
        ::close(fd);
        throw Error("cannot cut '" + csv.string() + "' to its valid prefix: " + os_reason(err));
      }
      std::FILE* f = ::lseek(fd, 0, SEEK_END) < 0 ? nullptr : ::fdopen(fd, "ab");
      if (f == nullptr) {
        ::close(fd);
        throw Error("cannot open '" + csv.string() + "' for appending");
      }
      out.reset(f);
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
  if (is_root) progress.start(first, N);
  const auto t0 = Clock::now();
  const double c0 = cpu_seconds();
  run_trials(
      group, first, end, ro, [&](int w, std::int64_t k) { return study.csv_rows(w, seed, k); },
      [&](std::int64_t, std::string&& rows) {
        if (std::fwrite(rows.data(), 1, rows.size(), out.get()) != rows.size() ||
            std::fflush(out.get()) != 0)
          throw Error("cannot write '" + csv.string() + "'");
      },
      [&](std::int64_t d) { progress.update(d); });
  const Timing timing{
      end - first, cfg.controllers.size(), seconds_since(t0), group.sum(cpu_seconds() - c0), jobs,
      group.size()};
  if (is_root) progress.finish(end - first);
  if (is_root) {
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

  // The summary, figures and manifest appear together, run.json last.
  StagedOutputs staged;
  Summary s = summarise(study, seed, N, csv);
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
  if (end > first) write_json_atomic((dir / "timing.json").string(), timing_json(timing));
  if (opt.convergence_trials) {
    // The first trials' loops again at the tighter tolerance, on this process's first worker.
    const ConvergenceLimits limits;
    std::vector<ConvergenceRow> rows;
    for (std::int64_t k = 0; k < std::min(N, *opt.convergence_trials); ++k) {
      const TrialDraw d = study.draw(seed, k);
      for (std::size_t c = 0; c < cfg.controllers.size(); ++c)
        rows.push_back({cfg.controllers[c].key, std::to_string(k), nlohmann::json{{"trial", k}},
                        study.check_convergence(0, c, d, limits)});
    }
    write_json_atomic((dir / "convergence.json").string(), convergence_rows_json(rows));
    write_text_atomic((dir / "convergence.md").string(),
                      convergence_markdown(rows, "trial", cfg.sim.sim, limits));
  }
  RunInfo info = run_info(command_line, opt.config, root, seed);
  write_run_info(dir.string(), info,
                 {{"study", cfg.name},
                  {"trials", N},
                  {"figures", figures},
                  {"seed_note", "trial k draws from counter streams keyed by (seed, k) alone"}});
  staged.commit_set(dir.string(), "montecarlo", {csv.string(), (dir / "study.json").string()});
  fmt::print("wrote {}/: trials.csv, summary.json, summary.md{}{}{}, run.json\n", dir.string(),
             robust ? ", robust_design.json" : "",
             opt.convergence_trials ? ", convergence.json, convergence.md" : "",
             figures.empty() ? "" : ", emax_distribution.{png,pdf}, emax_vs_mass_error.{png,pdf}");
  return 0;
}

}  // namespace

int run_montecarlo_study(const MonteCarloOptions& opt, const std::string& command_line,
                         Progress& progress) {
  ProcessGroup group;
  bool communicating = false;
  if (group.size() == 1) return run(group, opt, command_line, progress, communicating);
  // Several ranks: an error of the set-up is the same on every rank and reported by the root;
  // a later failure on one rank would leave the others waiting, so it ends them all.
  try {
    return run(group, opt, command_line, progress, communicating);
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
