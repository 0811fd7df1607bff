// pkmlab: the command line (cli.hpp). CLI11 is included here only (it is slow to compile).
#include "experiments/cli/cli.hpp"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "experiments/cli/commands.hpp"
#include "experiments/config/limits.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"

namespace {

// The options most commands share, declared once: --config FILE (its default shown) and the
// output, --out or --results.
void with_config(CLI::App* cmd, std::string& config, const char* what) {
  cmd->add_option("--config", config, what)->capture_default_str();
}
void with_output(CLI::App* cmd, const char* flag, std::string& out, const std::string& what) {
  auto* o = cmd->add_option(flag, out, what);
  if (!out.empty()) o->capture_default_str();
}

// A subcommand that begins with its --config; the second form adds the output option next.
CLI::App* command(CLI::App& app, const char* name, const char* description, std::string& config,
                  const char* config_help) {
  CLI::App* cmd = app.add_subcommand(name, description);
  with_config(cmd, config, config_help);
  return cmd;
}
CLI::App* command(CLI::App& app, const char* name, const char* description, std::string& config,
                  const char* config_help, const char* out_flag, std::string& out,
                  const std::string& out_help) {
  CLI::App* cmd = command(app, name, description, config, config_help);
  with_output(cmd, out_flag, out, out_help);
  return cmd;
}

}  // namespace

int pkmlab::cli_main(int argc, char** argv) {
  using namespace pkmlab;
  CLI::App app{"pkmlab: dynamics and robust control of the 3-PRC translational PKM (Li & Xu 2009)",
               "pkmlab"};
  app.set_version_flag("--version", std::string(pkmlab_version()));
  app.require_subcommand(1);

  KinematicsOptions kin;
  auto* kin_cmd =
      command(app, "kinematics",
              "Inverse kinematics of a point (--point), forward kinematics of joint values "
              "(--joints), or IK along the paper's trajectory Eq. 21 (--trajectory)",
              kin.config, "Machine file (TOML)");
  kin_cmd
      ->add_option("--point", kin.point,
                   "Platform pose x y z (m), then roll pitch yaw (deg) on a machine with "
                   "orientation")
      ->expected(3, 6);
  kin_cmd
      ->add_option("--joints", kin.joints,
                   "The actuated joints' values q1..qn in their units (the 3-PRC's slider "
                   "displacements d1 d2 d3 in m)")
      ->expected(1, 6);
  kin_cmd
      ->add_option("--guess", kin.guess,
                   "Forward-kinematics start, a pose as --point gives it; default home")
      ->expected(3, 6);
  kin_cmd->add_flag("--trajectory", kin.trajectory, "IK along Eq. 21, written to --out");
  kin_cmd->add_option("--rate", kin.rate_hz, "Samples per second along the trajectory")
      ->capture_default_str();
  with_output(kin_cmd, "--out", kin.out,
              default_output_help("CSV output of --trajectory", KinematicsOptions::kDefaultLeaf));

  InverseDynamicsOptions id;
  double w = 0.58;
  auto* id_cmd =
      command(app, "inverse-dynamics",
              "Actuator forces along Eq. 21 for the rigid-body prototype and the simplified model",
              id.config, "Machine file (TOML)");
  auto* w_opt = id_cmd->add_option("--w", w,
                                   "Mass distribution factor w of the simplified model "
                                   "(default: model.mass_factor_w of the config, 0.58)");
  id_cmd->add_option("--rate", id.rate_hz, "Samples per second")->capture_default_str();
  with_output(id_cmd, "--out", id.out,
              default_output_help("CSV output", InverseDynamicsOptions::kDefaultLeaf));

  SimulateOptions simo;
  double sim_factor = 0.8;
  std::string sim_plant;
  auto* sim_cmd =
      command(app, "simulate",
              "One closed loop (plant + sensors + controller) from a TOML file: time series "
              "(CSV) and Table-2 metrics (JSON)",
              simo.config, "Experiment file (TOML)", "--out", simo.out_dir,
              "Output directory (default results/<machine>/simulate/<stem>)");
  auto* sim_factor_opt = sim_cmd->add_option(
      "--factor", sim_factor, "Controller's masses = true masses x factor (overrides the file)");
  auto* sim_plant_opt = sim_cmd->add_option("--plant", sim_plant,
                                            "rigid | simplified | simbody (overrides the file)");

  Table2Options t2;
  std::string t2_plant;
  auto* t2_cmd = command(app, "table2",
                         "The paper's Table 2: IDC, RIDC(1), RIDC(2), PBRC and a PD baseline under "
                         "parameter error, for each uncertainty factor",
                         t2.config, "Experiment file (TOML)", "--out", t2.out_dir,
                         default_output_help("Output directory", Table2Options::kDefaultLeaf));
  auto* t2_plant_opt = t2_cmd->add_option("--plant", t2_plant, "rigid | simplified | simbody");
  t2_cmd->add_flag("--convergence", t2.convergence,
                   "Run every row again at rtol and atol / 10 and report each metric's change "
                   "(convergence.md, convergence.json)");

  PlotOptions plo;
  auto* plot_cmd = app.add_subcommand("plot", "Render a figure of the paper from the results");
  plot_cmd
      ->add_option("--figure", plo.figure,
                   "fig9 | fig11 | fig12 | fig14 | delta_idc | delta_ridc | delta_pbrc | delta_pd")
      ->required();
  with_output(plot_cmd, "--results", plo.results,
              "The machine's results directory (default results/<the figure's machine>)");

  CrosscheckOptions cc;
  auto* cc_cmd = command(
      app, "crosscheck",
      "Our rigid-body prototype against a Simbody multibody model of the machine: forces along "
      "Eq. 21, static forces, open-loop forward dynamics, energy",
      cc.config, "Machine file (TOML)", "--out", cc.out_dir,
      default_output_help("Output directory", CrosscheckOptions::kDefaultLeaf));
  cc_cmd->add_option("--rate", cc.rate_hz, "Samples per second")->capture_default_str();
  cc_cmd->add_option("--duration", cc.forward_duration_s, "Open-loop forward run (s)")
      ->capture_default_str();

  auto* bench_cmd = app.add_subcommand(
      "bench",
      "Benchmarks of the closed loop (Google Benchmark); --benchmark_* flags pass through");
  bench_cmd->allow_extras();

  MonteCarloOptions mco;
  // Integers are read as text and parsed here: a number that does not fit is refused, never
  // clamped.
  std::string mc_trials, mc_seed, mc_replay, mc_stop, mc_jobs, mc_conv;
  auto* mc_cmd = command(
      app, "montecarlo",
      "Monte-Carlo study of the closed loops (uncertain masses, payload, ...): trials.csv, "
      "summary, figures; threads (--jobs) and MPI ranks (mpirun -np R pkmlab montecarlo ...)",
      mco.config, "Study file (TOML)");
  auto* mc_trials_opt =
      mc_cmd->add_option("--trials", mc_trials, "Number of trials (overrides study.trials)");
  auto* mc_seed_opt = mc_cmd->add_option("--seed", mc_seed, "Study seed (overrides study.seed)");
  auto* mc_jobs_opt =
      mc_cmd->add_option("--jobs,-j", mc_jobs, "Worker threads per process (default: all cores)");
  mc_cmd->add_flag("--resume", mco.resume, "Skip the trials already complete in trials.csv");
  with_output(mc_cmd, "--out", mco.out_dir,
              "Output directory (default results/<machine>/montecarlo/<study>)");
  mc_cmd->add_flag("--bench", mco.bench, "Time the trials (trials/s per core); write nothing");
  auto* mc_replay_opt = mc_cmd->add_option("--replay", mc_replay,
                                           "Run trial K alone: print it, write its time series");
  mc_cmd->add_flag("--no-robust-design", mco.no_robust_design, "Skip [robust_design]");
  mc_cmd->add_flag("--no-figures", mco.no_figures, "Write no figures");
  auto* mc_conv_opt = mc_cmd->add_option(
      "--convergence", mc_conv,
      "Run the first N trials' loops again at rtol and atol / 10 and report each metric's change "
      "(convergence.md, convergence.json)");
  auto* mc_stop_opt = mc_cmd->add_option("--stop-after-trials", mc_stop, "")->group("");  // tests

  OptimiseGainsOptions ogo;
  auto* og_cmd = app.add_subcommand(
      "optimise-gains",
      "A controller's gains by NLopt (closed-loop runs) under the bandwidth and force limits");
  og_cmd->add_option("--controller", ogo.controller, "A problem of optimise_gains.controllers")
      ->required();
  with_config(og_cmd, ogo.config, "Experiment file (TOML)");
  with_output(og_cmd, "--results", ogo.results, "Results directory (default results/<machine>)");

  DrawOptions dro;
  auto* draw_cmd = command(
      app, "draw",
      "The machine in 3-D (guides, actuated links, legs, platform, the path) with gnuplot: PNG "
      "and PDF at a pose (home or --point), an animated GIF along its trajectory (--trajectory)",
      dro.config, "Machine file (TOML)");
  draw_cmd
      ->add_option("--point", dro.point,
                   "Platform position x y z (m), at home's orientation; default home")
      ->expected(3);
  draw_cmd->add_flag("--trajectory", dro.trajectory,
                     "Also <type>_trajectory.gif along the machine's trajectory");
  with_output(draw_cmd, "--out", dro.out_dir,
              default_output_help("Output directory", DrawOptions::kDefaultLeaf));

  EffectsOptions efo;
  auto* ef_cmd = command(
      app, "effects",
      "The Table-2 rows on the ideal loop, with each [effects.*] effect alone and with all of "
      "them (the realistic machine), with one figure per effect",
      efo.config, "Experiment file (TOML)", "--out", efo.out_dir,
      default_output_help("Output directory", EffectsOptions::kDefaultLeaf));

  // The study commands: --config and --results each (commands.hpp, study_commands()).
  const std::vector<StudyCommand>& studies = study_commands();
  std::vector<StudyOptions> study_opts(studies.size());
  std::vector<CLI::App*> study_cmds;
  for (std::size_t k = 0; k < studies.size(); ++k) {
    study_opts[k].config = studies[k].config;
    study_cmds.push_back(command(app, studies[k].name, studies[k].description, study_opts[k].config,
                                 studies[k].config_help, "--results", study_opts[k].results,
                                 "Results directory (default results/<machine>)"));
  }

  ConfigOptions cfo;
  auto* cfg_cmd =
      command(app, "config",
              "The configuration as a run reads it: a composed file's merged document (its extends "
              "resolved), or with --files its chain of files",
              cfo.config, "Configuration file (TOML)");
  cfg_cmd->add_flag("--files", cfo.files, "List the chain's files, bases first");

  ReportOptions rep;
  auto* rep_cmd = app.add_subcommand("report", "Write REPORT.md from the result files present");
  with_output(rep_cmd, "--results", rep.results, "Results directory");
  with_output(rep_cmd, "--out", rep.out, "Markdown output");

  install_cleanup_on_signals();  // no temporary file outlives SIGINT or SIGTERM
  // A first argument that is neither an option nor a command: say so and list the commands.
  if (argc > 1 && argv[1][0] != '-') {
    const std::string name = argv[1];
    std::string known;
    bool found = false;
    for (const CLI::App* sc : app.get_subcommands([](CLI::App*) { return true; })) {
      known += (known.empty() ? "" : ", ") + sc->get_name();
      found = found || sc->get_name() == name;
    }
    if (!found) {
      std::fprintf(
          stderr, "pkmlab: error: unknown command '%s'; the commands are: %s (see pkmlab --help)\n",
          name.c_str(), known.c_str());
      return kExitUnknownCommand;
    }
  }
  CLI11_PARSE(app, argc, argv);
  const std::string cmdline = command_line(argc, argv);
  try {
    if (*kin_cmd) return run_kinematics(kin, cmdline);
    if (*id_cmd) {
      if (*w_opt) id.w = w;
      return run_inverse_dynamics(id, cmdline);
    }
    if (*rep_cmd) return run_report(rep, cmdline);
    if (*cfg_cmd) return run_config(cfo, cmdline);
    if (*bench_cmd) return run_bench(bench_cmd->remaining(), cmdline);
    if (*sim_cmd) {
      if (*sim_factor_opt) simo.factor = sim_factor;
      if (*sim_plant_opt) simo.plant = sim_plant;
      return run_simulate(simo, cmdline);
    }
    if (*t2_cmd) {
      if (*t2_plant_opt) t2.plant = t2_plant;
      return run_table2(t2, cmdline);
    }
    if (*mc_cmd) {
      const auto int_of = [](const char* option, const std::string& text, std::int64_t lo,
                             std::int64_t hi) {
        std::int64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
          throw Error(std::string(option) + " " + text + ": not an integer in [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return v;
      };
      constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
      if (*mc_trials_opt) mco.trials = int_of("--trials", mc_trials, 1, limits::kMaxTrials);
      if (*mc_seed_opt) mco.seed = int_of("--seed", mc_seed, 0, kMax);
      if (*mc_jobs_opt) mco.jobs = static_cast<int>(int_of("--jobs", mc_jobs, 1, 4096));
      if (*mc_replay_opt) mco.replay = int_of("--replay", mc_replay, 0, kMax);
      if (*mc_stop_opt) mco.stop_after_trials = int_of("--stop-after-trials", mc_stop, 1, kMax);
      if (*mc_conv_opt)
        mco.convergence_trials = int_of("--convergence", mc_conv, 1, limits::kMaxTrials);
      return run_montecarlo(mco, cmdline);
    }
    if (*plot_cmd) return run_plot(plo, cmdline);
    if (*draw_cmd) return run_draw(dro, cmdline);
    if (*cc_cmd) return run_crosscheck(cc, cmdline);
    if (*og_cmd) return run_optimise_gains(ogo, cmdline);
    for (std::size_t k = 0; k < studies.size(); ++k)
      if (*study_cmds[k]) return run_study(studies[k], study_opts[k], cmdline);
    if (*ef_cmd) return run_effects(efo, cmdline);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pkmlab: error: %s\n", e.what());
    return kExitError;
  }
  return 0;
}
