# solvers: numerical engines around the core (CVODE, closed loop, NLopt, Monte Carlo).
add_library(pkm_solvers STATIC
  cvode_integrator.cpp
  closed_loop.cpp
  tracking.cpp
)
target_link_libraries(pkm_solvers PUBLIC pkm_core SUNDIALS::cvode)
pkmlab_warnings(pkm_solvers)
