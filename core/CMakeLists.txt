# core: the machines and their mathematics. Eigen only; no files, no solvers, no printing.
# Generic interfaces at the top (machine, plant, sensor, control, trajectory); one folder per
# machine under machines/ (listed in machines/registry.cpp).
add_library(pkm_core STATIC
  errors.cpp
  machine.cpp
  control.cpp
  machines/registry.cpp
  machines/prc3/geometry.cpp
  machines/prc3/kinematics.cpp
  machines/prc3/simplified_model.cpp
  machines/prc3/rigid_body_model.cpp
  machines/prc3/prc3_machine.cpp
  machines/prc3/drawing.cpp
  machines/delta/geometry.cpp
  machines/delta/kinematics.cpp
  machines/delta/simplified_model.cpp
  machines/delta/rigid_body_model.cpp
  machines/delta/delta_machine.cpp
  machines/delta/drawing.cpp
  trajectories/helix.cpp
  trajectories/delta_d1.cpp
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
# Headers as #include "core/..." from the source tree, and from include/pkmlab once installed.
target_include_directories(pkm_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                           $<INSTALL_INTERFACE:include/pkmlab>)
target_link_libraries(pkm_core PUBLIC Eigen3::Eigen)
target_compile_features(pkm_core PUBLIC cxx_std_20)
pkmlab_warnings(pkm_core)
