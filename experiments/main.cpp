// pkmlab: the command line. CLI11 is included here only (it is slow to compile).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "core/errors.hpp"
#include "experiments/commands.hpp"
#include "experiments/io.hpp"

int main(int argc, char** argv) {
  using namespace pkmlab;
  CLI::App app{"pkmlab: dynamics and robust control of the 3-PRC translational PKM (Li & Xu 2009)",
               "pkmlab"};
  app.set_version_flag("--version", std::string(pkmlab_version()));
  app.require_subcommand(1);

  KinematicsOptions kin;
  auto* kin_cmd = app.add_subcommand(
      "kinematics",
      "Inverse kinematics of a point (--point), forward kinematics of joint values "
      "(--joints), or IK along the paper's trajectory Eq. 21 (--trajectory)");
  kin_cmd->add_option("--config", kin.config, "Machine file (TOML)")->capture_default_str();
  kin_cmd->add_option("--point", kin.point, "Platform position x y z (m)")->expected(3);
  kin_cmd->add_option("--joints", kin.joints, "Slider displacements d1 d2 d3 (m)")->expected(3);
  kin_cmd->add_option("--guess", kin.guess, "Forward-kinematics start x y z (m); default home")
      ->expected(3);
  kin_cmd->add_flag("--trajectory", kin.trajectory, "IK along Eq. 21, written to --out");
  kin_cmd->add_option("--rate", kin.rate_hz, "Samples per second along the trajectory")
      ->capture_default_str();
  kin_cmd->add_option("--out", kin.out, "CSV output of --trajectory")->capture_default_str();

  InverseDynamicsOptions id;
  double w = 0.58;
  auto* id_cmd = app.add_subcommand(
      "inverse-dynamics",
      "Actuator forces along Eq. 21 for the rigid-body prototype and the simplified model");
  id_cmd->add_option("--config", id.config, "Machine file (TOML)")->capture_default_str();
  auto* w_opt = id_cmd->add_option("--w", w,
                                   "Mass distribution factor w of the simplified model "
                                   "(default: model.mass_factor_w of the config, 0.58)");
  id_cmd->add_option("--rate", id.rate_hz, "Samples per second")->capture_default_str();
  id_cmd->add_option("--out", id.out, "CSV output")->capture_default_str();

  SimulateOptions simo;
  double sim_factor = 0.8;
  std::string sim_plant;
  auto* sim_cmd = app.add_subcommand(
      "simulate",
      "One closed loop (plant + sensors + controller) from a TOML file: time series "
      "(CSV) and Table-2 metrics (JSON)");
  sim_cmd->add_option("--config", simo.config, "Experiment file (TOML)")->capture_default_str();
  sim_cmd->add_option("--out", simo.out_dir, "Output directory (default results/simulate/<stem>)");
  auto* sim_factor_opt = sim_cmd->add_option(
      "--factor", sim_factor, "Controller's masses = true masses x factor (overrides the file)");
  auto* sim_plant_opt =
      sim_cmd->add_option("--plant", sim_plant, "rigid | simplified (overrides the file)");

  Table2Options t2;
  std::string t2_plant;
  auto* t2_cmd =
      app.add_subcommand("table2",
                         "The paper's Table 2: IDC, RIDC(1), RIDC(2), PBRC and a PD baseline under "
                         "parameter error, for each uncertainty factor");
  t2_cmd->add_option("--config", t2.config, "Experiment file (TOML)")->capture_default_str();
  t2_cmd->add_option("--out", t2.out_dir, "Output directory")->capture_default_str();
  auto* t2_plant_opt = t2_cmd->add_option("--plant", t2_plant, "rigid | simplified");

  PlotOptions plo;
  auto* plot_cmd = app.add_subcommand("plot", "Render a figure of the paper from the results");
  plot_cmd->add_option("--figure", plo.figure, "fig9 | fig11 | fig12 | fig14")->required();
  plot_cmd->add_option("--results", plo.results, "Results directory")->capture_default_str();

  auto* bench_cmd = app.add_subcommand(
      "bench",
      "Benchmarks of the closed loop (Google Benchmark); --benchmark_* flags pass through");
  bench_cmd->allow_extras();

  ReportOptions rep;
  auto* rep_cmd = app.add_subcommand("report", "Write REPORT.md from the result files present");
  rep_cmd->add_option("--results", rep.results, "Results directory")->capture_default_str();
  rep_cmd->add_option("--out", rep.out, "Markdown output")->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  const std::string cmdline = command_line(argc, argv);
  try {
    if (*kin_cmd) return run_kinematics(kin, cmdline);
    if (*id_cmd) {
      if (*w_opt) id.w = w;
      return run_inverse_dynamics(id, cmdline);
    }
    if (*rep_cmd) return run_report(rep, cmdline);
    if (*bench_cmd) return run_bench(bench_cmd->remaining());
    if (*sim_cmd) {
      if (*sim_factor_opt) simo.factor = sim_factor;
      if (*sim_plant_opt) simo.plant = sim_plant;
      return run_simulate(simo, cmdline);
    }
    if (*t2_cmd) {
      if (*t2_plant_opt) t2.plant = t2_plant;
      return run_table2(t2, cmdline);
    }
    if (*plot_cmd) return run_plot(plo, cmdline);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pkmlab: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
