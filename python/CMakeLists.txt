# python/: the Python package `pkmlab` (pybind11 and NumPy from Debian: pybind11-dev,
# python3-numpy): the machines of the registry, closed-loop runs, Table 2, Monte Carlo and the
# drawings, over the same code as the pkmlab program. PKMLAB_PYTHON is on by default when pybind11
# and NumPy are found, and off under PKMLAB_SANITIZE (an ASan-built module cannot be loaded by an
# uninstrumented python3).
#
# The package in the build tree: <build>/python/pkmlab (PYTHONPATH=<build>/python); installed
# under PKMLAB_PYTHON_INSTALL_DIR (default lib/python3/dist-packages, Debian's directory for
# /usr; for another prefix set PYTHONPATH=<prefix>/lib/python3/dist-packages).

# Debian's interpreter (which python3-numpy belongs to) rather than whatever python3 comes first
# on PATH (pyenv, a virtualenv); -DPython_EXECUTABLE=... chooses another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
set(_pkmlab_python_default OFF)
if(Python_FOUND AND Python_NumPy_FOUND AND pybind11_FOUND AND NOT PKMLAB_SANITIZE)
  set(_pkmlab_python_default ON)
endif()
option(PKMLAB_PYTHON "Build the Python module pkmlab (pybind11, NumPy)" ${_pkmlab_python_default})
if(NOT PKMLAB_PYTHON)
  message(STATUS "pkmlab: Python module off (pybind11 ${pybind11_FOUND}, NumPy ${Python_NumPy_FOUND}, "
                 "sanitize ${PKMLAB_SANITIZE})")
  return()
endif()
if(NOT (Python_FOUND AND Python_NumPy_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "PKMLAB_PYTHON=ON but pybind11 or NumPy was not found "
                      "(apt-get install pybind11-dev python3-numpy python3-dev)")
endif()
# For the tests (tests/python) and the package's dependencies (cmake/cpack.cmake).
set(PKMLAB_PYTHON_EXECUTABLE "${Python_EXECUTABLE}" CACHE INTERNAL "")
set(PKMLAB_PYTHON_VERSION "${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}" CACHE INTERNAL "")
set(PKMLAB_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where the Python package pkmlab is installed (relative to the prefix)")

# NO_EXTRAS: no LTO, no stripping (a quick link; CPack strips the installed copy).
pybind11_add_module(pkmlab_python MODULE NO_EXTRAS
  src/module.cpp
  src/convert.cpp
  src/machines.cpp
  src/runs.cpp
)
target_include_directories(pkmlab_python PRIVATE ${PROJECT_SOURCE_DIR})
# pkm_experiments brings the whole stack; pkm_simbody's --exclude-libs,ALL keeps the static
# CVODE's symbols (and every other static archive's) out of the module's dynamic symbol table,
# so that libSimTKmath.so's own copy of SUNDIALS binds to itself.
target_link_libraries(pkmlab_python PRIVATE pkm_experiments)
set_target_properties(pkmlab_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/pkmlab)
pkmlab_warnings(pkmlab_python)

# The pure-Python part of the package beside the extension.
set(_pkmlab_py_files pkmlab/__init__.py)
foreach(_f IN LISTS _pkmlab_py_files)
  configure_file(${_f} ${CMAKE_CURRENT_BINARY_DIR}/${_f} COPYONLY)
endforeach()

install(TARGETS pkmlab_python LIBRARY DESTINATION ${PKMLAB_PYTHON_INSTALL_DIR}/pkmlab
        COMPONENT python)
install(FILES ${_pkmlab_py_files} DESTINATION ${PKMLAB_PYTHON_INSTALL_DIR}/pkmlab COMPONENT python)
