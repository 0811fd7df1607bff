# The hexapod's own tests: its kinematics on SE(3) and its two models against closed forms,
# finite differences on the group and each other.
pkmlab_add_test(test_hexapod
                SOURCES test_hexapod_kinematics.cpp test_hexapod_dynamics.cpp
                LIBS pkm_core PREFIX "hexapod.")
