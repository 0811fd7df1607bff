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
