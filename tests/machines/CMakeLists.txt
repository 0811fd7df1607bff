# The generic machine tests: every machine of core/machines/registry.hpp, unchanged
# (`ctest -R machines`). Each machine's own tests live in machines/<name>/.
# The registered machines include the test-only gantry (tests/gantry/), registered here through
# the public call alone.
pkmlab_add_test(test_machines
                SOURCES test_machine_kinematics.cpp test_machine_dynamics.cpp
                        test_machine_parameters.cpp test_group_differences.cpp
                        ${PROJECT_SOURCE_DIR}/tests/gantry/register_gantry.cpp
                LIBS pkm_core pkm_test_gantry PREFIX "machines.")
add_subdirectory(prc3)
add_subdirectory(hexapod)
