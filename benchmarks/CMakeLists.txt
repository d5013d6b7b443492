# Every benchmarks/*.cpp becomes an executable of the same name (build/benchmarks/<name>), linking
# daectl::sim and Google Benchmark (libbenchmark-dev). Each file provides its own BENCHMARK_MAIN().
# Skipped with a message when Google Benchmark is not installed.
#
# Not part of the default build (EXCLUDE_FROM_ALL): they are measurements, not tests, and cost
# about a sixth of a clean build's compile time (docs/testing.md, "Build time"). Build them all
# with `cmake --build build --target daectl_benchmarks`; scripts/run-benchmarks.sh builds and
# runs them, and CI builds them and runs each benchmark once (`--smoke`).
file(GLOB DAECTL_BENCHMARK_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(SORT DAECTL_BENCHMARK_SOURCES)
if(NOT DAECTL_BENCHMARK_SOURCES)
  return()
endif()

find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "daectl: Google Benchmark not found (apt-get install libbenchmark-dev); "
                 "benchmarks are not built")
  return()
endif()

# The arm's cost-versus-N benchmark (bench_arm, BM_PassiveArmOnWall<N>) instantiates the whole
# IDA integrator with an AutoDiff Jacobian per N; N = 16 alone costs about 110 s of CPU to
# compile, as much as the rest of bench_arm.cpp. It is built up to this many links.
set(DAECTL_BENCH_ARM_MAX_LINKS 8 CACHE STRING
  "Largest arm of bench_arm's cost-versus-N benchmark: 8 or 16 (16: about 110 s more compile time)")
set_property(CACHE DAECTL_BENCH_ARM_MAX_LINKS PROPERTY STRINGS 8 16)
if(NOT DAECTL_BENCH_ARM_MAX_LINKS MATCHES "^(8|16)$")
  message(FATAL_ERROR "DAECTL_BENCH_ARM_MAX_LINKS must be 8 or 16, not '${DAECTL_BENCH_ARM_MAX_LINKS}'")
endif()

add_custom_target(daectl_benchmarks)
foreach(_src IN LISTS DAECTL_BENCHMARK_SOURCES)
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(${_name} EXCLUDE_FROM_ALL "${_src}")
  add_dependencies(daectl_benchmarks ${_name})
  target_link_libraries(${_name} PRIVATE daectl::sim benchmark::benchmark daectl_warnings)
  # The user models and the plain-IDA baseline of tests/ (tests/models, tests/support).
  target_include_directories(${_name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_definitions(${_name} PRIVATE DAECTL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
if(TARGET bench_arm)
  target_compile_definitions(bench_arm PRIVATE DAECTL_BENCH_ARM_MAX_LINKS=${DAECTL_BENCH_ARM_MAX_LINKS})
endif()
