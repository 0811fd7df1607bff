pkmlab_add_test(test_solvers
                SOURCES test_cvode_integrator.cpp test_cvode_failures.cpp test_cvode_contract.cpp
                LIBS pkm_solvers)
pkmlab_add_test(test_energy SOURCES test_energy.cpp LIBS pkm_solvers)
pkmlab_add_test(test_closed_loop
                SOURCES test_closed_loop.cpp test_closed_loop_pbrc.cpp
                        test_closed_loop_sampled.cpp test_closed_loop_failures.cpp
                        test_sampled_margin.cpp
                LIBS pkm_solvers)
pkmlab_add_test(test_optimise SOURCES test_optimise.cpp LIBS pkm_solvers)
