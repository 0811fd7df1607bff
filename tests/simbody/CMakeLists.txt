# The Simbody virtual prototype against ours (issue 6); the hexapod's (test_simbody_hexapod.cpp).
pkmlab_add_test(test_simbody SOURCES test_simbody_prototype.cpp test_simbody_crosscheck.cpp
                test_simbody_hexapod.cpp LIBS pkm_simbody)
pkmlab_add_test(test_simbody_table2 SOURCES test_simbody_table2.cpp
                LIBS pkm_simbody pkm_experiments LEVEL integration COST 10)
# The one-body sign check includes Simbody's headers itself: C++17 (Simbody 3.7's headers do not
# compile as C++20) and without NDEBUG (TOOLCHAIN.md), like solvers/simbody/simbody_prototype.cpp.
pkmlab_add_test(test_simbody_sign SOURCES test_simbody_sign.cpp LIBS SimTKsimbody)
set_target_properties(test_simbody_sign PROPERTIES CXX_STANDARD 17)
target_compile_options(test_simbody_sign PRIVATE -UNDEBUG)
# `pkmlab crosscheck` end to end, short (0.2 s forward run at 100 Hz; level cli).
pkmlab_registered(cli cli_registered)
if(NOT cli_registered)
  return()
endif()
add_test(NAME cli.crosscheck
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/crosscheck_cli.sh $<TARGET_FILE:pkmlab>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
pkmlab_label(cli cli.crosscheck)
