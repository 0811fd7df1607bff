# The installed tree and the Debian packages, as a user gets them (issue 15; level install):
#   install.downstream  cmake --install into a fresh prefix, the downstream project (project/)
#                       configured and built against it alone, run; the installed pkmlab run.
#   package.deb         cpack -G DEB, each package unpacked (dpkg-deb -x), pkmlab --help and the
#                       Python module run from there.
# Both run in the release pass only: what a user installs is the release build, and a package of
# instrumented binaries is no package (the code the downstream project calls runs instrumented in
# the unit tests).
if(PKMLAB_SANITIZE)
  return()
endif()
add_test(NAME install.downstream
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work-install -DGENERATOR=${CMAKE_GENERATOR}
                 -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_downstream.cmake)
set(_python "")
if(PKMLAB_PYTHON)
  set(_python ${PKMLAB_PYTHON_EXECUTABLE})
endif()
add_test(NAME package.deb
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work-package "-DPYTHON=${_python}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_package.cmake)
set_tests_properties(install.downstream package.deb PROPERTIES TIMEOUT 900 COST 20)
pkmlab_label(install install.downstream package.deb)
