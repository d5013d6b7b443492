# Runs EXE with the ;-separated ARGS and checks its exit status and output.
#   -DEXE=... -DARGS=a;b -DEXPECT_EXIT=2 [-DEXPECT_STDERR=regex] [-DEXPECT_STDOUT=regex]
execute_process(COMMAND "${EXE}" ${ARGS}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc STREQUAL "${EXPECT_EXIT}")
  message(FATAL_ERROR "${EXE} ${ARGS}: exit status ${rc}, expected ${EXPECT_EXIT}\nstdout:\n${out}\nstderr:\n${err}")
endif()
if(DEFINED EXPECT_STDERR AND NOT err MATCHES "${EXPECT_STDERR}")
  message(FATAL_ERROR "${EXE} ${ARGS}: stderr does not match '${EXPECT_STDERR}':\n${err}")
endif()
if(DEFINED EXPECT_STDOUT AND NOT out MATCHES "${EXPECT_STDOUT}")
  message(FATAL_ERROR "${EXE} ${ARGS}: stdout does not match '${EXPECT_STDOUT}':\n${out}")
endif()
message(STATUS "exit ${rc} as expected")
