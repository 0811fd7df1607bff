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
)
target_link_libraries(pkm_experiments PUBLIC pkm_solvers pkm_core tomlplusplus::tomlplusplus
                                             nlohmann_json::nlohmann_json fmt::fmt
                                      PRIVATE Boost::iostreams Boost::filesystem)
set_source_files_properties(plot.cpp PROPERTIES COMPILE_DEFINITIONS
                            PKMLAB_GNUPLOT="${GNUPLOT_EXECUTABLE}")
set_source_files_properties(io.cpp PROPERTIES COMPILE_DEFINITIONS PKMLAB_GIT_HASH="${PKMLAB_GIT_HASH}")
pkmlab_warnings(pkm_experiments)

add_executable(pkmlab main.cpp bench_closed_loop.cpp)
target_link_libraries(pkmlab PRIVATE pkm_experiments CLI11::CLI11 benchmark::benchmark)
pkmlab_warnings(pkmlab)
