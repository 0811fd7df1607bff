# step(COMMAND...): runs a command of the downstream scripts; stops with its output on failure,
# else leaves its standard output in step_output. (A command's arguments must not hold ';':
# CMake would split them into a list.)
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REPLACE ";" " " cmd "${ARGN}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${cmd}\n${out}\n${err}")
  endif()
  message(STATUS "ok: ${cmd}")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()
