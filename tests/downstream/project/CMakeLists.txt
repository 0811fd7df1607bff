# A project of a pkmlab user, built against an installed pkmlab (find_package). The test suite
# configures, builds and runs it against a fresh install (tests/downstream/run_downstream.cmake).
cmake_minimum_required(VERSION 3.25)
project(pkmlab_downstream LANGUAGES C CXX)
find_package(pkmlab 0.1 REQUIRED)
add_executable(closed_loop closed_loop.cpp)
# pkmlab::solvers brings the static CVODE, pkmlab::simbody Simbody and --exclude-libs.
target_link_libraries(closed_loop PRIVATE pkmlab::solvers pkmlab::simbody)
