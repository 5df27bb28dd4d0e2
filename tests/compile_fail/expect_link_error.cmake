# Builds TARGET (which must not link) and checks that the linker's output holds EXPECTED.
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} linked, but it must be rejected")
endif()
string(FIND "${out}${err}" "${EXPECTED}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "the build's output lacks '${EXPECTED}':\n${out}${err}")
endif()
message(STATUS "rejected with: ${EXPECTED}")
