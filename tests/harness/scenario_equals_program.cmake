# A shipped scenario describes exactly what its example program does: `daectl run` of the
# scenario and the program with the flags named in the scenario's header write the same
# per-sample CSV, byte for byte (both over a shortened duration).
#   -DPROGRAM=... "-DPROGRAM_ARGS=a;b" -DPROGRAM_CSV=file.csv -DDAECTL=... -DSCENARIO=... "-DSET=k=v;..."
#   -DNAME=<the scenario's name> -DOUT=dir
file(REMOVE_RECURSE "${OUT}")
execute_process(COMMAND "${PROGRAM}" ${PROGRAM_ARGS} --out "${OUT}/program"
  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} ${PROGRAM_ARGS}: exit ${rc}\n${err}")
endif()
set(_set_args "")
foreach(_s IN LISTS SET)
  list(APPEND _set_args --set "${_s}")
endforeach()
execute_process(COMMAND "${DAECTL}" run "${SCENARIO}" ${_set_args} --out "${OUT}/daectl"
  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "daectl run ${SCENARIO} ${_set_args}: exit ${rc}\n${err}")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${OUT}/program/${PROGRAM_CSV}" "${OUT}/daectl/${NAME}.csv"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${OUT}/program/${PROGRAM_CSV} and ${OUT}/daectl/${NAME}.csv differ: "
                      "the scenario ${SCENARIO} does not describe `${PROGRAM} ${PROGRAM_ARGS}`")
endif()
message(STATUS "${SCENARIO} = ${PROGRAM} ${PROGRAM_ARGS}: the same CSV, byte for byte")
