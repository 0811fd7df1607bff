# The Python module against finite differences, closed forms and the program's own result files
# (pytest; python3-pytest; level python). The module is built with PKMLAB_PYTHON, which is off
# under PKMLAB_SANITIZE (an ASan-instrumented extension cannot be loaded by an uninstrumented
# python3): the sanitize build does not register the test; the release pass runs it.
if(PKMLAB_SANITIZE)
  return()
endif()
set(_python ${PKMLAB_PYTHON_EXECUTABLE})
if(NOT _python)
  set(_python python3)
endif()
add_test(NAME python.pytest
         COMMAND ${_python} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR})
pkmlab_label(python python.pytest)
if(PKMLAB_PYTHON)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PKMLAB_EXE=$<TARGET_FILE:pkmlab>;PKMLAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 600 COST 10)
else()
  set_tests_properties(python.pytest PROPERTIES DISABLED TRUE)
endif()
