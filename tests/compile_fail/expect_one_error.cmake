# Builds TARGET (which must not compile) and checks that the compiler's output holds EXPECTED
# and exactly one femdem static-assertion message.
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} compiled, but it must be rejected")
endif()
string(FIND "${all}" "${EXPECTED}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "the compiler's output lacks the expected message '${EXPECTED}':\n${all}")
endif()
# GCC: "static assertion failed: femdem::…"; clang: "static_assert failed due to requirement '…' "femdem::…"
string(REGEX MATCHALL "static assertion failed: femdem::|static_assert failed[^\n]*\"femdem::" hits "${all}")
list(LENGTH hits n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "expected one femdem message, got ${n}:\n${all}")
endif()
message(STATUS "rejected with: ${EXPECTED}")
