# solvers/simbody: each machine's virtual prototype on Simbody 3.7 (one folder per machine, found
# by its CMakeLists.txt), the Simbody plant and the cross-check against our rigid-body prototypes. Only
# the <machine>/simbody_*.cpp files include Simbody; the headers here do not, so core/ and
# experiments/ stay free of Simbody.

# The Simbody-facing code, apart: Simbody 3.7's headers do not compile as C++20 (its index types'
# operator== become ambiguous with C++20's reversed candidates), so this object library is C++17
# and does not link pkm_core (whose cxx_std_20 requirement would propagate); it uses only core
# headers that are C++17. Debian's Simbody is built without NDEBUG and a header's layout depends
# on it (docs/ARCHITECTURE.md): compiled without NDEBUG in every build type (the sources refuse
# otherwise).
add_library(pkm_simbody_model OBJECT simbody_machine.cpp)
# Each machine's model is a folder <name>/ whose CMakeLists.txt calls
#   pkmlab_simbody_model(NAME SOURCE HEADER FACTORY)
# (its source, its header as included, and its factory
# std::unique_ptr<SimbodyModel>(const MachinePtr&, const SimbodyModelOptions&)); the registry
# (registry.cpp) includes the list generated from these calls, so a new model is its folder only.
set(_simbody_includes "")
set(_simbody_entries "")
macro(pkmlab_simbody_model name source header factory)
  target_sources(pkm_simbody_model PRIVATE ${CMAKE_CURRENT_LIST_DIR}/${source})
  string(APPEND _simbody_includes "#include \"${header}\"\n")
  string(APPEND _simbody_entries "    {\"${name}\", &${factory}},\n")
endmacro()
file(GLOB _simbody_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(_list IN LISTS _simbody_lists)
  include(${_list})
endforeach()
configure_file(registry_list.inc.in ${CMAKE_CURRENT_BINARY_DIR}/registry_list.inc @ONLY)
set_target_properties(pkm_simbody_model PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_include_directories(pkm_simbody_model PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pkm_simbody_model PRIVATE Eigen3::Eigen SimTKsimbody)
target_compile_options(pkm_simbody_model PRIVATE -UNDEBUG)
# Without NDEBUG Eigen would switch its asserts on here only; keep this TU's inline Eigen code the
# same as everyone else's in the optimised builds (EIGEN_NO_DEBUG wherever NDEBUG would be set).
target_compile_definitions(pkm_simbody_model PRIVATE $<$<NOT:$<CONFIG:Debug>>:EIGEN_NO_DEBUG>)
pkmlab_warnings(pkm_simbody_model)

add_library(pkm_simbody STATIC $<TARGET_OBJECTS:pkm_simbody_model> registry.cpp crosscheck.cpp)
target_include_directories(pkm_simbody PRIVATE ${CMAKE_CURRENT_BINARY_DIR})  # registry_list.inc
target_link_libraries(pkm_simbody PUBLIC pkm_solvers PRIVATE SimTKsimbody)
# Every executable that links Simbody also links CVODE statically (solvers/CMakeLists.txt): keep
# the static archives' symbols out of its dynamic symbol table, so that libSimTKmath's own copy of
# SUNDIALS binds to itself and ours to ours.
target_link_options(pkm_simbody INTERFACE LINKER:--exclude-libs,ALL)
pkmlab_warnings(pkm_simbody)

# Speed: one Table-2 IDC run on each plant of the 3-PRC, and their ratio (Google Benchmark).
#   build/release/solvers/simbody/pkmlab_bench_plants [--benchmark_format=json]
# The benchmarks register themselves (BENCHMARK macros): an object library, so that linking it
# into another benchmark program (e.g. `pkmlab bench`) keeps them.
add_library(pkm_bench_plants OBJECT bench_plants.cpp)
target_link_libraries(pkm_bench_plants PUBLIC pkm_simbody benchmark::benchmark)
pkmlab_warnings(pkm_bench_plants)
# Not built by default under the sanitizers (a timing under ASan means nothing; `pkmlab bench`
# links the same object library).
if(PKMLAB_SANITIZE)
  add_executable(pkmlab_bench_plants EXCLUDE_FROM_ALL bench_plants_main.cpp)
else()
  add_executable(pkmlab_bench_plants bench_plants_main.cpp)
endif()
target_link_libraries(pkmlab_bench_plants PRIVATE pkm_bench_plants)
pkmlab_warnings(pkmlab_bench_plants)
