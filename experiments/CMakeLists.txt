# experiments: configuration in, results out; the `pkmlab` command line.
add_library(pkm_experiments STATIC
  config.cpp
  io.cpp
  cmd_kinematics.cpp
  cmd_inverse_dynamics.cpp
  cmd_report.cpp
  report_table2.cpp
  cmd_simulate.cpp
  cmd_table2.cpp
  cmd_plot.cpp
  csv_read.cpp
  plot.cpp
  sim_config.cpp
  table2_paper.cpp
  tracking_io.cpp
  # The Simbody cross-check (issue 6)
  cmd_crosscheck.cpp
  report_crosscheck.cpp
  # Model validation (Figs. 4-6), w and the gains by NLopt
  model_validation.cpp
  optimise_config.cpp
  gain_optimisation.cpp
  plot_validation.cpp
  cmd_validate_model.cpp
  cmd_optimise.cpp
  report_validation.cpp
  report_optimisation.cpp
  # Monte-Carlo studies (issue 5)
  study_config.cpp
  montecarlo_study.cpp
  cmd_montecarlo.cpp
  plot_montecarlo.cpp
  report_montecarlo.cpp
)
target_link_libraries(pkm_experiments PUBLIC pkm_montecarlo)
target_link_libraries(pkm_experiments PUBLIC pkm_simbody pkm_solvers pkm_core
                                             tomlplusplus::tomlplusplus
                                             nlohmann_json::nlohmann_json fmt::fmt
                                      PRIVATE Boost::iostreams Boost::filesystem)
set_source_files_properties(plot.cpp PROPERTIES COMPILE_DEFINITIONS
                            PKMLAB_GNUPLOT="${GNUPLOT_EXECUTABLE}")
set_source_files_properties(io.cpp PROPERTIES COMPILE_DEFINITIONS PKMLAB_GIT_HASH="${PKMLAB_GIT_HASH}")
pkmlab_warnings(pkm_experiments)

add_executable(pkmlab main.cpp bench_closed_loop.cpp)
target_link_libraries(pkmlab PRIVATE pkm_experiments CLI11::CLI11 benchmark::benchmark
                             pkm_bench_plants)  # BM_Table2IdcRun: our plant vs Simbody
pkmlab_warnings(pkmlab)
