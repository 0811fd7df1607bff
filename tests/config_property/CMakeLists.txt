# Issue 10: a property test of the configuration reader (seeded mutations of the shipped
# configurations through the commands' validate-only path).
pkmlab_add_test(test_config_property SOURCES test_config_property.cpp test_config_syntax.cpp config_readers.cpp LIBS pkm_experiments
                COST 150)
target_compile_definitions(test_config_property
                           PRIVATE PKMLAB_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
