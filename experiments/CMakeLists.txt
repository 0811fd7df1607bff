# experiments: configuration in, results out; the `pkmlab` command line. Folders by role:
#   config/   TOML reader, the machine, simulation, controller and study configurations
#   scenario  the one place that assembles a run
#   studies/  Table 2, model validation, w for control, gains, Monte Carlo
#   io/       atomic files, CSV writer and readers, result files of runs
#   plots/    gnuplot figures;  report/  REPORT.md sections;  cli/  the commands;  bench/
add_library(pkm_experiments STATIC
  config/toml.cpp
  config/toml_lists.cpp
  config/toml_compose.cpp
  config/toml_syntax.cpp
  config/limits.cpp
  config/machine.cpp
  config/simulation.cpp
  config/controllers.cpp
  config/study.cpp
  config/effects.cpp
  config/optimisation.cpp
  config/trajectories.cpp
  scenario.cpp
  io/files.cpp
  io/csv_read.cpp
  io/tracking_io.cpp
  io/trials_csv.cpp
  io/guard.cpp
  io/output_set.cpp
  plots/plot.cpp
  plots/validation.cpp
  plots/montecarlo.cpp
  plots/draw.cpp
  studies/table2_paper.cpp
  studies/table2.cpp
  studies/convergence.cpp
  studies/crosscheck.cpp
  studies/validation.cpp
  studies/validation_study.cpp
  studies/gains.cpp
  studies/gains_study.cpp
  studies/w_control.cpp
  studies/adaptive.cpp
  studies/excitation.cpp
  studies/identify.cpp
  studies/identify_base.cpp
  studies/workspace_w.cpp
  studies/workspace_w_analysis.cpp
  studies/workspace_w_config.cpp
  studies/workspace_w_output.cpp
  studies/montecarlo/study.cpp
  studies/montecarlo/summary.cpp
  studies/montecarlo/robust_design.cpp
  studies/montecarlo/run.cpp
  studies/draw.cpp
  studies/effects.cpp
  report/table2.cpp
  report/crosscheck.cpp
  report/validation.cpp
  report/optimisation.cpp
  report/montecarlo.cpp
  report/inverse_dynamics.cpp
  report/machine.cpp
  report/bench.cpp
  report/adaptive.cpp
  report/identification.cpp
  report/workspace.cpp
  report/realistic.cpp
  report/machines.cpp
  report/timings.cpp
  report/report.cpp
  cli/cmd_kinematics.cpp
  cli/cmd_inverse_dynamics.cpp
  cli/cmd_simulate.cpp
  cli/cmd_table2.cpp
  cli/cmd_plot.cpp
  cli/cmd_report.cpp
  cli/cmd_crosscheck.cpp
  cli/cmd_study.cpp
  cli/cmd_config.cpp
  cli/cmd_optimise_gains.cpp
  cli/cmd_montecarlo.cpp
  cli/cmd_draw.cpp
  cli/cmd_effects.cpp
)
target_link_libraries(pkm_experiments PUBLIC pkm_montecarlo)
target_link_libraries(pkm_experiments PUBLIC pkm_simbody pkm_solvers pkm_core
                                             tomlplusplus::tomlplusplus
                                             nlohmann_json::nlohmann_json fmt::fmt
                                      PRIVATE Boost::iostreams Boost::filesystem)
set_source_files_properties(plots/plot.cpp PROPERTIES COMPILE_DEFINITIONS
                            PKMLAB_GNUPLOT="${GNUPLOT_EXECUTABLE}")
set_source_files_properties(config/toml_compose.cpp PROPERTIES COMPILE_DEFINITIONS
                            PKMLAB_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/experiments/configs")
set_source_files_properties(io/files.cpp PROPERTIES COMPILE_DEFINITIONS
                            PKMLAB_GIT_HASH="${PKMLAB_GIT_HASH}")
pkmlab_warnings(pkm_experiments)

# The command line and the benchmarks as an object library (cli/cli.hpp): the pkmlab program, and
# the tests' program with a test-only machine and controller registered (tests/gantry/).
add_library(pkm_cli OBJECT cli/cli.cpp bench/bench_main.cpp bench/bench_closed_loop.cpp
                           bench/bench_montecarlo.cpp bench/bench_realistic.cpp)
target_link_libraries(pkm_cli PUBLIC pkm_experiments CLI11::CLI11 benchmark::benchmark)
pkmlab_warnings(pkm_cli)
# pkm_bench_plants (BM_Table2IdcRun: our plant vs Simbody) registers its benchmarks itself: an
# object library linked by each program (an object library's objects reach only its direct
# dependents).
add_executable(pkmlab cli/main.cpp)
target_link_libraries(pkmlab PRIVATE pkm_cli pkm_bench_plants)
pkmlab_warnings(pkmlab)
