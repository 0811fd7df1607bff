# pkmlab_add_test(NAME SOURCES... LIBS ... [PREFIX p]): one GoogleTest executable, discovered by
# ctest (test names prefixed by p when given, so that `ctest -R p` selects the executable).
function(pkmlab_add_test name)
  cmake_parse_arguments(T "" "PREFIX" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  pkmlab_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES TEST_PREFIX "${T_PREFIX}"
                       PROPERTIES ENVIRONMENT "PKMLAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# Layout (tests/README.md): support/ holds the shared helpers; machines/ the generic tests every
# registered machine runs, machines/<name>/ each machine's own; then core, solvers, experiments,
# montecarlo, simbody, cli and the golden regression test, one folder per layer.
add_subdirectory(machines)
add_subdirectory(core)
add_subdirectory(solvers)
add_subdirectory(experiments)
add_subdirectory(cli)
add_subdirectory(simbody)
add_subdirectory(montecarlo)
add_subdirectory(regression)
add_subdirectory(delta)
add_subdirectory(draw)        # pictures of the mechanisms (issue 15)
add_subdirectory(python)      # the Python module (pytest)
add_subdirectory(downstream)  # the installed tree and the Debian packages
add_subdirectory(adaptive)
add_subdirectory(effects)
add_subdirectory(config_property)  # issue 10: property test of the configuration reader
