# Precompiled headers for daectl's own test binaries (never for the exported library targets,
# the examples, the benchmarks or the header self-containment check).
#
# Every translation unit of the test suite parses Eigen, its AutoDiff module, GoogleTest and the
# same standard headers again: about 13 % of a TU's compile time (g++ 12 -ftime-report, "phase
# parsing"; docs/testing.md, "Compile time per translation unit"). One precompiled header per
# executable parses them once. The headers of daectl itself stay out of it: they change while
# one works. A test must still include what it uses; the precompiled header can hide a missing
# standard or Eigen include in a test file, which a build with -DDAECTL_PRECOMPILE_HEADERS=OFF
# shows (no script runs one yet).
option(DAECTL_PRECOMPILE_HEADERS "Precompile Eigen, GoogleTest and standard headers for daectl's own test binaries" ON)

set(DAECTL_PCH_COMMON
  <algorithm> <array> <cmath> <cstdio> <functional> <limits> <memory> <numbers> <sstream>
  <stdexcept> <string> <type_traits> <utility> <vector>
  <Eigen/Core> <Eigen/Dense> <unsupported/Eigen/AutoDiff>)

# daectl_precompile_headers(<target> [GTEST] [BENCHMARK] [HEADERS <extra...>])
function(daectl_precompile_headers target)
  if(NOT DAECTL_PRECOMPILE_HEADERS)
    return()
  endif()
  cmake_parse_arguments(PARSE_ARGV 1 ARG "GTEST;BENCHMARK" "" "HEADERS")
  set(_headers ${DAECTL_PCH_COMMON} ${ARG_HEADERS})
  if(ARG_GTEST)
    list(APPEND _headers <gtest/gtest.h>)
  endif()
  if(ARG_BENCHMARK)
    list(APPEND _headers <benchmark/benchmark.h>)
  endif()
  target_precompile_headers(${target} PRIVATE ${_headers})
endfunction()
