# experiments: configuration in, results out; the `pkmlab` command line.
add_library(pkm_experiments STATIC
  config.cpp
  io.cpp
  cmd_kinematics.cpp
  cmd_inverse_dynamics.cpp
  cmd_report.cpp
)
target_link_libraries(pkm_experiments PUBLIC pkm_solvers pkm_core tomlplusplus::tomlplusplus
                                             nlohmann_json::nlohmann_json fmt::fmt)
set_source_files_properties(io.cpp PROPERTIES COMPILE_DEFINITIONS PKMLAB_GIT_HASH="${PKMLAB_GIT_HASH}")
pkmlab_warnings(pkm_experiments)

add_executable(pkmlab main.cpp)
target_link_libraries(pkmlab PRIVATE pkm_experiments CLI11::CLI11)
pkmlab_warnings(pkmlab)
