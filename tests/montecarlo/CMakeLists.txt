# Monte-Carlo studies (issue 5): the machinery (GoogleTest) and the command's guarantees (shell):
# byte-identical trials.csv for any --jobs and MPI rank count, --resume after a killed run,
# failed trials counted by reason.
pkmlab_add_test(test_montecarlo SOURCES test_montecarlo.cpp test_montecarlo_orientation.cpp
                LIBS pkm_experiments)

# The shell cases: level cli (the release pass).
pkmlab_registered(cli cli_registered)
if(NOT cli_registered)
  return()
endif()
foreach(case jobs resume failures robust)
  add_test(NAME montecarlo.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mc_case.sh $<TARGET_FILE:pkmlab> ${case}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  pkmlab_label(cli montecarlo.${case})
  set_tests_properties(montecarlo.${case} PROPERTIES COST 6)
endforeach()

# Two MPI ranks against one process: only when pkmlab is built with MPI.
# Under the sanitizers, Open MPI 4.1 leaves allocations at exit whose stacks lie in components it
# has already unloaded (frames without a module), which no LeakSanitizer suppression can name:
# leak checking is off for this test alone (ASan's other checks stay on; the single-process
# tests run the same trial code with leak checking).
if(PKMLAB_WITH_MPI)
  add_test(NAME montecarlo.mpi
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mc_case.sh $<TARGET_FILE:pkmlab> mpi
                   ${MPIEXEC_EXECUTABLE}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  pkmlab_label(cli montecarlo.mpi)
  if(PKMLAB_SANITIZE)
    set_tests_properties(montecarlo.mpi PROPERTIES
                         ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:halt_on_error=1")
  endif()
endif()
