# Issue 13: the plant-side effects (core/effects/) and their use by the closed-loop simulator.
# `ctest -R effects\\.` selects them.
pkmlab_add_test(test_effects
                SOURCES test_effects_off.cpp test_friction.cpp test_actuator.cpp
                        test_structural_mode.cpp test_sensing.cpp test_held_chain.cpp
                LIBS pkm_solvers PREFIX effects.)
# With the configuration's plant factory: effects off are the plain plant; one drive model (issue
# 20: the motor side moved out of the rigid body, the stiff limit); the stability verdict on the
# realistic 3-PRC's cases (issue 20, docs/MODEL.md section 5.11).
pkmlab_add_test(test_effects_config SOURCES test_effects_config.cpp test_drive_model.cpp
                LIBS pkm_experiments PREFIX effects.)
pkmlab_add_test(test_stability_cases SOURCES test_stability_cases.cpp
                LIBS pkm_experiments PREFIX effects. LEVEL integration COST 10)
