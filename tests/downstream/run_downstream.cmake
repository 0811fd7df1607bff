# cmake -P run_downstream.cmake: the installed tree as a user gets it.
#   -DBUILD=<pkmlab build dir> -DSOURCE=<pkmlab source dir> -DWORK=<scratch dir>
#   -DGENERATOR=<generator> [-DBUILD_TYPE=<type>]
# 1. cmake --install BUILD --prefix WORK/prefix, and the tree's folders checked;
# 2. the downstream project (project/) configured against WORK/prefix alone, built and run;
# 3. the test-only gantry's program (tests/gantry/project) built the same way, simulate and
#    table2 run on it;
# 4. the installed program run with an installed configuration.
include(${CMAKE_CURRENT_LIST_DIR}/step.cmake)

file(REMOVE_RECURSE ${WORK})
set(P ${WORK}/prefix)
step(${CMAKE_COMMAND} --install ${BUILD} --prefix ${P})
foreach(f bin/pkmlab include/pkmlab/core/machine.hpp include/pkmlab/solvers/closed_loop.hpp
          include/pkmlab/experiments/scenario.hpp lib/libpkm_core.a lib/libpkm_solvers.a
          lib/cmake/pkmlab/pkmlabConfig.cmake lib/cmake/pkmlab/pkmlabConfigVersion.cmake
          lib/cmake/pkmlab/pkmlabTargets.cmake share/pkmlab/configs/paper.toml
          share/pkmlab/configs/delta.toml share/doc/pkmlab/README.md share/doc/pkmlab/MODEL.md)
  if(NOT EXISTS ${P}/${f})
    message(FATAL_ERROR "the installed tree has no ${f}")
  endif()
endforeach()

step(${CMAKE_COMMAND} -S ${SOURCE}/tests/downstream/project -B ${WORK}/build -G ${GENERATOR}
     -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_PREFIX_PATH=${P})
step(${CMAKE_COMMAND} --build ${WORK}/build)
step(${WORK}/build/closed_loop)
message(STATUS "${step_output}")
if(NOT step_output MATCHES "IDC on the simbody plant")
  message(FATAL_ERROR "closed_loop printed no Simbody result")
endif()

# The test-only gantry and controller, a user's machine and controller: their program built from
# a copy of their sources (no pkmlab source tree on its include path) against the installed tree
# alone, then simulate and table2 on them, checked against the closed forms of gantry_runs.sh.
# Then the generic machine tests and the controller contract test (copies of their sources and of
# tests/support/), built the same way, run on the gantry and the test-only controller.
set(G ${WORK}/gantry)
file(MAKE_DIRECTORY ${G}/tree/tests)
foreach(d gantry controllers machines support)
  file(COPY ${SOURCE}/tests/${d} DESTINATION ${G}/tree/tests PATTERN "CMakeLists.txt" EXCLUDE)
endforeach()
step(${CMAKE_COMMAND} -S ${SOURCE}/tests/gantry/project -B ${G}/build -G ${GENERATOR}
     -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_PREFIX_PATH=${P} -DTREE=${G}/tree)
step(${CMAKE_COMMAND} --build ${G}/build)
step(${CMAKE_COMMAND} -E chdir ${SOURCE} ${CMAKE_COMMAND} -E env PKMLAB=${G}/build/pkmlab_gantry
     bash ${SOURCE}/tests/gantry/gantry_runs.sh)
# Every generic case of the gantry, every contract case of the test-only controller or on the
# gantry, and the registry's refusals; each must have run (a filter that matched nothing passes).
step(${G}/build/gantry_generic_tests
     --gtest_filter=*gantry*:*test_pd*:ControllerRegistry.* --gtest_brief=1)
foreach(suite MachineKinematics MachineDynamics MachineParameters ControllerContract)
  step(${G}/build/gantry_generic_tests --gtest_list_tests
       --gtest_filter=Registered/${suite}.*/*gantry*)
  if(NOT step_output MATCHES "gantry")
    message(FATAL_ERROR "the downstream ${suite} has no case on the gantry:\n${step_output}")
  endif()
endforeach()

step(${P}/bin/pkmlab --help)
step(${P}/bin/pkmlab kinematics --config ${P}/share/pkmlab/configs/delta.toml --point 0 0 -1)
message(STATUS "${step_output}")
# A shipped configuration copied elsewhere keeps its parts: the installed program finds them in
# its own share/pkmlab/configs (not in the source tree it was built from).
file(COPY ${P}/share/pkmlab/configs/table2.toml DESTINATION ${WORK}/copied)
step(${P}/bin/pkmlab config --config ${WORK}/copied/table2.toml --files)
if(NOT step_output MATCHES "${P}/share/pkmlab/configs/parts/controllers.toml")
  message(FATAL_ERROR "the copied table2.toml did not take its parts from the installed tree:\n"
                      "${step_output}")
endif()
file(REMOVE_RECURSE ${WORK})
