# pkmlab_add_test(NAME SOURCES... LIBS ...): one GoogleTest executable, discovered by ctest.
function(pkmlab_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  pkmlab_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                       PROPERTIES ENVIRONMENT "PKMLAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(core)
add_subdirectory(solvers)
add_subdirectory(experiments)
add_subdirectory(cli)
add_subdirectory(simbody)
add_subdirectory(montecarlo)
