# libFuzzer targets (docs/testing.md, "Fuzzing"): configured only with -DDAECTL_BUILD_FUZZERS=ON
# and clang; scripts/run-fuzz.sh configures its own build folder that way and runs them.
#
#   fuzz_rbf_network     the RBF network text reader (GaussianRbf<...>::load) for 9 inputs /
#                        3 outputs (dynamic and 200 centres: the compensator's sizes) and for
#                        2 inputs / 1 output (dynamic and 3 centres)
#   fuzz_scenario        daectl::scenario::load_text, then resolved_toml of what loads, whose
#                        load_text must give the same resolved text (the round trip)
#   fuzz_rbf_seeds       not a fuzzer: writes the valid network seeds with the library's save
#   fuzz_broken_fixture  (-DDAECTL_FUZZ_SELF_TEST=ON only) a deliberately unchecked parser that a
#   fuzz_fixed_fixture   corpus entry crashes, and the same parser with its check: the positive
#                        and negative controls of `scripts/run-fuzz.sh --self-test`
#
# Every fuzz target and everything it links is compiled here, from the sources of the targets it
# tests (read from those targets, so the lists cannot drift), with -fsanitize=fuzzer-no-link
# (coverage feedback) plus ASan and UBSan: libFuzzer steers only by code that is instrumented.
# For the same reason toml++ is compiled header-only into the scenario copy instead of linking
# Debian's prebuilt libtomlplusplus.so (the same headers, the same version).

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR
    "DAECTL_BUILD_FUZZERS=ON needs clang (libFuzzer is part of clang's compiler-rt), but the C++ compiler "
    "is ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} (${CMAKE_CXX_COMPILER}). Configure a separate "
    "build folder with -DCMAKE_CXX_COMPILER=clang++-14 (Debian: clang-14 libclang-rt-14-dev), as "
    "scripts/run-fuzz.sh does, or set -DDAECTL_BUILD_FUZZERS=OFF.")
endif()

option(DAECTL_FUZZ_SELF_TEST "Also build the deliberately broken fuzz fixture (scripts/run-fuzz.sh --self-test)" OFF)

# -O1 and assertions on (Eigen's and the standard library's), whatever the build type; UBSan
# aborts on its first report, so every finding is a crash libFuzzer records. Line tables only:
# reports name file and line as with -g, at less compile time and memory.
set(_daectl_fuzz_compile -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -O1 -gline-tables-only -UNDEBUG)
add_library(daectl_fuzz_instrumented INTERFACE)
target_compile_options(daectl_fuzz_instrumented INTERFACE ${_daectl_fuzz_compile})
target_link_options(daectl_fuzz_instrumented INTERFACE -fsanitize=address,undefined)

# fuzz_<name>: one libFuzzer executable (its own main) from one source file.
function(daectl_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE daectl_fuzz_instrumented daectl_warnings ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  set_property(GLOBAL APPEND PROPERTY DAECTL_FUZZERS ${name})
endfunction()

daectl_add_fuzzer(fuzz_rbf_network fuzz_rbf_network.cpp daectl::daectl)

add_executable(fuzz_rbf_seeds make_rbf_seeds.cpp)
target_link_libraries(fuzz_rbf_seeds PRIVATE daectl::daectl daectl_warnings)

# The scenario loader: the harness's and the scenario library's own sources, instrumented. The
# loader's checks (harness::validate) live in the harness's *_run.cpp files, so the whole
# harness library is needed, not only its key tables.
if(TARGET daectl_scenario AND TARGET daectl_harness)
  set(_daectl_fuzz_sources "")
  foreach(_lib daectl_harness daectl_scenario)
    get_target_property(_dir ${_lib} SOURCE_DIR)
    get_target_property(_srcs ${_lib} SOURCES)
    foreach(_src IN LISTS _srcs)
      if(NOT IS_ABSOLUTE "${_src}")
        set(_src "${_dir}/${_src}")
      endif()
      list(APPEND _daectl_fuzz_sources "${_src}")
    endforeach()
  endforeach()
  find_package(tomlplusplus 3 REQUIRED)  # found by src/ too (imported targets are per directory)
  get_target_property(_toml_includes tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  add_library(daectl_fuzz_scenario STATIC ${_daectl_fuzz_sources})
  target_include_directories(daectl_fuzz_scenario PUBLIC "${PROJECT_SOURCE_DIR}/src")
  target_include_directories(daectl_fuzz_scenario SYSTEM PRIVATE ${_toml_includes})
  target_compile_definitions(daectl_fuzz_scenario PRIVATE TOML_HEADER_ONLY=1)
  # The harness's *_run.cpp files (the loader needs their validate(); the rest of them, the
  # simulation set-up, never runs here) are template-heavy: at -O0 they compile in half the time
  # of -O1 (delta_run.cpp: 101 s against 201 s) and keep ASan, UBSan and the coverage feedback.
  foreach(_src IN LISTS _daectl_fuzz_sources)
    if(_src MATCHES "_run\\.cpp$")
      set_property(SOURCE "${_src}" APPEND PROPERTY COMPILE_OPTIONS -O0)
    endif()
  endforeach()
  # Only scenario.cpp includes toml++.
  set_property(SOURCE "${PROJECT_SOURCE_DIR}/src/scenario/scenario.cpp" APPEND PROPERTY COMPILE_OPTIONS
               -include "${CMAKE_CURRENT_SOURCE_DIR}/toml_as_shipped.hpp")
  target_link_libraries(daectl_fuzz_scenario PUBLIC daectl::sim daectl_fuzz_instrumented)
  daectl_add_fuzzer(fuzz_scenario fuzz_scenario.cpp daectl_fuzz_scenario)
else()
  message(STATUS "daectl: fuzz_scenario is not built: the daectl program's libraries are not configured "
                 "(DAECTL_BUILD_HARNESS=OFF, or toml++/CLI11 missing)")
endif()

if(DAECTL_FUZZ_SELF_TEST)
  daectl_add_fuzzer(fuzz_broken_fixture self_test/broken_parser.cpp)
  target_compile_definitions(fuzz_broken_fixture PRIVATE DAECTL_FUZZ_BROKEN_FIXTURE=1)
  daectl_add_fuzzer(fuzz_fixed_fixture self_test/broken_parser.cpp)
endif()

get_property(_daectl_fuzzers GLOBAL PROPERTY DAECTL_FUZZERS)
add_custom_target(daectl_fuzzers DEPENDS ${_daectl_fuzzers})
