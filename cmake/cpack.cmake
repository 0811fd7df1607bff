# Debian packages by CPack (DEB generator), one per install component:
#   pkmlab          bin/pkmlab, the shipped configurations, the docs
#   python3-pkmlab  the Python module (with PKMLAB_PYTHON)
#   pkmlab-dev      the static libraries, headers and CMake package
# Their shared-library dependencies are computed by dpkg-shlibdeps; gnuplot (run by pkmlab) and
# NumPy are stated. Made by `cpack -G DEB --config <build>/CPackConfig.cmake`.
set(CPACK_PACKAGE_NAME pkmlab)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_CONTACT "pkmlab developers")
set(CPACK_PACKAGE_HOMEPAGE_URL "")
set(CPACK_RESOURCE_FILE_README ${PROJECT_SOURCE_DIR}/README.md)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime development)
if(PKMLAB_PYTHON)
  list(APPEND CPACK_COMPONENTS_ALL python)
endif()
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)  # fast; the packages are made in the test suite
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME pkmlab)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "gnuplot-nox | gnuplot")
set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-pkmlab)
if(PKMLAB_PYTHON)  # the module is built for one Python minor version
  string(REPLACE "." ";" _v "${PKMLAB_PYTHON_VERSION}")
  list(GET _v 0 _major)
  list(GET _v 1 _minor)
  math(EXPR _next_minor "${_minor} + 1")
  set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS
      "python3 (>= ${_major}.${_minor}), python3 (<< ${_major}.${_next_minor}), python3-numpy")
endif()
set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME pkmlab-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
    "pkmlab (= ${PROJECT_VERSION}), libeigen3-dev, libsundials-dev, libnlopt-dev, libboost-iostreams-dev, libboost-filesystem-dev, libtomlplusplus-dev, nlohmann-json3-dev, libfmt-dev, libsimbody-dev")
if(PKMLAB_WITH_MPI)
  string(APPEND CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS ", libopenmpi-dev")
endif()
include(CPack)
