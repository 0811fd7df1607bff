# The installed tree and the Debian packages, as a user gets them (issue 15):
#   install.downstream  cmake --install into a fresh prefix, the downstream project (project/)
#                       configured and built against it alone, run; the installed pkmlab run.
#                       Under PKMLAB_SANITIZE the downstream project is built with the same
#                       sanitizers (the installed libraries are instrumented).
#   package.deb         cpack -G DEB, each package unpacked (dpkg-deb -x), pkmlab --help and the
#                       Python module run from there. Disabled under PKMLAB_SANITIZE (a package
#                       of instrumented binaries is no package).
set(_flags "")
if(PKMLAB_SANITIZE)
  set(_flags "-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer")
endif()
add_test(NAME install.downstream
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work-install -DGENERATOR=${CMAKE_GENERATOR}
                 -DBUILD_TYPE=${CMAKE_BUILD_TYPE} "-DSANITIZE_FLAGS=${_flags}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_downstream.cmake)
set(_python "")
if(PKMLAB_PYTHON)
  set(_python ${PKMLAB_PYTHON_EXECUTABLE})
endif()
add_test(NAME package.deb
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work-package "-DPYTHON=${_python}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_package.cmake)
set_tests_properties(install.downstream package.deb PROPERTIES TIMEOUT 900)
if(PKMLAB_SANITIZE)
  set_tests_properties(package.deb PROPERTIES DISABLED TRUE)
endif()
