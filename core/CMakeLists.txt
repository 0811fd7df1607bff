# core: the machines and their mathematics. Eigen only; no files, no solvers, no printing.
# Generic interfaces at the top (machine, plant, sensor, control, trajectory); one folder per
# machine under machines/, each with its CMakeLists.txt adding its sources (every folder there that
# has one is added) and its line in machines/registry.cpp.
add_library(pkm_core STATIC
  errors.cpp
  machine.cpp
  task_space.cpp
  control.cpp
  machines/registry.cpp
  machines/leg_kinematics.cpp
  trajectories/point_to_point.cpp
  trajectories/circle.cpp
  trajectories/fourier.cpp
  trajectories/workspace_check.cpp
  analysis/metrics.cpp
  analysis/lyapunov.cpp
  analysis/poles.cpp
  analysis/stability.cpp
  analysis/identification.cpp
  controllers/idc.cpp
  controllers/ridc.cpp
  controllers/pbrc.cpp
  controllers/pd_gravity.cpp
  effects/actuator_chain.cpp
  effects/plant_effects.cpp
  controllers/adaptive.cpp
)
file(GLOB _machine_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/machines/*/CMakeLists.txt)
foreach(_list IN LISTS _machine_lists)
  get_filename_component(_dir ${_list} DIRECTORY)
  add_subdirectory(${_dir})
endforeach()
# Headers as #include "core/..." from the source tree, and from include/pkmlab once installed.
target_include_directories(pkm_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                           $<INSTALL_INTERFACE:include/pkmlab>)
target_link_libraries(pkm_core PUBLIC Eigen3::Eigen)
target_compile_features(pkm_core PUBLIC cxx_std_20)
pkmlab_warnings(pkm_core)
