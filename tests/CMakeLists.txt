# daectl tests. Few executables on purpose: every Eigen + GoogleTest translation unit is
# expensive, so each layer is one binary built from a glob, and gtest_discover_tests turns every
# TEST()/TEST_P() into its own ctest entry (prefixed with the binary's layer, e.g. "unit.").
#
#   tests/unit/**/*.cpp
#     + tests/conformance/**/*.cpp -> daectl_unit_tests    (daectl::daectl)      label unit
#   tests/sim/**/*.cpp         -> daectl_sim_tests         (daectl::sim)         label unit
#   tests/alloc/**/*.cpp
#     + tests/support/alloc_counter.cpp -> daectl_alloc_tests (daectl::sim)      label unit
#   header_self_containment    every include/daectl/**/*.hpp compiled alone    label unit
#   umbrella_headers           daectl/<part>.hpp includes each API header of the part  label unit
#   consumer                   install + find_package() smoke project          label unit
#   consumer_add_subdirectory  add_subdirectory() smoke project                 label unit
#
# Test sources may include "tests/support/..." (the repository root is on the include path)
# and use DAECTL_SOURCE_DIR (absolute path of the source tree) to find tests/data/*.csv.

find_package(GTest REQUIRED)
include(GoogleTest)
include("${PROJECT_SOURCE_DIR}/cmake/precompiled_headers.cmake")

# daectl_compile_tests_at_o1(<target>): test code is compiled -O1 in the optimised build types
# instead of their -O3/-O2 (docs/testing.md, "Build time"). It checks results and laws, not
# speed, and -O1 costs 20 % less compile time (tests/sim/test_user_models.cpp: 37 s at -O3,
# 33 s at -O2, 29 s at -O1); what it computes is the same, since no level reassociates floating
# point (no -ffast-math) and the x86-64 baseline has no FMA to contract into. The library's own
# programs (src/, examples/) and the benchmarks keep the build type's level.
function(daectl_compile_tests_at_o1 target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-O1>)
  endif()
endfunction()

# daectl_add_test_binary(<name> PREFIX <p> LABEL <l> LINK <targets...> SOURCES <files...>)
function(daectl_add_test_binary name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "PREFIX;LABEL" "LINK;SOURCES")
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LINK} GTest::gmock GTest::gtest_main daectl_warnings)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_definitions(${name} PRIVATE DAECTL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  daectl_compile_tests_at_o1(${name})
  daectl_precompile_headers(${name} GTEST)
  gtest_discover_tests(${name}
    TEST_PREFIX "${ARG_PREFIX}."
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_LABEL}")
endfunction()

# Collects tests/<dir>/**/*.cpp into <out_var>; re-globbed at build time (CONFIGURE_DEPENDS).
function(daectl_glob_tests out_var dir)
  file(GLOB_RECURSE _files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp")
  list(SORT _files)
  set(${out_var} "${_files}" PARENT_SCOPE)
endfunction()

# --- property / unit tests (no SUNDIALS) -------------------------------------------------------
# The model conformance suite (tests/conformance: every model checked the same way, docs/testing.md
# "Model conformance") needs no SUNDIALS either and is part of this binary: one executable less to
# link. Its ctest entries are unit.Conformance.<check><Conformance/<model>...>.
daectl_glob_tests(DAECTL_UNIT_TEST_SOURCES unit)
daectl_glob_tests(DAECTL_CONFORMANCE_TEST_SOURCES conformance)
list(APPEND DAECTL_UNIT_TEST_SOURCES ${DAECTL_CONFORMANCE_TEST_SOURCES})
if(DAECTL_UNIT_TEST_SOURCES)
  daectl_add_test_binary(daectl_unit_tests PREFIX unit LABEL unit
    LINK daectl::daectl SOURCES ${DAECTL_UNIT_TEST_SOURCES})
endif()

# --- simulation tests (IDA) --------------------------------------------------------------------
daectl_glob_tests(DAECTL_SIM_TEST_SOURCES sim)
if(DAECTL_SIM_TEST_SOURCES)
  daectl_add_test_binary(daectl_sim_tests PREFIX sim LABEL unit
    LINK daectl::sim SOURCES ${DAECTL_SIM_TEST_SOURCES})
endif()

# --- zero-allocation tests (docs/design.md §5) ------------------------------------------------
daectl_glob_tests(DAECTL_ALLOC_TEST_SOURCES alloc)
# A wildcard-free CONFIGURE_DEPENDS glob: CMake re-runs when the file appears or disappears.
file(GLOB DAECTL_ALLOC_COUNTER CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/support/alloc_counter.cpp")
if(DAECTL_ALLOC_TEST_SOURCES)
  if(DAECTL_ALLOC_COUNTER)
    daectl_add_test_binary(daectl_alloc_tests PREFIX alloc LABEL unit
      LINK daectl::sim SOURCES ${DAECTL_ALLOC_TEST_SOURCES} "${DAECTL_ALLOC_COUNTER}")
  else()
    message(WARNING "tests/alloc/*.cpp exist but tests/support/alloc_counter.cpp does not; "
                    "daectl_alloc_tests is not built.")
  endif()
endif()

# --- header self-containment -------------------------------------------------------------------
# One generated TU per header that includes only that header (twice, to check the include
# guard); the private headers under */detail/ are checked alone like the API ones. Headers
# under daectl/sim/ get daectl::sim, all others only daectl::daectl, so a core header that
# includes SUNDIALS fails here. The targets are EXCLUDE_FROM_ALL to keep the default build
# fast; the ctest entry builds them.
file(GLOB_RECURSE DAECTL_PUBLIC_HEADERS CONFIGURE_DEPENDS
  RELATIVE "${PROJECT_SOURCE_DIR}/include"
  "${PROJECT_SOURCE_DIR}/include/daectl/*.hpp")
list(SORT DAECTL_PUBLIC_HEADERS)
set(_hc_core_sources "")
set(_hc_sim_sources "")
foreach(_header IN LISTS DAECTL_PUBLIC_HEADERS)
  string(MAKE_C_IDENTIFIER "${_header}" _id)
  set(_src "${CMAKE_CURRENT_BINARY_DIR}/header_check/${_id}.cpp")
  # file(CONFIGURE) rewrites only on change, so unchanged headers are not recompiled.
  file(CONFIGURE OUTPUT "${_src}" CONTENT
"// Generated by tests/CMakeLists.txt: <${_header}> must compile on its own.
#include <${_header}>
#include <${_header}>  // NOLINT(readability-duplicate-include): twice on purpose, the include guard must hold
")
  if(_header MATCHES "^daectl/sim(/|\\.hpp$)")  # the sim/ headers and their umbrella daectl/sim.hpp
    list(APPEND _hc_sim_sources "${_src}")
  else()
    list(APPEND _hc_core_sources "${_src}")
  endif()
endforeach()

add_custom_target(daectl_header_check)
foreach(_kind core sim)
  if(_hc_${_kind}_sources)
    add_library(daectl_header_check_${_kind} OBJECT EXCLUDE_FROM_ALL ${_hc_${_kind}_sources})
    if(_kind STREQUAL "sim")
      target_link_libraries(daectl_header_check_${_kind} PRIVATE daectl::sim daectl_warnings)
    else()
      target_link_libraries(daectl_header_check_${_kind} PRIVATE daectl::daectl daectl_warnings)
    endif()
    # Only compilation matters here; skip the optimizer to keep this cheap.
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
      target_compile_options(daectl_header_check_${_kind} PRIVATE -O0)
    endif()
    add_dependencies(daectl_header_check daectl_header_check_${_kind})
  endif()
endforeach()

add_test(NAME header_self_containment
  COMMAND "${CMAKE_COMMAND}" --build "${CMAKE_BINARY_DIR}" --target daectl_header_check
          --config $<CONFIG>)
set_tests_properties(header_self_containment PROPERTIES LABELS unit TIMEOUT 1200)

# Each part's umbrella header (daectl/<part>.hpp) includes every API header of the part and no
# private (detail/) one.
add_test(NAME umbrella_headers
  COMMAND "${CMAKE_COMMAND}" -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
          -P "${CMAKE_CURRENT_SOURCE_DIR}/tools/check_umbrella_headers.cmake")
set_tests_properties(umbrella_headers PROPERTIES LABELS unit)

# --- compile-fail diagnostics ----------------------------------------------------------------------
# A model with a wrongly sized member is rejected by check_constrained_model's message naming the
# member and the sizes, before any Eigen error; the corrected fixture compiles.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(_cf_flags "-std=c++20;-I${PROJECT_SOURCE_DIR}/include;-I$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,;-I>;-I$<JOIN:$<TARGET_PROPERTY:SUNDIALS::ida,INTERFACE_INCLUDE_DIRECTORIES>,;-I>")
  add_test(NAME compile_fail.wrong_constraint_jacobian_size
    COMMAND "${CMAKE_COMMAND}" -DCXX=${CMAKE_CXX_COMPILER}
            "-DFLAGS=${_cf_flags}"
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/wrong_constraint_jacobian_size.cpp
            "-DEXPECT=constraint_jacobian\\(q\\) must return kNumConstraints x kNumCoordinates;wrong_size<2, 4, 2, 3>"
            "-DREJECT=INVALID_MATRIX_PRODUCT;YOU_MIXED_MATRICES_OF_DIFFERENT_SIZES"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/check_diagnostic.cmake")
  set_tests_properties(compile_fail.wrong_constraint_jacobian_size PROPERTIES LABELS unit TIMEOUT 120)
endif()

# --- consumer projects (docs/design.md §4) ----------------------------------------------------
# consumer: cmake --install into ${CMAKE_BINARY_DIR}/prefix, then configure/build/run
# tests/consumer with find_package(daectl) from that prefix only.
# consumer_add_subdirectory: the same project pulling daectl in with add_subdirectory().
set(_consumer_common_args
  -DDAECTL_BINARY_DIR=${CMAKE_BINARY_DIR}
  -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
  -DCONSUMER_CONFIG=$<CONFIG>
  -DCONSUMER_GENERATOR=${CMAKE_GENERATOR}
  -DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}
  -DCONSUMER_CTEST_COMMAND=${CMAKE_CTEST_COMMAND}
  -DCONSUMER_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
  -DEXPECTED_VERSION=${PROJECT_VERSION})

add_test(NAME consumer
  COMMAND "${CMAKE_COMMAND}"
          ${_consumer_common_args}
          -DCONSUMER_MODE=find_package
          -DCONSUMER_PREFIX=${CMAKE_BINARY_DIR}/prefix
          -DCONSUMER_BINARY_DIR=${CMAKE_BINARY_DIR}/consumer-build
          -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake")
add_test(NAME consumer_add_subdirectory
  COMMAND "${CMAKE_COMMAND}"
          ${_consumer_common_args}
          -DCONSUMER_MODE=add_subdirectory
          -DDAECTL_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DCONSUMER_BINARY_DIR=${CMAKE_BINARY_DIR}/consumer-subdir-build
          -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake")
set_tests_properties(consumer consumer_add_subdirectory PROPERTIES LABELS unit TIMEOUT 600)

# --- example programs: golden metrics and command-line behaviour ---------------------------------
# compare_csv compares a CSV with a stored one column by column, within tolerances (never bitwise).
add_executable(daectl_compare_csv "${CMAKE_CURRENT_SOURCE_DIR}/tools/compare_csv.cpp")
target_link_libraries(daectl_compare_csv PRIVATE daectl_warnings)
target_compile_features(daectl_compare_csv PRIVATE cxx_std_20)

# daectl_add_metrics_regression(<test> EXAMPLE <exe> ARGS <a;b> REFERENCE <tests/data file> COMPARE_ARGS <...>)
# Runs an example into build/regression/<test> and compares the metrics CSV it writes
# (RESULT, default <exe>_metrics.csv) with tests/data/<REFERENCE> through compare_csv.
function(daectl_add_metrics_regression test)
  # Not the PARSE_ARGV form: it would keep the ;-lists of ARGS and COMPARE_ARGS escaped.
  cmake_parse_arguments(ARG "" "EXAMPLE;REFERENCE;RESULT" "ARGS;COMPARE_ARGS" ${ARGN})
  if(NOT ARG_RESULT)
    set(ARG_RESULT "${ARG_EXAMPLE}_metrics.csv")
  endif()
  add_test(NAME regression.${test}
    COMMAND "${CMAKE_COMMAND}"
            -DEXE=$<TARGET_FILE:${ARG_EXAMPLE}>
            "-DARGS=${ARG_ARGS}"
            -DOUT=${CMAKE_BINARY_DIR}/regression/${test}
            -DRESULT=${ARG_RESULT}
            -DREFERENCE=${CMAKE_CURRENT_SOURCE_DIR}/data/${ARG_REFERENCE}
            -DCOMPARE=$<TARGET_FILE:daectl_compare_csv>
            "-DCOMPARE_ARGS=${ARG_COMPARE_ARGS}"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/regression/compare_example.cmake")
  set_tests_properties(regression.${test} PROPERTIES LABELS regression TIMEOUT 300)
endfunction()

if(DAECTL_BUILD_EXAMPLES AND EXISTS "${PROJECT_SOURCE_DIR}/examples/delta_compare.cpp")
  # delta_compare over 2 s (figure-eight, seeded white noise, sampled at 1 kHz) against
  # tests/data/delta_compare_metrics.csv. Tolerances (docs/testing.md): tracking and torque
  # metrics to 1e-4 relative (IDA runs at rtol 1e-8; the margin covers other compilers and
  # libm), the settling time to two samples, the IDA counters to 25 %, wall time ignored.
  daectl_add_metrics_regression(delta_compare_metrics EXAMPLE delta_compare ARGS "--duration;2" REFERENCE delta_compare_metrics.csv
    COMPARE_ARGS "--default;1e-4:1e-12;--tol;settling_time_s=0:0.0021;--tol;max_constraint_residual_m=0:1e-9;--at-most;ida_steps=0.25:0;--at-most;ida_residual_evals=0.25:0;--at-most;ida_jacobian_evals=0.25:0;--at-most;ida_error_test_failures=0.25:20;--at-most;ida_convergence_failures=0.25:20;--ignore;wall_us_per_sample")

  # The single-controller programs run the same scenario: their metrics are delta_compare's rows
  # (tests/data/delta_{backstepping,dsc_smc}_metrics.csv hold those rows), within the same tolerances.
  foreach(_single delta_backstepping delta_dsc_smc)
    daectl_add_metrics_regression(${_single}_metrics EXAMPLE ${_single} ARGS "--duration;2" REFERENCE ${_single}_metrics.csv
      COMPARE_ARGS "--default;1e-4:1e-12;--tol;settling_time_s=0:0.0021;--tol;max_constraint_residual_m=0:1e-9;--at-most;ida_steps=0.25:0;--at-most;ida_residual_evals=0.25:0;--at-most;ida_jacobian_evals=0.25:0;--at-most;ida_error_test_failures=0.25:20;--at-most;ida_convergence_failures=0.25:20;--ignore;wall_us_per_sample")
  endforeach()

  # pkm_compare over 2 s of the circle (seeded held disturbance, 1 kHz) against
  # tests/data/pkm_compare_metrics.csv: the same tolerances as delta_compare (the metrics are
  # bit-identical between -O1 and -O2 builds here; the SMC's sgn switching makes its chattering
  # and IDA counters the most rounding-sensitive), wall time ignored.
  daectl_add_metrics_regression(pkm_compare_metrics EXAMPLE pkm_compare ARGS "--duration;2" REFERENCE pkm_compare_metrics.csv
    COMPARE_ARGS "--default;1e-4:1e-12;--tol;chattering_index_N_per_s=1e-3:0;--at-most;ida_steps=0.25:0;--at-most;ida_residual_evals=0.25:0;--at-most;ida_jacobian_evals=0.25:0;--at-most;ida_error_test_failures=0.25:20;--at-most;ida_convergence_failures=0.25:20;--ignore;wall_us_per_sample")
  # One lap of the experiment's square (Table 1 path), from the path's start at rest.
  daectl_add_metrics_regression(pkm_compare_square_metrics EXAMPLE pkm_compare ARGS "--path;square;--laps;1;--transient;0" REFERENCE pkm_compare_square_metrics.csv
    COMPARE_ARGS "--default;1e-4:1e-12;--tol;chattering_index_N_per_s=1e-3:0;--at-most;ida_steps=0.25:0;--at-most;ida_residual_evals=0.25:0;--at-most;ida_jacobian_evals=0.25:0;--at-most;ida_error_test_failures=0.25:20;--at-most;ida_convergence_failures=0.25:20;--ignore;wall_us_per_sample")
  add_test(NAME regression.pkm_compare_network_roundtrip
    COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:pkm_compare> -DCOMPARE=$<TARGET_FILE:daectl_compare_csv>
            -DOUT=${CMAKE_BINARY_DIR}/regression/pkm_network
            -P "${CMAKE_CURRENT_SOURCE_DIR}/regression/pkm_network_roundtrip.cmake")
  set_tests_properties(regression.pkm_compare_network_roundtrip PROPERTIES LABELS regression TIMEOUT 300)
  # A full disk (ulimit -f) under --save-network keeps the old network file; under the CSV it
  # stops the run naming time, file and reason (issue 15).
  add_test(NAME example.pkm_compare.disk_full
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/regression/example_disk_full.sh" $<TARGET_FILE:pkm_compare>
            ${CMAKE_BINARY_DIR}/regression/pkm_disk_full)
  set_tests_properties(example.pkm_compare.disk_full PROPERTIES LABELS example TIMEOUT 120)
  # The metrics CSVs carry each run's name (`controller`, `variant`): compare_csv compares it as text.
  add_test(NAME regression.compare_csv_text_column
    COMMAND "${CMAKE_COMMAND}" -DCOMPARE=$<TARGET_FILE:daectl_compare_csv> -DOUT=${CMAKE_BINARY_DIR}/regression/compare_csv_text
            -P "${CMAKE_CURRENT_SOURCE_DIR}/regression/compare_csv_text_column.cmake")
  set_tests_properties(regression.compare_csv_text_column PROPERTIES LABELS regression TIMEOUT 60)
  # scripts/plot.py --strict on short runs of every comparison program and the tutorial
  # (docs/examples.md, "Plots"); skipped when no python3 has matplotlib and numpy.
  add_test(NAME example.plot_py_strict
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/regression/plot_smoke.sh" "${CMAKE_BINARY_DIR}/regression/plot_smoke"
            "${PROJECT_SOURCE_DIR}" $<TARGET_FILE:delta_compare> $<TARGET_FILE:pkm_compare>
            $<TARGET_FILE:arm_force_position> $<TARGET_FILE:user_model>)
  set_tests_properties(example.plot_py_strict PROPERTIES LABELS example TIMEOUT 300 SKIP_RETURN_CODE 77)

  # arm_force_position over 3 s (Set C continuous and Set S sampled at 1 kHz, each without and
  # with the perturbation; IDA rtol 1e-9) against tests/data/arm_force_position_*_metrics.csv.
  # Tolerances (docs/arm-force-position.md, "Regression"): torque and chattering metrics 1e-5
  # relative (10^4 rtol, as for the Delta), the torque jump 4e-4 N m absolute (the same 1e-5 of
  # the 40 N m torques: a difference of torques inherits their absolute error); Cartesian
  # errors 1e-4 relative + 1e-9 m (the position resolution rtol |X| = 0.8e-9 m), force errors
  # 1e-4 relative + 1e-5 N m^2 (atol_lambda, the weight of lambda in IDA's Newton test); the
  # settling time to two samples; the constraint residual to 1e-9 m. IDA counters to 25 %
  # (+200 Jacobians) for the sampled loop only: the continuous loop's counters change by 2-3x
  # under a 1e-4 relative change of rtol while its metrics agree to 1e-6, so they are not compared.
  set(_arm_tols "--default;1e-5:0;--tol;max_cartesian_error_m=1e-4:1e-9;--tol;rms_cartesian_error_m=1e-4:1e-9;--tol;max_force_error_Nm2=1e-4:1e-5;--tol;rms_force_error_Nm2=1e-4:1e-5;--tol;settling_time_s=0:0.0021;--tol;max_torque_jump_Nm=0:4e-4;--tol;max_constraint_residual_m=0:1e-9;--ignore;wall_us_per_sample")
  daectl_add_metrics_regression(arm_force_position_sampled_metrics EXAMPLE arm_force_position ARGS "--duration;3;--variants;sampled,sampled_pert" REFERENCE arm_force_position_sampled_metrics.csv
    COMPARE_ARGS "${_arm_tols};--at-most;ida_steps=0.25:0;--at-most;ida_residual_evals=0.25:0;--at-most;ida_jacobian_evals=0.25:200;--at-most;ida_error_test_failures=0.25:20;--at-most;ida_convergence_failures=0.25:20")
  daectl_add_metrics_regression(arm_force_position_continuous_metrics EXAMPLE arm_force_position ARGS "--duration;3;--variants;continuous,continuous_pert" REFERENCE arm_force_position_continuous_metrics.csv
    COMPARE_ARGS "${_arm_tols};--ignore;ida_steps;--ignore;ida_residual_evals;--ignore;ida_jacobian_evals;--ignore;ida_error_test_failures;--ignore;ida_convergence_failures")

  set(_expect_exit "${CMAKE_CURRENT_SOURCE_DIR}/regression/expect_exit.cmake")
  foreach(_example delta_compare delta_backstepping delta_dsc_smc arm_force_position pkm_compare)
    add_test(NAME example.${_example}.help
      COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:${_example}> "-DARGS=--help" -DEXPECT_EXIT=0
              "-DEXPECT_STDOUT=Usage: ${_example}" -P "${_expect_exit}")
    add_test(NAME example.${_example}.unknown_option
      COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:${_example}> "-DARGS=--no-such-option" -DEXPECT_EXIT=2
              "-DEXPECT_STDERR=unknown option.*Usage: ${_example}" -P "${_expect_exit}")
    add_test(NAME example.${_example}.malformed_value
      COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:${_example}> "-DARGS=--duration;ten" -DEXPECT_EXIT=2
              "-DEXPECT_STDERR=expected a finite number.*Usage" -P "${_expect_exit}")
    # A path below a regular file can never be created, even as root.
    add_test(NAME example.${_example}.unwritable_out
      COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:${_example}>
              "-DARGS=--out;${CMAKE_BINARY_DIR}/CMakeCache.txt/out;--duration;0.01" -DEXPECT_EXIT=1
              "-DEXPECT_STDERR=cannot create output directory" -P "${_expect_exit}")
    set_tests_properties(example.${_example}.help example.${_example}.unknown_option
      example.${_example}.malformed_value example.${_example}.unwritable_out PROPERTIES LABELS example TIMEOUT 60)
  endforeach()
  # The first-model tutorial (docs/model-interface.md): it builds, runs with default settings,
  # reaches the target within the 1e-4 m its slowest eigenvalue predicts after 8 s, holds the rod
  # tension at the bob's weight m_b g = 4.905 N at rest, and writes a complete CSV.
  add_test(NAME example.user_model.tutorial_runs
    COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:user_model>
            "-DARGS=--out;${CMAKE_BINARY_DIR}/regression/user_model" -DEXPECT_EXIT=0
            "-DEXPECT_STDOUT=final cart position 0\\.500[0-9]+ m .*rod tension 4\\.905[0-9] N.*wrote .*user_model\\.csv \\(8001 rows\\)"
            -P "${_expect_exit}")
  set_tests_properties(example.user_model.tutorial_runs PROPERTIES LABELS example TIMEOUT 60)
  # An unreachable reference stops the run with the time and the pose, and the CSV is left
  # as .partial (reported on stderr), never as a silently truncated .csv.
  add_test(NAME example.delta_compare.unreachable_reference_is_reported
    COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:delta_compare>
            "-DARGS=--out;${CMAKE_BINARY_DIR}/regression/unreachable;--duration;0.5;--amplitude-x;1.2"
            -DEXPECT_EXIT=1 "-DEXPECT_STDERR=t = .*P = \\(.*incomplete output left in .*\\.csv\\.partial"
            -P "${_expect_exit}")
  set_tests_properties(example.delta_compare.unreachable_reference_is_reported PROPERTIES LABELS example TIMEOUT 60)
  # In continuous mode the law runs inside the residual and the steps stall before it sees the
  # unreachable pose: the failure still names the reference (issue 15, defect 7), and a path whose
  # derivatives overflow names them instead of calling a finite pose "non-finite".
  add_test(NAME example.delta_compare.continuous_unreachable_reference_is_named
    COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:delta_compare>
            "-DARGS=--out;${CMAKE_BINARY_DIR}/regression/unreachable_continuous;--duration;0.5;--amplitude-x;1.2;--mode;continuous"
            -DEXPECT_EXIT=1 "-DEXPECT_STDERR=the reference is unavailable at t = 0.173 s.*leg 3: unreachable"
            -P "${_expect_exit}")
  add_test(NAME example.delta_compare.overflowing_path_is_named
    COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:delta_compare>
            "-DARGS=--out;${CMAKE_BINARY_DIR}/regression/overflowing_path;--duration;0.1;--omega;1e300"
            -DEXPECT_EXIT=2 "-DEXPECT_STDERR=the path's acceleration is not finite there.*Usage: delta_compare"
            -P "${_expect_exit}")
  set_tests_properties(example.delta_compare.continuous_unreachable_reference_is_named
    example.delta_compare.overflowing_path_is_named PROPERTIES LABELS example TIMEOUT 60)
  # Options that would be silently ignored or do nothing are usage errors (issue 15, defect 8);
  # the PKM's default length (one circle period) is rounded up to whole samples, not blamed on an
  # option never given; an overflowing law names the overflow, not a "non-finite ... ok" (defect 7).
  set(_usage_cases
    "arm_force_position|no_variant|--variants=|--variants"
    "arm_force_position|force_measurement_without_sampled_variant|--variants,continuous,--force-measurement,sample|applies to the sampled variants"
    "pkm_compare|network_and_save_network|--network,a.rbf,--save-network,b.rbf|with --network nothing is trained")
  foreach(_case IN LISTS _usage_cases)
    string(REPLACE "|" ";" _f "${_case}")
    list(GET _f 0 _example)
    list(GET _f 1 _name)
    list(GET _f 2 _args)
    list(GET _f 3 _expect)
    string(REPLACE "," ";" _args "${_args}")
    add_test(NAME example.${_example}.${_name}
      COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:${_example}> "-DARGS=--out;${CMAKE_BINARY_DIR}/regression/usage_${_name};${_args}"
              -DEXPECT_EXIT=2 "-DEXPECT_STDERR=${_expect}.*Usage: ${_example}" -P "${_expect_exit}")
    set_tests_properties(example.${_example}.${_name} PROPERTIES LABELS example TIMEOUT 60)
  endforeach()
  add_test(NAME example.pkm_compare.default_length_rounds_to_whole_samples
    COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:pkm_compare>
            "-DARGS=--sample-period;0.003;--out;${CMAKE_BINARY_DIR}/regression/pkm_coarse" -DEXPECT_EXIT=0
            "-DEXPECT_STDOUT=PKM circle, 4.002 s, Ts = 3 ms" -P "${_expect_exit}")
  add_test(NAME example.pkm_compare.overflowing_law_is_named
    COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:pkm_compare>
            "-DARGS=--zu;1e300;--duration;0.01;--out;${CMAKE_BINARY_DIR}/regression/pkm_overflow" -DEXPECT_EXIT=1
            "-DEXPECT_STDERR=the law's terms overflow at q = .* where the controller's model is regular" -P "${_expect_exit}")
  set_tests_properties(example.pkm_compare.default_length_rounds_to_whole_samples example.pkm_compare.overflowing_law_is_named
    PROPERTIES LABELS example TIMEOUT 60)
  # arm_force_position: a wall out of reach (x_w = 3 m: 2.16 m from the base, reach 1.85 m) and
  # a reachable wall (x_w = 2.4 m) on which the reference path leaves the workspace at
  # t = pi/2 stop the program before any simulation, naming the field, the value and the time.
  add_test(NAME example.arm_force_position.wall_out_of_reach_is_reported
    COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:arm_force_position>
            "-DARGS=--out;${CMAKE_BINARY_DIR}/regression/arm_wall_out_of_reach;--duration;0.01;--wall-x;3"
            -DEXPECT_EXIT=2 "-DEXPECT_STDERR=error: .*InclinedWall.x_intercept = 3 m .*the wall is out of reach: it passes 2.16.*Usage: arm_force_position"
            -P "${_expect_exit}")
  add_test(NAME example.arm_force_position.path_out_of_reach_is_reported
    COMMAND "${CMAKE_COMMAND}" -DEXE=$<TARGET_FILE:arm_force_position>
            "-DARGS=--out;${CMAKE_BINARY_DIR}/regression/arm_path_out_of_reach;--duration;0.01;--wall-x;2.4"
            -DEXPECT_EXIT=2 "-DEXPECT_STDERR=error: .*WallTrajectoryParams: desired path out of reach: .* at t = 1.570796327 s.*Usage: arm_force_position"
            -P "${_expect_exit}")
  set_tests_properties(example.arm_force_position.wall_out_of_reach_is_reported
    example.arm_force_position.path_out_of_reach_is_reported PROPERTIES LABELS example TIMEOUT 60)
endif()

# --- the daectl program (src/, docs/scenarios.md): tests/harness, label harness ------------------
if(TARGET daectl_cli)
  add_subdirectory(harness)
endif()

# scripts/plot.py on sweep databases and tuning histories (docs/sweeps.md and docs/tuning.md,
# "Plots"): this build's daectl runs two small sweeps (one with failed variants) and two small
# tunings (one with infeasible and failed evaluations), plot.py --strict draws them alone and the
# sweeps on shared axes, and every expected PNG must exist and be a real figure; inputs that are
# not a sweep or tuning database are refused naming the file (exit 1). Skipped when no python3
# has matplotlib and numpy.
if(TARGET daectl_sweep AND TARGET daectl_tune)
  add_test(NAME example.plot_py_studies_strict
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/regression/plot_studies.sh" "${CMAKE_BINARY_DIR}/regression/plot_studies"
            "${PROJECT_SOURCE_DIR}" $<TARGET_FILE:daectl_cli>)
  set_tests_properties(example.plot_py_studies_strict PROPERTIES LABELS example TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
add_test(NAME example.plot_py_bad_database
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/regression/plot_bad_database.sh" "${CMAKE_BINARY_DIR}/regression/plot_bad_database"
          "${PROJECT_SOURCE_DIR}")
set_tests_properties(example.plot_py_bad_database PROPERTIES LABELS example TIMEOUT 120 SKIP_RETURN_CODE 77)

# --- documentation: dangling references, machine paths (tests/docs, cmake -P only) -----------
add_subdirectory(docs)
