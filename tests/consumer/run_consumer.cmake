# Driven by the `consumer` and `consumer_add_subdirectory` ctest entries (tests/CMakeLists.txt).
#
# find_package mode:   cmake --install the daectl build into CONSUMER_PREFIX, then configure,
#                      build and run tests/consumer against that prefix only.
# add_subdirectory mode: configure, build and run tests/consumer with
#                      -DDAECTL_CONSUMER_SOURCE_DIR=<daectl source tree>.
# Any failing step makes this script (and so the test) fail.

foreach(_var DAECTL_BINARY_DIR CONSUMER_SOURCE_DIR CONSUMER_BINARY_DIR CONSUMER_MODE)
  if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${_var}=... is required")
  endif()
endforeach()

if(NOT CONSUMER_CTEST_COMMAND)
  get_filename_component(_bindir "${CMAKE_COMMAND}" DIRECTORY)
  set(CONSUMER_CTEST_COMMAND "${_bindir}/ctest")
endif()

set(_config_args "")
set(_ctest_config_args "")
if(CONSUMER_CONFIG)
  set(_config_args --config "${CONSUMER_CONFIG}")
  set(_ctest_config_args -C "${CONSUMER_CONFIG}")
endif()

function(_consumer_step name)
  message(STATUS "consumer[${CONSUMER_MODE}]: ${name}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "consumer[${CONSUMER_MODE}]: step '${name}' failed (${_rc}):\n  ${ARGN}")
  endif()
endfunction()

set(_configure_args
  -S "${CONSUMER_SOURCE_DIR}" -B "${CONSUMER_BINARY_DIR}"
  -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON
  "-DDAECTL_EXPECTED_VERSION=${EXPECTED_VERSION}")
if(CONSUMER_GENERATOR)
  list(APPEND _configure_args -G "${CONSUMER_GENERATOR}")
endif()
if(CONSUMER_MAKE_PROGRAM)
  list(APPEND _configure_args "-DCMAKE_MAKE_PROGRAM=${CONSUMER_MAKE_PROGRAM}")
endif()
if(CONSUMER_CXX_COMPILER)
  list(APPEND _configure_args "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}")
endif()
if(CONSUMER_CONFIG)
  list(APPEND _configure_args "-DCMAKE_BUILD_TYPE=${CONSUMER_CONFIG}")
endif()

# Start from scratch every time: no stale cache, no stale installed headers.
file(REMOVE_RECURSE "${CONSUMER_BINARY_DIR}")

if(CONSUMER_MODE STREQUAL "find_package")
  if(NOT CONSUMER_PREFIX)
    message(FATAL_ERROR "run_consumer.cmake: -DCONSUMER_PREFIX=... is required in find_package mode")
  endif()
  file(REMOVE_RECURSE "${CONSUMER_PREFIX}")
  _consumer_step("install into ${CONSUMER_PREFIX}"
    "${CMAKE_COMMAND}" --install "${DAECTL_BINARY_DIR}" --prefix "${CONSUMER_PREFIX}" ${_config_args})
  list(APPEND _configure_args
    "-DCMAKE_PREFIX_PATH=${CONSUMER_PREFIX}"
    "-DDAECTL_EXPECTED_PREFIX=${CONSUMER_PREFIX}")
elseif(CONSUMER_MODE STREQUAL "add_subdirectory")
  if(NOT DAECTL_SOURCE_DIR)
    message(FATAL_ERROR "run_consumer.cmake: -DDAECTL_SOURCE_DIR=... is required in add_subdirectory mode")
  endif()
  list(APPEND _configure_args "-DDAECTL_CONSUMER_SOURCE_DIR=${DAECTL_SOURCE_DIR}")
else()
  message(FATAL_ERROR "run_consumer.cmake: unknown CONSUMER_MODE '${CONSUMER_MODE}'")
endif()

_consumer_step("configure" "${CMAKE_COMMAND}" ${_configure_args})
_consumer_step("build" "${CMAKE_COMMAND}" --build "${CONSUMER_BINARY_DIR}" ${_config_args})
_consumer_step("run" "${CONSUMER_CTEST_COMMAND}" --test-dir "${CONSUMER_BINARY_DIR}"
  --output-on-failure --no-tests=error ${_ctest_config_args})
message(STATUS "consumer[${CONSUMER_MODE}]: OK")
