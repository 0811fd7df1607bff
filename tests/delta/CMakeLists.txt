# The Delta robot (core/machines/delta/, solvers/simbody/delta/; docs/MODEL.md section 6), its own
# tests (`ctest -R delta`); the generic ones of tests/machines/ run on it too.
pkmlab_add_test(test_delta SOURCES test_delta_kinematics.cpp test_delta_dynamics.cpp
                LIBS pkm_solvers PREFIX "delta.")
# Against the Simbody model (solvers/simbody/delta/).
pkmlab_add_test(test_delta_simbody SOURCES test_delta_simbody.cpp LIBS pkm_simbody PREFIX "delta.")
# Through the registry and the configuration reader (experiments/configs/delta.toml).
pkmlab_add_test(test_delta_config SOURCES test_delta_config.cpp LIBS pkm_experiments
                PREFIX "delta.")
