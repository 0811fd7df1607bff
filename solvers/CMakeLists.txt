# solvers: numerical engines around the core (CVODE, closed loop, NLopt, Monte Carlo).
add_library(pkm_solvers STATIC
  cvode_integrator.cpp
  small_vector_ops.cpp
  closed_loop.cpp
  tracking.cpp
  sampled_margin.cpp
  optimise.cpp
)
# CVODE is linked statically: Debian's libSimTKmath.so exports its own old copy of ~60 SUNDIALS
# functions, and in a process that also loads Simbody (pkmlab, the Simbody tests) the shared
# libsundials_cvode.so and it break each other. Static CVODE plus --exclude-libs,ALL (added by
# pkm_simbody to every executable that links it) keeps the two copies apart (docs/ARCHITECTURE.md).
target_link_libraries(pkm_solvers PUBLIC pkm_core SUNDIALS::cvode_static)
# The same for every program or shared object that links pkm_solvers (the Python module, a
# downstream project of the installed pkmlab::solvers that loads Simbody on its own).
target_link_options(pkm_solvers INTERFACE LINKER:--exclude-libs,libsundials_cvode.a)
target_link_libraries(pkm_solvers PRIVATE NLopt::nlopt)  # optimise.cpp; nlopt.hpp stays inside it
pkmlab_warnings(pkm_solvers)

add_subdirectory(simbody)  # the Simbody virtual prototype (pkm_simbody)

# The Monte-Carlo runner (issue 5): trials on threads and, with PKMLAB_WITH_MPI, over MPI ranks.
# MPI lives in process_group_mpi.cpp only; without it process_group_serial.cpp is one process.
add_library(pkm_montecarlo STATIC montecarlo.cpp)
if(PKMLAB_WITH_MPI)
  target_sources(pkm_montecarlo PRIVATE process_group_mpi.cpp)
  target_link_libraries(pkm_montecarlo PRIVATE MPI::MPI_CXX)
else()
  target_sources(pkm_montecarlo PRIVATE process_group_serial.cpp)
endif()
target_link_libraries(pkm_montecarlo PUBLIC pkm_core Threads::Threads)
pkmlab_warnings(pkm_montecarlo)
