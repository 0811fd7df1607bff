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
  machines/delta/geometry.cpp
  machines/delta/kinematics.cpp
  machines/delta/simplified_model.cpp
  machines/delta/rigid_body_model.cpp
  machines/delta/delta_machine.cpp
  trajectories/helix.cpp
  trajectories/delta_d1.cpp
  analysis/metrics.cpp
  analysis/lyapunov.cpp
  analysis/poles.cpp
  controllers/idc.cpp
  controllers/ridc.cpp
  controllers/pbrc.cpp
  controllers/pd_gravity.cpp
)
target_include_directories(pkm_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pkm_core PUBLIC Eigen3::Eigen)
target_compile_features(pkm_core PUBLIC cxx_std_20)
pkmlab_warnings(pkm_core)
