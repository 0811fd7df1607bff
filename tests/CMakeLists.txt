# Test levels (ctest labels; tests/run.sh --quick and the README's "Tests"):
#   unit         the GoogleTest suites of the libraries (the default of pkmlab_add_test)
#   integration  whole closed-loop studies through the configuration: Table 2 on both plants,
#                the realistic machine's stability verdicts (seconds each optimised, tens under
#                the sanitizers)
#   regression   the golden file (tests/regression)
#   cli          the pkmlab command end to end (tests/cli, the montecarlo and crosscheck scripts)
#   fault        the pkmlab command under faults and hostile input (tests/cli, cli.fault.*)
#   python       the Python module (pytest)
#   install      the installed tree and the Debian packages (tests/downstream)
#   sanitize     also on every test of the ASan + UBSan pass: unit and fault, which run the
#                libraries, the configuration property test and the command's fault paths
#                instrumented. The release pass runs every level; the sanitize build registers
#                only these (the others run the same library code as the unit tests, end to end).
function(pkmlab_level_labels out level)
  if(NOT level MATCHES "^(unit|integration|regression|cli|fault|python|install)$")
    message(FATAL_ERROR "pkmlab test level '${level}': one of unit integration regression cli "
                        "fault python install")
  endif()
  set(labels ${level})
  if(level MATCHES "^(unit|fault)$")
    list(APPEND labels sanitize)
  endif()
  set(${out} "${labels}" PARENT_SCOPE)
endfunction()

# pkmlab_registered(LEVEL OUT): whether this build registers tests of LEVEL (the sanitize build
# only those of the sanitize pass).
function(pkmlab_registered level out)
  pkmlab_level_labels(labels ${level})
  if(PKMLAB_SANITIZE AND NOT "sanitize" IN_LIST labels)
    set(${out} FALSE PARENT_SCOPE)
  else()
    set(${out} TRUE PARENT_SCOPE)
  endif()
endfunction()

# `cmake --build --target pkmlab_unit_tests`: the executables of the unit level (tests/run.sh
# --quick).
add_custom_target(pkmlab_unit_tests)

# pkmlab_label(LEVEL TEST...): the labels of LEVEL on tests added with add_test.
function(pkmlab_label level)
  pkmlab_level_labels(labels ${level})
  set_tests_properties(${ARGN} PROPERTIES LABELS "${labels}")
endfunction()

# pkmlab_add_test(NAME SOURCES... LIBS ... [PREFIX p] [LEVEL l] [COST c]): one GoogleTest
# executable, discovered by ctest (test names prefixed by p when given, so that `ctest -R p`
# selects the executable), labelled as LEVEL (default unit). The labels are set by a file ctest
# includes after the discovered list (gtest_discover_tests' PROPERTIES cannot carry a list-valued
# property). COST (seconds under the sanitizers, roughly) makes ctest start the slow ones first,
# so that -j2 does not end with one long test on one core (ctest's own cost data take over after
# a first run).
function(pkmlab_add_test name)
  cmake_parse_arguments(T "" "PREFIX;LEVEL;COST" "SOURCES;LIBS" ${ARGN})
  if(NOT T_COST)
    set(T_COST 0)
  endif()
  if(NOT T_LEVEL)
    set(T_LEVEL unit)
  endif()
  pkmlab_registered(${T_LEVEL} registered)
  if(NOT registered)
    return()
  endif()
  pkmlab_level_labels(labels ${T_LEVEL})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  pkmlab_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES TEST_PREFIX "${T_PREFIX}"
                       TEST_LIST ${name}_TESTS
                       PROPERTIES ENVIRONMENT "PKMLAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(T_LEVEL STREQUAL "unit")
    add_dependencies(pkmlab_unit_tests ${name})
  endif()
  set(label_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${label_file}
       "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${labels}\" COST ${T_COST})\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${label_file})
endfunction()

# Layout (tests/README.md): support/ holds the shared helpers; machines/ the generic tests every
# registered machine runs, machines/<name>/ each machine's own; then core, solvers, experiments,
# montecarlo, simbody, cli and the golden regression test, one folder per layer.
add_subdirectory(gantry)  # a test-only machine, registered by the binaries that test it
add_subdirectory(machines)
add_subdirectory(core)
add_subdirectory(controllers)  # the contract of every registered controller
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
