# The test-only gantry and controller as a pkmlab user's project: built against an installed
# pkmlab alone (find_package), from a copy of tests/gantry/ and tests/controllers/'s controller
# header (tests/downstream/run_downstream.cmake copies them to TREE and runs gantry_runs.sh with
# the program). Nothing in the installed tree names them.
cmake_minimum_required(VERSION 3.25)
project(pkmlab_gantry_downstream LANGUAGES C CXX)
find_package(pkmlab 0.1 REQUIRED)
if(NOT DEFINED TREE)
  message(FATAL_ERROR "TREE: the folder holding tests/gantry and tests/controllers")
endif()
add_executable(pkmlab_gantry ${TREE}/tests/gantry/gantry.cpp ${TREE}/tests/gantry/pkmlab_gantry.cpp)
target_include_directories(pkmlab_gantry PRIVATE ${TREE})
target_link_libraries(pkmlab_gantry PRIVATE pkmlab::cli)

# The generic machine tests and the controller contract test, from a copy of their sources,
# against the installed tree alone: the gantry and the test-only controller are registered by
# this binary (register_gantry.cpp, the contract test's own registration) and tested there as any
# registered machine and controller (run_downstream.cmake runs their cases).
find_package(GTest 1.12 REQUIRED)
add_executable(gantry_generic_tests
  ${TREE}/tests/machines/test_machine_kinematics.cpp
  ${TREE}/tests/machines/test_machine_dynamics.cpp
  ${TREE}/tests/machines/test_machine_parameters.cpp
  ${TREE}/tests/controllers/test_controller_contract.cpp
  ${TREE}/tests/gantry/gantry.cpp
  ${TREE}/tests/gantry/register_gantry.cpp)
target_include_directories(gantry_generic_tests PRIVATE ${TREE})
target_link_libraries(gantry_generic_tests PRIVATE pkmlab::experiments GTest::gtest_main)
