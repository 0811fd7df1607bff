# core: the machine and its mathematics. Eigen only; no files, no solvers, no printing.
add_library(pkm_core STATIC
  errors.cpp
  machine.cpp
  kinematics.cpp
  trajectory.cpp
  simplified_model.cpp
  rigid_body_model.cpp
  metrics.cpp
  lyapunov.cpp
  controllers/idc.cpp
  controllers/ridc.cpp
  controllers/pbrc.cpp
  controllers/pd_gravity.cpp
)
target_include_directories(pkm_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pkm_core PUBLIC Eigen3::Eigen)
target_compile_features(pkm_core PUBLIC cxx_std_20)
pkmlab_warnings(pkm_core)
