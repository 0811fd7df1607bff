# The generic machine tests: every machine of core/machines/registry.hpp, unchanged
# (`ctest -R machines`). Each machine's own tests live in machines/<name>/.
pkmlab_add_test(test_machines
                SOURCES test_machine_kinematics.cpp test_machine_dynamics.cpp
                        test_machine_parameters.cpp
                LIBS pkm_core PREFIX "machines.")
add_subdirectory(prc3)
