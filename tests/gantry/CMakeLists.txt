# A test-only machine (a Cartesian gantry) added through the public registration call alone:
# nothing in core/, solvers/ or experiments/ names it. Its library serves the tests' binaries
# that register it (the generic machine tests, the controller contract test) and a pkmlab
# program with it registered (simulate and table2 on it, tests/gantry/CMakeLists.txt).
add_library(pkm_test_gantry STATIC gantry.cpp)
target_link_libraries(pkm_test_gantry PUBLIC pkm_core)
pkmlab_warnings(pkm_test_gantry)

# pkmlab with the gantry and the test-only controller registered; simulate and table2 on them
# (level cli, release pass only). The checks are independent of the program: a loop of known
# linear dynamics (tests/gantry/check_gantry_runs.py).
add_executable(pkmlab_gantry pkmlab_gantry.cpp)
target_link_libraries(pkmlab_gantry PRIVATE pkm_test_gantry pkm_cli pkm_bench_plants)
pkmlab_warnings(pkmlab_gantry)
pkmlab_registered(cli gantry_cli_registered)
if(gantry_cli_registered)
  add_test(NAME cli.gantry.simulate_and_table2
           COMMAND ${CMAKE_COMMAND} -E env PKMLAB=$<TARGET_FILE:pkmlab_gantry>
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/gantry_runs.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.gantry.simulate_and_table2 PROPERTIES TIMEOUT 300)
  pkmlab_label(cli cli.gantry.simulate_and_table2)
endif()
