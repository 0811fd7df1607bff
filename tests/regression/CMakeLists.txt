# The golden regression test: Table 2 and the w optimisation against the checked-in file
# expected/table2_w.json, which the program generated (PKMLAB_REGENERATE_GOLDEN=1 writes a new
# candidate into this directory of the build; see test_golden.cpp). `ctest -R regression`.
pkmlab_add_test(test_golden SOURCES test_golden.cpp LIBS pkm_experiments PREFIX "regression." LEVEL regression)
