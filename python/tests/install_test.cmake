# Installs the "python" component of BUILD_DIR into PREFIX (removed first) and
# imports liedyn from SITE with PYTHON, checking it is the installed copy.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX} --component python
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install --component python failed: ${rc}")
endif()
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${SITE} ${PYTHON} -c
          "import liedyn, os; assert os.path.realpath(liedyn.__file__).startswith(os.path.realpath('${SITE}')), liedyn.__file__; print(liedyn.__file__, liedyn.SO3.exp([0.1, 0.2, 0.3]).quaternion())"
  WORKING_DIRECTORY ${PREFIX}  # not the build tree, whose liedyn/ the current directory would shadow
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import from the install prefix failed (${rc}):\n${out}\n${err}")
endif()
message(STATUS "imported from the install prefix: ${out}")
