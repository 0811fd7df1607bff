pkmlab_add_test(test_experiments SOURCES test_config.cpp test_io.cpp test_plot.cpp LIBS pkm_experiments)
