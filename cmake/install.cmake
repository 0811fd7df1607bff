# Installation and packaging (issue 15):
#   cmake --install build/release --prefix P
# installs bin/pkmlab, the static libraries as the exported targets pkmlab::core, ::solvers,
# ::montecarlo, ::simbody, ::experiments with their headers (include/pkmlab), the command line as
# the object library pkmlab::cli (cli_main for a user's own program), the CMake package
# (lib/<arch>/cmake/pkmlab: pkmlabConfig.cmake, its version file, the targets), the shipped
# configurations (share/pkmlab/configs), the docs (share/doc/pkmlab) and, with PKMLAB_PYTHON, the
# Python package (lib/python3/dist-packages/pkmlab). Components: runtime (program, configurations,
# docs), python, development (libraries, headers, CMake package).
#   cpack -G DEB --config build/release/CPackConfig.cmake
# makes one Debian package per component: pkmlab, python3-pkmlab, pkmlab-dev.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(PKMLAB_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/pkmlab" CACHE STRING
    "Where pkmlabConfig.cmake is installed (relative to the prefix)")
set(PKMLAB_INSTALL_CONFIGSDIR "${CMAKE_INSTALL_DATADIR}/pkmlab/configs")

# The libraries under their exported names; the same names inside this build (ALIAS).
set(_pkmlab_libraries core:pkm_core solvers:pkm_solvers montecarlo:pkm_montecarlo
                      simbody:pkm_simbody experiments:pkm_experiments)
set(_pkmlab_targets)
foreach(_pair IN LISTS _pkmlab_libraries)
  string(REPLACE ":" ";" _pair "${_pair}")
  list(GET _pair 0 _name)
  list(GET _pair 1 _target)
  set_target_properties(${_target} PROPERTIES EXPORT_NAME ${_name})
  add_library(pkmlab::${_name} ALIAS ${_target})
  list(APPEND _pkmlab_targets ${_target})
endforeach()

install(TARGETS ${_pkmlab_targets} EXPORT pkmlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
# The command line as objects (pkmlab::cli, experiments/cli/cli.hpp): a user's own program that
# registers its machines and controllers, then calls cli_main, is pkmlab with them (the test-only
# gantry's program is built so against the installed tree: tests/gantry/project).
set_target_properties(pkm_cli PROPERTIES EXPORT_NAME cli)
add_library(pkmlab::cli ALIAS pkm_cli)
install(TARGETS pkm_cli EXPORT pkmlabTargets
        OBJECTS DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkmlab-objects COMPONENT development)
install(TARGETS pkmlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
# The headers keep the source layout: #include "core/machine.hpp", "solvers/closed_loop.hpp", ...
foreach(_dir core solvers experiments)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pkmlab/${_dir}
          COMPONENT development FILES_MATCHING PATTERN "*.hpp"
          PATTERN "configs" EXCLUDE PATTERN "setup" EXCLUDE)
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/experiments/configs/ DESTINATION ${PKMLAB_INSTALL_CONFIGSDIR}
        COMPONENT runtime FILES_MATCHING PATTERN "*.toml")
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/MODEL.md
              ${PROJECT_SOURCE_DIR}/docs/ARCHITECTURE.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)

install(EXPORT pkmlabTargets NAMESPACE pkmlab:: DESTINATION ${PKMLAB_INSTALL_CMAKEDIR}
        COMPONENT development)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/pkmlabConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/pkmlabConfig.cmake
                              INSTALL_DESTINATION ${PKMLAB_INSTALL_CMAKEDIR})
# 0.x: a new minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pkmlabConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pkmlabConfig.cmake ${PROJECT_BINARY_DIR}/pkmlabConfigVersion.cmake
        DESTINATION ${PKMLAB_INSTALL_CMAKEDIR} COMPONENT development)

include(${CMAKE_CURRENT_LIST_DIR}/cpack.cmake)
