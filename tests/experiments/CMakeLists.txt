pkmlab_add_test(test_experiments SOURCES test_config.cpp test_io.cpp test_plot.cpp test_tracking_io.cpp
                test_report_bench.cpp
                test_report_machines.cpp
                test_convergence.cpp test_output_set.cpp test_config_compose.cpp
                LIBS pkm_experiments)
pkmlab_add_test(test_validation SOURCES test_validation.cpp test_gain_optimisation.cpp
                test_validation_hexapod.cpp LIBS pkm_experiments)
pkmlab_add_test(test_workspace_w SOURCES test_workspace_w.cpp LIBS pkm_experiments)
