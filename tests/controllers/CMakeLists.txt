pkmlab_add_test(test_controller_contract
                SOURCES test_controller_contract.cpp ${PROJECT_SOURCE_DIR}/tests/gantry/register_gantry.cpp
                LIBS pkm_experiments pkm_test_gantry)
