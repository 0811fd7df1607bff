# The 3-PRC's own tests: its closed forms, its workspace, its two models in detail.
pkmlab_add_test(test_prc3
                SOURCES test_prc3_kinematics.cpp test_prc3_simplified_model.cpp
                        test_prc3_rigid_body_model.cpp
                LIBS pkm_core PREFIX "prc3.")
