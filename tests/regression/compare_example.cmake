# Runs an example into a fresh OUT directory, then compares one of its CSV files with a stored
# reference using compare_csv and the tolerance arguments in COMPARE_ARGS.
#   -DEXE=... -DARGS=... -DOUT=dir -DRESULT=file.csv -DREFERENCE=tests/data/x.csv
#   -DCOMPARE=path/to/compare_csv -DCOMPARE_ARGS=--default;1e-4:1e-9;...
file(REMOVE_RECURSE "${OUT}")
execute_process(COMMAND "${EXE}" ${ARGS} --out "${OUT}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} failed (${rc}):\n${out}\n${err}")
endif()
message(STATUS "${out}")
execute_process(COMMAND "${COMPARE}" "${REFERENCE}" "${OUT}/${RESULT}" ${COMPARE_ARGS} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${OUT}/${RESULT} differs from ${REFERENCE} beyond the stated tolerances")
endif()
