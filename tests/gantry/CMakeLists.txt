# A test-only machine (a Cartesian gantry) added through the public registration call alone:
# nothing in core/, solvers/ or experiments/ names it. Its library serves the tests' binaries
# that register it (the generic machine tests, the controller contract test); the same sources
# build a pkmlab program with it registered against the installed tree (below).
add_library(pkm_test_gantry STATIC gantry.cpp)
target_link_libraries(pkm_test_gantry PUBLIC pkm_core)
pkmlab_warnings(pkm_test_gantry)

# pkmlab with the gantry and the test-only controller registered (pkmlab_gantry.cpp), simulate
# and table2 on them: built against the installed tree alone, as a user's own program is, by the
# install level's downstream test (tests/gantry/project, tests/downstream/run_downstream.cmake).
