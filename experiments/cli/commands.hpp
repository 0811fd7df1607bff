// The pkmlab subcommands, as plain functions over option structs (CLI11 lives in main.cpp only).
// Each returns the process exit code; errors are thrown as pkmlab::Error and reported by main.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "experiments/config/toml.hpp"
#include "experiments/studies/montecarlo/run.hpp"

namespace pkmlab {

// "<what> (default results/<machine>/<leaf>)": an output option's help, from the leaf its
// command writes to (each options struct's kDefaultLeaf, said once).
inline std::string default_output_help(std::string_view what, std::string_view leaf) {
  return std::string(what) + " (default results/<machine>/" + std::string(leaf) + ")";
}

// Exit codes of pkmlab (listed in the README).
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;             // bad input or a failure, with the reason
inline constexpr int kExitBenchArguments = 2;    // pkmlab bench: an unknown --benchmark_ flag
inline constexpr int kExitClosedLoopFailed = 3;  // simulate, table2: a loop failed (marked)
inline constexpr int kExitStopped = 4;           // montecarlo --stop-after-trials
inline constexpr int kExitNoFeasiblePoint = 5;   // optimise-gains: every evaluation infeasible
inline constexpr int kExitUnknownCommand = 64;   // not a pkmlab command

struct KinematicsOptions {
  std::string config = "experiments/configs/paper.toml";
  std::vector<double> point;   // x y z (m): inverse kinematics
  std::vector<double> joints;  // d1 d2 d3 (m): forward kinematics
  std::vector<double> guess;   // x y z (m): FK start (default: home)
  bool trajectory = false;     // IK along Eq. 21
  double rate_hz = 1000.0;
  std::string out;  // default results/<machine>/<kDefaultLeaf>
  static constexpr std::string_view kDefaultLeaf = "kinematics/trajectory.csv";
};
int run_kinematics(const KinematicsOptions& opt, const std::string& command_line);

struct InverseDynamicsOptions {
  std::string config = "experiments/configs/paper.toml";
  std::optional<double> w;  // overrides model.mass_factor_w (default 0.58 from the config)
  double rate_hz = 1000.0;
  std::string out;  // default results/<machine>/<kDefaultLeaf>
  static constexpr std::string_view kDefaultLeaf = "model_validation/forces.csv";
};
int run_inverse_dynamics(const InverseDynamicsOptions& opt, const std::string& command_line);

}  // namespace pkmlab

namespace pkmlab {

struct ConfigOptions {
  std::string config = "experiments/configs/paper.toml";
  bool files = false;  // list the chain's files instead of the merged document
};
// Prints the configuration as a run reads it (the merged document of a composed file). Exit 0.
int run_config(const ConfigOptions& opt, const std::string& command_line);

struct ReportOptions {
  std::string results = "results";
  std::string out = "results/REPORT.md";
};
// Assembles REPORT.md from the result files present under `results` (each section from its run).
int run_report(const ReportOptions& opt, const std::string& command_line);

}  // namespace pkmlab

namespace pkmlab {

struct SimulateOptions {
  std::string config = "experiments/configs/simulate_pbrc.toml";
  std::string out_dir;               // default results/<machine>/simulate/<config file stem>
  std::optional<double> factor;      // overrides uncertainty.factor
  std::optional<std::string> plant;  // overrides simulation.plant
};
// Exit 0 on success, 3 when the closed loop failed (its partial output is marked failed).
int run_simulate(const SimulateOptions& opt, const std::string& command_line);

struct Table2Options {
  std::string config = "experiments/configs/table2.toml";
  std::string out_dir;  // default results/<machine>/<kDefaultLeaf>
  static constexpr std::string_view kDefaultLeaf = "table2";
  std::optional<std::string> plant;
  bool convergence = false;  // --convergence (experiments/studies/convergence.hpp)
};
int run_table2(const Table2Options& opt, const std::string& command_line);

struct PlotOptions {
  std::string figure;   // fig9, fig11, fig12, fig14
  std::string results;  // the machine's results folder; default results/<the figure's machine>
};
int run_plot(const PlotOptions& opt, const std::string& command_line);

}  // namespace pkmlab

namespace pkmlab {
// `pkmlab bench`: Google Benchmark's table of the closed loop's costs; extra arguments are
// passed to Google Benchmark (--benchmark_filter, --benchmark_format=json, ...).
int run_bench(std::vector<std::string> args, const std::string& command_line);
}  // namespace pkmlab

namespace pkmlab {
// The studies that read one configuration and write into a results tree (validate-model,
// optimise-w-control, adaptive, identify, workspace-w): one options struct and one runner, the
// study a function (configuration, its file, the results tree, the command line) -> summary.
struct StudyOptions {
  std::string config;   // the command's default, from its StudyCommand
  std::string results;  // each study writes its folders under it; default results/<machine>
};
using StudyFunction = std::string (*)(const TomlTable& root, const std::string& config_file,
                                      const std::string& results, const std::string& command_line);
struct StudyCommand {
  const char* name;         // "adaptive"
  const char* description;  // for --help
  const char* config;       // the default configuration
  const char* config_help;  // "Experiment file (TOML)"
  StudyFunction study;
  // Whether it runs on a machine with orientation in its task space (the hexapod); run_study
  // refuses the configuration's machine.type otherwise.
  bool orientation = true;
};
// The study commands, in the order of --help.
const std::vector<StudyCommand>& study_commands();
// Loads the configuration, runs the study under one output session named after the command,
// commits it, prints the summary. Exit 0.
int run_study(const StudyCommand& command, const StudyOptions& opt,
              const std::string& command_line);

// Model validation (Figs. 4-6): deviations, w* for both criteria (optimisation/w.json), one w
// per leg (optimisation/w_per_leg.json) and the leg centre-of-mass fraction that gives the
// paper's w* (a StudyFunction).
std::string run_validate_model_study(const TomlTable& root, const std::string& config_file,
                                     const std::string& results, const std::string& command_line);

struct OptimiseGainsOptions {
  std::string config = "experiments/configs/optimise_gains.toml";
  std::string controller;  // a problem of optimise_gains.controllers (idc, ridc, pbrc)
  std::string results;     // writes optimisation/gains_<controller>*, figures/; default
                           // results/<machine>
};
// A controller's gains by NLopt under the bandwidth and force constraints. Exit 0.
int run_optimise_gains(const OptimiseGainsOptions& opt, const std::string& command_line);

}  // namespace pkmlab

namespace pkmlab {
// `pkmlab crosscheck` (issue 6): our rigid-body prototype against the Simbody multibody model.
struct CrosscheckOptions {
  std::string config = "experiments/configs/paper.toml";  // the machine and the prototype
  std::string out_dir;  // default results/<machine>/<kDefaultLeaf>
  static constexpr std::string_view kDefaultLeaf = "crosscheck";
  double rate_hz = 1000.0;          // samples along Eq. 21 and of the forward runs
  double forward_duration_s = 2.0;  // open-loop forward dynamics, s
};
// Writes out_dir/{forces,forward,energy}.csv, crosscheck.json, run.json and two figures. Exit 0.
int run_crosscheck(const CrosscheckOptions& opt, const std::string& command_line);
}  // namespace pkmlab

namespace pkmlab {
// `pkmlab draw` (issue 15): the machine of a configuration in 3-D (experiments/studies/draw.hpp).
struct DrawOptions {
  std::string config = "experiments/configs/paper.toml";  // a machine file
  std::vector<double> point;  // x y z (m): the pose; default the machine's home
  bool trajectory = false;    // also an animated GIF along the machine's trajectory
  std::string out_dir;        // default results/<machine>/<kDefaultLeaf>
  static constexpr std::string_view kDefaultLeaf = "draw";
};
// Writes <type>_home.{png,pdf} (or <type>_pose with --point), <type>_trajectory.gif with
// --trajectory, and run.json under out_dir. Exit 0.
int run_draw(const DrawOptions& opt, const std::string& command_line);
}  // namespace pkmlab

namespace pkmlab {
// `pkmlab montecarlo`: experiments/studies/montecarlo/run.hpp (its options).
int run_montecarlo(const MonteCarloOptions& opt, const std::string& command_line);
}  // namespace pkmlab

namespace pkmlab {
// Issue 13: the realistic machine, one effect at a time (experiments/studies/effects.hpp).
struct EffectsOptions {
  std::string config = "experiments/configs/realistic.toml";
  std::string out_dir;  // default results/<machine>/<kDefaultLeaf>
  static constexpr std::string_view kDefaultLeaf = "realistic/effects";
};
// Exit 0, or 3 when a closed loop failed (marked failed in the outputs).
int run_effects(const EffectsOptions& opt, const std::string& command_line);
}  // namespace pkmlab
