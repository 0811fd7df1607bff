cmake_minimum_required(VERSION 3.25)
project(pkmlab VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Dynamics and robust control of parallel kinematic machines")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also go into shared objects (the Python module; a user's own module or
# plugin linking the installed pkmlab::* targets): position-independent code everywhere.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ccache when it is installed (experiments/setup/debian-packages.txt lists it): a rebuild in this
# clone (after removing build/, switching branches) compiles only what changed. Another clone
# misses: the unity sources include the clone's absolute paths (base_dir cannot rewrite a
# file's contents). Depend mode: no preprocessor run on a miss.
find_program(PKMLAB_CCACHE_PROGRAM ccache)
option(PKMLAB_CCACHE "Compile through ccache when it is installed" ON)
if(PKMLAB_CCACHE AND PKMLAB_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(_ccache ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
              CCACHE_DEPEND=1 ${PKMLAB_CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${_ccache})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_ccache})
endif()

# Unity builds: each target's sources compiled in batches of 8 (CMake's UNITY_BUILD), so that the
# heavy headers (Eigen, GoogleTest, nlohmann-json, toml++) are parsed and their templates
# instantiated once per batch, not once per file: a third less compile time from scratch
# (docs/ARCHITECTURE.md, "Build and test times"). Every source therefore compiles inside a batch:
# no two files of a target may share a name in an anonymous namespace. OFF for a one-file edit
# loop if a batch's recompilation is too slow.
option(PKMLAB_UNITY "Unity builds of pkmlab's targets (batches of 8 sources)" ON)
if(PKMLAB_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

option(PKMLAB_WERROR "Treat warnings in pkmlab's own code as errors" ON)
option(PKMLAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PKMLAB_BUILD_TESTS "Build the GoogleTest suite" ON)

# Every dependency comes from Debian packages (experiments/setup/debian-packages.txt).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode)
find_package(NLopt 2.7 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS iostreams filesystem)
find_package(CLI11 2.1 REQUIRED)
find_package(tomlplusplus 3.3 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(Simbody 3.7 REQUIRED)  # target SimTKsimbody; used by solvers/simbody only
find_package(benchmark 1.7 REQUIRED)
find_program(GNUPLOT_EXECUTABLE gnuplot REQUIRED)
find_path(GNUPLOT_IOSTREAM_INCLUDE_DIR gnuplot-iostream.h REQUIRED)
find_package(Threads REQUIRED)
# MPI (Open MPI from Debian) for `mpirun -np R pkmlab montecarlo`: on by default when found; the
# same pkmlab still runs as one process without a launcher. No MPI C++ bindings.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI 3.1 COMPONENTS CXX)
option(PKMLAB_WITH_MPI "Build pkmlab with MPI (Monte-Carlo trials over ranks)" ${MPI_CXX_FOUND})
if(PKMLAB_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "PKMLAB_WITH_MPI=ON but MPI was not found (apt-get install libopenmpi-dev)")
endif()

# Warnings for our own targets only; third-party headers come in as -isystem
# through their imported targets.
function(pkmlab_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(PKMLAB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

if(PKMLAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Version (git hash) recorded beside every result.
find_package(Git QUIET)
set(PKMLAB_GIT_HASH "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE PKMLAB_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(NOT PKMLAB_GIT_HASH)
    set(PKMLAB_GIT_HASH "unknown")
  endif()
endif()

add_subdirectory(core)
add_subdirectory(solvers)
add_subdirectory(experiments)
add_subdirectory(python)        # the Python module `pkmlab` (PKMLAB_PYTHON: pybind11 + NumPy found)
include(cmake/install.cmake)    # install(EXPORT) pkmlab::*, pkmlabConfig.cmake, CPack (DEB)

if(PKMLAB_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)
  include(GoogleTest)
  enable_testing()
  add_subdirectory(tests)
endif()
