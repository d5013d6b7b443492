# The fixture of `scripts/run-sanitizers.sh --self-test` (docs/testing.md, "Fuzzing"): a project
# of its own, configured by the script with exactly the compiler, flags and build type of its
# sanitizer build, never part of the normal build. Each test reads a table of four ints:
#   sanitizer_fixture.oob_read   (DAECTL_SANITIZER_BROKEN_FIXTURE=oob) reads one int past the heap
#                                block, which only AddressSanitizer sees: must fail with its report
#   sanitizer_fixture.ub         (DAECTL_SANITIZER_BROKEN_FIXTURE=ub) overflows a signed int, which
#                                only UBSan sees: must fail, and stop at the first report
#   sanitizer_fixture.clean      (no macro) the same code in bounds: must pass
cmake_minimum_required(VERSION 3.21...3.25)
project(daectl_sanitizer_self_test LANGUAGES CXX)
enable_testing()

foreach(_case oob_read ub clean)
  add_executable(sanitizer_fixture_${_case} fixture.cpp)
  if(_case STREQUAL "oob_read")
    target_compile_definitions(sanitizer_fixture_${_case} PRIVATE DAECTL_SANITIZER_BROKEN_FIXTURE=1)
  elseif(_case STREQUAL "ub")
    target_compile_definitions(sanitizer_fixture_${_case} PRIVATE DAECTL_SANITIZER_BROKEN_FIXTURE=2)
  endif()
  add_test(NAME sanitizer_fixture.${_case} COMMAND sanitizer_fixture_${_case})
endforeach()
