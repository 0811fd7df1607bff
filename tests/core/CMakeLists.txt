pkmlab_add_test(test_core
                SOURCES test_controllers.cpp test_ridc.cpp test_controller_bandwidth.cpp
                        test_declared_validation.cpp test_lyapunov.cpp test_metrics.cpp
                        test_trajectories.cpp test_task_space.cpp test_stability.cpp
                LIBS pkm_core)
