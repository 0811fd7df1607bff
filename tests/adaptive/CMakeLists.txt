# Issue 14: adaptive control, identification, the trajectory library, w across the workspace.
pkmlab_add_test(test_adaptive
                SOURCES test_adaptive_controller.cpp test_adaptive_lyapunov.cpp
                LIBS pkm_solvers)
pkmlab_add_test(test_trajectory_library SOURCES test_trajectory_library.cpp LIBS pkm_core)
pkmlab_add_test(test_identification SOURCES test_identification.cpp LIBS pkm_experiments)
pkmlab_add_test(test_base_parameters SOURCES test_base_parameters.cpp LIBS pkm_core)
