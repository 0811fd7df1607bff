# Issue 13: the plant-side effects (core/effects/) and their use by the closed-loop simulator.
# `ctest -R effects\\.` selects them.
pkmlab_add_test(test_effects
                SOURCES test_effects_off.cpp test_friction.cpp test_actuator.cpp
                        test_structural_mode.cpp test_sensing.cpp
                LIBS pkm_solvers PREFIX effects.)
pkmlab_add_test(test_effects_config SOURCES test_effects_config.cpp LIBS pkm_experiments
                PREFIX effects.)
