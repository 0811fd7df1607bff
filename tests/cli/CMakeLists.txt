# pkmlab_cli_cases(SCRIPT PREFIX LEVEL [TIMEOUT seconds] CASES case...): one ctest per case,
# PREFIX.case, running `bash SCRIPT pkmlab case` from the source tree, labelled LEVEL; with
# TIMEOUT, that timeout and exit code 77 as skipped.
function(pkmlab_cli_cases script prefix level)
  cmake_parse_arguments(C "" "TIMEOUT" "CASES" ${ARGN})
  foreach(case ${C_CASES})
    add_test(NAME ${prefix}.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE:pkmlab> ${case}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    if(C_TIMEOUT)
      set_tests_properties(${prefix}.${case} PROPERTIES TIMEOUT ${C_TIMEOUT} SKIP_RETURN_CODE 77)
    endif()
    pkmlab_label(${level} ${prefix}.${case})
  endforeach()
endfunction()

# Command-line behaviour: bad input gives a clear message, a non-zero exit and no output file
# (level cli: the release pass).
pkmlab_registered(cli cli_registered)
if(cli_registered)
  pkmlab_cli_cases(cli_case.sh cli cli CASES
                   help unreachable_point kinematics_point malformed_toml unknown_key wrong_type
                   out_of_range leg_too_short bad_w missing_config good_run simulate_ok
                   simulate_blowup unknown_controller bad_gain bad_plant table2_unknown_row
                   mc_negative_sigma mc_unknown_controller mc_zero_trials
                   validate_bad_algorithm validate_empty_box validate_good_run
                   gains_unknown_controller gains_unconstrained_algorithm gains_bad_bounds
                   gains_unknown_parameter w_control_bad_points effects_cases table2_convergence
                   hexapod_commands)
endif()

# Faults and hostile input (issue 10, items 1-13): nothing destroyed, nothing unbounded, nothing
# half-written (level fault: both passes). 77 = skipped (disk_full where neither a tmpfs nor a file-size limit is possible).
pkmlab_cli_cases(fault_case.sh cli.fault fault TIMEOUT 120 CASES
                 output_is_input size_limits output_lock key_as_path crosscheck_heavy_mass
                 gains_infeasible disk_full out_of_range_numbers stroke_limit null_statistics
                 report_no_results reproducible_pdf unknown_command mc_rerun_interrupted)

# Round two (issue 23): links, sets committed whole, foreign rows, labels, events outside the run
# (release pass only, level cli: it runs while the sanitizer build compiles).
if(cli_registered)
  pkmlab_cli_cases(fault2_case.sh cli.fault2 cli TIMEOUT 120 CASES
                   lock_not_followed set_holds_this_run duplicate_entries dead_temporaries
                   input_files element_index printed_units events_outside_run factor_range
                   bench_empty replay_range machine_checked resume_foreign_rows labels_escaped
                   failed_rows_marked messages_name_the_field links_in_sets composed_chain)
endif()
