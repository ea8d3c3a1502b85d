# Script mode (cmake -P): install thetad into STAGE_DIR, then build and run the
# downstream project against that staged prefix only.
function(run_step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

file(REMOVE_RECURSE ${STAGE_DIR} ${DOWNSTREAM_BUILD})
run_step(${CMAKE_COMMAND} --install ${THETAD_BUILD_DIR} --prefix ${STAGE_DIR})
if(NOT EXISTS ${STAGE_DIR}/lib/cmake/thetad/thetadConfig.cmake)
  message(FATAL_ERROR "thetadConfig.cmake was not installed under ${STAGE_DIR}/lib/cmake/thetad")
endif()
run_step(${CMAKE_COMMAND} -S ${DOWNSTREAM_SOURCE} -B ${DOWNSTREAM_BUILD} -G ${GENERATOR}
  -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_PREFIX_PATH=${STAGE_DIR}
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
run_step(${CMAKE_COMMAND} --build ${DOWNSTREAM_BUILD})
run_step(${DOWNSTREAM_BUILD}/downstream)
