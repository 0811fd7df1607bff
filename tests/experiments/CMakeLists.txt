pkmlab_add_test(test_experiments SOURCES test_config.cpp test_io.cpp LIBS pkm_experiments)
