# The daectl program (src/, docs/scenarios.md): label harness; each test runs in seconds.
#   harness.<name>_metrics   `daectl run` of a shipped scenario over 2 s reproduces the example
#                            program's metrics (tests/data/delta_<name>_metrics.csv), with the
#                            tolerances of the Delta regressions (tests/CMakeLists.txt)
#   harness.resolved_roundtrip  run -> resolved.toml -> run gives a byte-identical CSV
#   harness.bad_input.*      exit 2, the message, no CSV
#   harness.unwritable_out   exit 1
#   harness.docs_keys        docs/scenarios.md lists exactly the keys of `daectl list`
#   harness.interrupted_by_sig{INT,TERM}, harness.failed_run_outputs  incomplete output is marked
#   harness.scenario_fuzz    mutated scenario files: refused with a line or key named, never a crash
#   harness.scenario_equals_program.<scenario>  every shipped scenario = its program run (CSV bytes)
set(_daectl $<TARGET_FILE:daectl_cli>)
set(_scenarios "${PROJECT_SOURCE_DIR}/scenarios")

# harness.<prefix>bad_input.<case>: `daectl ARGS` exits 2 with stderr matching EXPECT and writes
# no CSV (tests/harness/bad_input.cmake); the test name is appended to the list LIST.
function(daectl_add_bad_input prefix case args expect list)
  add_test(NAME harness.${prefix}bad_input.${case}
    COMMAND "${CMAKE_COMMAND}" -DDAECTL=${_daectl} "-DARGS=${args}"
            -DOUT=${CMAKE_BINARY_DIR}/harness/${prefix}bad_${case} "-DEXPECT_STDERR=${expect}"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/bad_input.cmake")
  set(${list} ${${list}} harness.${prefix}bad_input.${case} PARENT_SCOPE)
endfunction()
set(_delta_tols "--default;1e-4:1e-12;--tol;settling_time_s=0:0.0021;--tol;max_constraint_residual_m=0:1e-9;--at-most;ida_steps=0.25:0;--at-most;ida_residual_evals=0.25:0;--at-most;ida_jacobian_evals=0.25:0;--at-most;ida_error_test_failures=0.25:20;--at-most;ida_convergence_failures=0.25:20;--ignore;wall_us_per_sample")

foreach(_run backstepping dsc_smc)
  add_test(NAME harness.${_run}_figure8_metrics
    COMMAND "${CMAKE_COMMAND}" -DEXE=${_daectl}
            "-DARGS=run;${_scenarios}/delta_${_run}_figure8.toml;--set;duration_s=2"
            -DOUT=${CMAKE_BINARY_DIR}/harness/${_run}_figure8
            -DRESULT=metrics.csv
            -DREFERENCE=${PROJECT_SOURCE_DIR}/tests/data/delta_${_run}_metrics.csv
            -DCOMPARE=$<TARGET_FILE:daectl_compare_csv>
            "-DCOMPARE_ARGS=${_delta_tols}"
            -P "${PROJECT_SOURCE_DIR}/tests/regression/compare_example.cmake")
endforeach()

add_test(NAME harness.resolved_roundtrip
  COMMAND "${CMAKE_COMMAND}" -DDAECTL=${_daectl} -DSCENARIO=${_scenarios}/delta_dsc_smc_figure8_mismatch20.toml
          "-DSET=duration_s=0.5;controller.torque_limit_Nm=40;disturbance.sinusoid[0].amplitude=[0.5,0,0,0,0,0];disturbance.sinusoid[0].phase_rad=[0.3,0,0,0,0,0]"
          -DNAME=dsc_smc -DOUT=${CMAKE_BINARY_DIR}/harness/roundtrip
          -P "${CMAKE_CURRENT_SOURCE_DIR}/roundtrip.cmake")

set(_data "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(_bad_syntax_error "run;${_data}/syntax_error.toml")
set(_bad_syntax_error_expect "syntax_error\\.toml:3:[0-9]+: TOML syntax error")
set(_bad_unknown_key "run;${_data}/unknown_key.toml")
set(_bad_unknown_key_expect "unknown_key\\.toml:4:1: unknown key 'controller\\.c1_per_sec'.*did you mean 'controller\\.c1_per_s'")
set(_bad_wrong_type "run;${_data}/wrong_type.toml")
set(_bad_wrong_type_expect "wrong_type\\.toml:3:[0-9]+: integrator\\.rtol: expected a real number, got string \"tight\"")
set(_bad_out_of_range "run;${_data}/out_of_range.toml")
set(_bad_out_of_range_expect "out_of_range\\.toml:4:[0-9]+: controller\\.lambda1_per_s\\[1\\] = -1\\.0: out of range, allowed \\(0, \\+inf\\)")
set(_bad_unknown_set_key "run;${_scenarios}/delta_backstepping_figure8.toml;--set;controller.c3_per_s=[1,2,3]")
set(_bad_unknown_set_key_expect "--set controller\\.c3_per_s=\\[1,2,3\\]: unknown key 'controller\\.c3_per_s'.*did you mean 'controller\\.c[12]_per_s'")
set(_bad_unparsable_set_value "run;${_scenarios}/delta_backstepping_figure8.toml;--set;duration_s=2.0.1")
set(_bad_unparsable_set_value_expect "--set duration_s=2\\.0\\.1: duration_s: expected a real number, got string \"2\\.0\\.1\"")
# A value given by --set that is out of range is blamed on the argument, not on a line of the file.
set(_bad_out_of_range_set_value "run;${_scenarios}/delta_backstepping_figure8.toml;--set;duration_s=-1")
set(_bad_out_of_range_set_value_expect "--set duration_s=-1: duration_s = -1\\.0: out of range, allowed \\(0, \\+inf\\)")
# toml++ 3.3.0 reaches __builtin_unreachable on a non-ASCII byte where it looks for whitespace
# (found by fuzz_scenario): the loader refuses such a byte before toml++ reads the text.
set(_bad_non_ascii_outside_string "run;${_data}/non_ascii_outside_string.toml")
set(_bad_non_ascii_outside_string_expect "non_ascii_outside_string\\.toml:3:17: TOML syntax error: a non-ASCII character outside a string or a comment")
foreach(_case syntax_error unknown_key wrong_type out_of_range unknown_set_key unparsable_set_value out_of_range_set_value
        non_ascii_outside_string)
  daectl_add_bad_input("" ${_case} "${_bad_${_case}}" "${_bad_${_case}_expect}" _harness_tests)
endforeach()

# A path below a regular file can never be created, even as root.
add_test(NAME harness.unwritable_out
  COMMAND "${CMAKE_COMMAND}" -DEXE=${_daectl}
          "-DARGS=run;${_scenarios}/delta_backstepping_figure8.toml;--set;duration_s=0.01;--out;${CMAKE_BINARY_DIR}/CMakeCache.txt/out"
          -DEXPECT_EXIT=1 "-DEXPECT_STDERR=cannot create output directory" -P "${PROJECT_SOURCE_DIR}/tests/regression/expect_exit.cmake")

add_test(NAME harness.docs_keys
  COMMAND "${CMAKE_COMMAND}" -DDAECTL=${_daectl} -DDOC=${PROJECT_SOURCE_DIR}/docs/scenarios.md
          -P "${CMAKE_CURRENT_SOURCE_DIR}/docs_keys.cmake")

set_tests_properties(harness.backstepping_figure8_metrics harness.dsc_smc_figure8_metrics harness.resolved_roundtrip
  ${_harness_tests} harness.unwritable_out harness.docs_keys PROPERTIES LABELS harness TIMEOUT 120)

# SIGINT / SIGTERM stop a run with exit 130 / 143 and the CSV left .partial; a failed run into a
# folder of an earlier run reports only its own .partial and renames the earlier outputs.
foreach(_signal INT TERM)
  set(_interrupt_out ${CMAKE_BINARY_DIR}/harness/interrupt_${_signal})
  add_test(NAME harness.interrupted_by_sig${_signal}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/interrupt.sh" ${_signal} ${_interrupt_out} backstepping.csv metrics.csv --
            ${_daectl} run ${_scenarios}/delta_backstepping_figure8.toml --out ${_interrupt_out}
            --set duration_s=1000 --set output.every=1000)
  list(APPEND _harness_run_tests harness.interrupted_by_sig${_signal})
endforeach()
# The example programs stop the same way (they run through the same harness code).
if(DAECTL_BUILD_EXAMPLES)
  set(_interrupt_out ${CMAKE_BINARY_DIR}/harness/interrupt_example)
  add_test(NAME harness.example_interrupted_by_sigINT
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/interrupt.sh" INT ${_interrupt_out} arm_force_position_sampled.csv
            arm_force_position_metrics.csv -- $<TARGET_FILE:arm_force_position> --out ${_interrupt_out}
            --duration 5000 --variants sampled)
  list(APPEND _harness_run_tests harness.example_interrupted_by_sigINT)
endif()
add_test(NAME harness.failed_run_outputs
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/failed_run_outputs.sh" ${_daectl} ${_scenarios}/delta_backstepping_figure8.toml
          ${CMAKE_BINARY_DIR}/harness/failed_run_outputs)
set_tests_properties(${_harness_run_tests} harness.failed_run_outputs PROPERTIES LABELS harness TIMEOUT 60)

# Every shipped scenario against the program run it describes (1 s): the same CSV, byte for
# byte (tests/harness/scenario_equals_program.cmake).
if(DAECTL_BUILD_EXAMPLES)
  set(_equals "")
  foreach(_law backstepping dsc_smc)
    list(APPEND _equals "delta_${_law}_figure8|delta_${_law}|--duration,1|delta_${_law}.csv|${_law}"
                        "delta_${_law}_circle|delta_${_law}|--duration,1,--trajectory,circle|delta_${_law}.csv|${_law}"
                        "delta_${_law}_figure8_mismatch20|delta_${_law}|--duration,1,--mismatch,0.2|delta_${_law}.csv|${_law}")
  endforeach()
  foreach(_run dntsmc_rbf dntsmc_none smc_rbf)
    list(APPEND _equals "pkm_${_run}_circle|pkm_compare|--duration,1|pkm_compare_${_run}.csv|${_run}"
                        "pkm_${_run}_square|pkm_compare|--duration,1,--path,square|pkm_compare_${_run}.csv|${_run}")
  endforeach()
  foreach(_variant continuous continuous_robust continuous_pert sampled sampled_pert)
    list(APPEND _equals "arm_${_variant}|arm_force_position|--duration,1,--variants,${_variant}|arm_force_position_${_variant}.csv|${_variant}")
  endforeach()
  foreach(_case IN LISTS _equals)
    string(REPLACE "|" ";" _fields "${_case}")
    list(GET _fields 0 _scenario)
    list(GET _fields 1 _program)
    list(GET _fields 2 _args)
    list(GET _fields 3 _program_csv)
    list(GET _fields 4 _name)
    string(REPLACE "," ";" _args "${_args}")
    add_test(NAME harness.scenario_equals_program.${_scenario}
      COMMAND "${CMAKE_COMMAND}" -DPROGRAM=$<TARGET_FILE:${_program}> "-DPROGRAM_ARGS=${_args}" -DPROGRAM_CSV=${_program_csv}
              -DDAECTL=${_daectl} -DSCENARIO=${_scenarios}/${_scenario}.toml -DSET=duration_s=1 -DNAME=${_name}
              -DOUT=${CMAKE_BINARY_DIR}/harness/equals/${_scenario}
              -P "${CMAKE_CURRENT_SOURCE_DIR}/scenario_equals_program.cmake")
    set_tests_properties(harness.scenario_equals_program.${_scenario} PROPERTIES LABELS harness TIMEOUT 120)
  endforeach()
endif()

# A few hundred mutated scenario files (tests/harness/scenario_fuzz.cpp): each loads or is
# refused with messages naming a line or a key; a sample through daectl exits 2 with no output.
add_executable(daectl_scenario_fuzz scenario_fuzz.cpp)
target_link_libraries(daectl_scenario_fuzz PRIVATE daectl_scenario daectl_warnings)
daectl_compile_tests_at_o1(daectl_scenario_fuzz)
add_test(NAME harness.scenario_fuzz
  COMMAND daectl_scenario_fuzz ${_scenarios} ${_daectl} ${CMAKE_BINARY_DIR}/harness/fuzz)
set_tests_properties(harness.scenario_fuzz PROPERTIES LABELS harness TIMEOUT 120)

# ---------------------------------------------------------------------------------------------
# Arm on the wall (model "arm_on_wall", src/harness/arm_*; scenarios/arm_*.toml): label harness,
# each test a fraction of a second.
#   harness.arm_<variant>_metrics  `daectl run` of a variant's scenario over 3 s reproduces its
#                                  row of tests/data/arm_force_position_{sampled,continuous}_metrics.csv
#                                  with the tolerances of regression.arm_force_position_* (tests/CMakeLists.txt:
#                                  the IDA counters of the sampled loop to 25 %, of the continuous one not compared)
#   harness.arm_resolved_roundtrip run -> resolved.toml -> run: byte-identical CSV (sampled, a
#                                  measured force, noise, a decimated CSV)
#   harness.arm_bad_input.*        exit 2, the message naming the key, no output: a wall out of
#                                  reach; a measured force with mode = "continuous"
set(_arm_harness_tols "--default;1e-5:0;--tol;max_cartesian_error_m=1e-4:1e-9;--tol;rms_cartesian_error_m=1e-4:1e-9;--tol;max_force_error_Nm2=1e-4:1e-5;--tol;rms_force_error_Nm2=1e-4:1e-5;--tol;settling_time_s=0:0.0021;--tol;max_torque_jump_Nm=0:4e-4;--tol;max_constraint_residual_m=0:1e-9;--ignore;wall_us_per_sample")
set(_arm_sampled_counters "--at-most;ida_steps=0.25:0;--at-most;ida_residual_evals=0.25:0;--at-most;ida_jacobian_evals=0.25:200;--at-most;ida_error_test_failures=0.25:20;--at-most;ida_convergence_failures=0.25:20")
set(_arm_continuous_counters "--ignore;ida_steps;--ignore;ida_residual_evals;--ignore;ida_jacobian_evals;--ignore;ida_error_test_failures;--ignore;ida_convergence_failures")
set(_arm_tests "")
foreach(_variant sampled sampled_pert continuous)
  if(_variant MATCHES "^sampled")
    set(_arm_reference arm_force_position_sampled_metrics.csv)
    set(_arm_counters "${_arm_sampled_counters}")
  else()
    set(_arm_reference arm_force_position_continuous_metrics.csv)
    set(_arm_counters "${_arm_continuous_counters}")
  endif()
  add_test(NAME harness.arm_${_variant}_metrics
    COMMAND "${CMAKE_COMMAND}" -DEXE=${_daectl}
            "-DARGS=run;${_scenarios}/arm_${_variant}.toml;--set;duration_s=3"
            -DOUT=${CMAKE_BINARY_DIR}/harness/arm_${_variant}
            -DRESULT=metrics.csv
            -DREFERENCE=${PROJECT_SOURCE_DIR}/tests/data/${_arm_reference}
            -DCOMPARE=$<TARGET_FILE:daectl_compare_csv>
            "-DCOMPARE_ARGS=${_arm_harness_tols};${_arm_counters};--rows;${_variant}"
            -P "${PROJECT_SOURCE_DIR}/tests/regression/compare_example.cmake")
  list(APPEND _arm_tests harness.arm_${_variant}_metrics)
endforeach()
add_test(NAME harness.arm_resolved_roundtrip
  COMMAND "${CMAKE_COMMAND}" -DDAECTL=${_daectl} -DSCENARIO=${_scenarios}/arm_sampled_pert.toml
          "-DSET=duration_s=0.5;output.every=7;controller.force_measurement=previous;controller.sigma_slope=500;disturbance.white_noise.sigma=[0.5,0.2];disturbance.white_noise.seed=3;disturbance.sinusoid[0].phase_rad=[0.3,0]"
          -DNAME=sampled_pert -DOUT=${CMAKE_BINARY_DIR}/harness/arm_roundtrip
          -P "${CMAKE_CURRENT_SOURCE_DIR}/roundtrip.cmake")
list(APPEND _arm_tests harness.arm_resolved_roundtrip)
# x_w = 3 m: the wall passes 2.16 m from the base, the arm reaches 1.85 m (PlanarArm's check).
set(_arm_bad_wall_out_of_reach "run;${_scenarios}/arm_sampled.toml;--set;plant.wall_x_m=3")
set(_arm_bad_wall_out_of_reach_expect "--set plant\\.wall_x_m=3: plant\\.wall_x_m = 3\\.0 .*InclinedWall\\.x_intercept = 3 m .*the wall is out of reach")
set(_arm_bad_measured_force_continuous "run;${_scenarios}/arm_continuous.toml;--set;controller.force_measurement=sample")
set(_arm_bad_measured_force_continuous_expect "controller\\.force_measurement = \"sample\" with mode = \"continuous\"")
foreach(_case wall_out_of_reach measured_force_continuous)
  daectl_add_bad_input("arm_" ${_case} "${_arm_bad_${_case}}" "${_arm_bad_${_case}_expect}" _arm_tests)
endforeach()
set_tests_properties(${_arm_tests} PROPERTIES LABELS harness TIMEOUT 120)

# ---------------------------------------------------------------------------------------------
# Slider PKM (model "slider_pkm", src/harness/pkm_*; scenarios/pkm_*.toml): label harness, each
# test well under a second of simulation.
#   harness.pkm_<run>_circle_metrics  `daectl run` of a circle scenario over 2 s reproduces its row
#                                     of tests/data/pkm_compare_metrics.csv (pkm_compare's tolerances)
#   harness.pkm_dntsmc_rbf_square_metrics  one lap of the square, transient 0, against its row of
#                                     tests/data/pkm_compare_square_metrics.csv
#   harness.pkm_square_test_points    the square writes <name>_test_points.csv, 16 points
#   harness.pkm_resolved_roundtrip    run -> resolved.toml -> run: byte-identical CSV (adaptive RBF)
#   harness.pkm_bad_input.*           exit 2, the message, no output: adaptive_rbf with smc; a
#                                     network_file that does not exist
set(_pkm_tols "--default;1e-4:1e-12;--tol;chattering_index_N_per_s=1e-3:0;--at-most;ida_steps=0.25:0;--at-most;ida_residual_evals=0.25:0;--at-most;ida_jacobian_evals=0.25:0;--at-most;ida_error_test_failures=0.25:20;--at-most;ida_convergence_failures=0.25:20;--ignore;wall_us_per_sample")
set(_pkm_tests "")
foreach(_run dntsmc_rbf dntsmc_none smc_rbf)
  add_test(NAME harness.pkm_${_run}_circle_metrics
    COMMAND "${CMAKE_COMMAND}" -DEXE=${_daectl}
            "-DARGS=run;${_scenarios}/pkm_${_run}_circle.toml;--set;duration_s=2"
            -DOUT=${CMAKE_BINARY_DIR}/harness/pkm_${_run}_circle
            -DRESULT=metrics.csv
            -DREFERENCE=${PROJECT_SOURCE_DIR}/tests/data/pkm_compare_metrics.csv
            -DCOMPARE=$<TARGET_FILE:daectl_compare_csv>
            "-DCOMPARE_ARGS=${_pkm_tols};--rows;${_run}"
            -P "${PROJECT_SOURCE_DIR}/tests/regression/compare_example.cmake")
  list(APPEND _pkm_tests harness.pkm_${_run}_circle_metrics)
endforeach()
# pkm_compare --path square --laps 1 --transient 0: one lap is 6.709 s at Ts = 1 ms.
set(_pkm_one_lap "--set;reference.laps=1;--set;metrics.transient_s=0;--set;duration_s=6.709")
add_test(NAME harness.pkm_dntsmc_rbf_square_metrics
  COMMAND "${CMAKE_COMMAND}" -DEXE=${_daectl}
          "-DARGS=run;${_scenarios}/pkm_dntsmc_rbf_square.toml;${_pkm_one_lap}"
          -DOUT=${CMAKE_BINARY_DIR}/harness/pkm_dntsmc_rbf_square
          -DRESULT=metrics.csv
          -DREFERENCE=${PROJECT_SOURCE_DIR}/tests/data/pkm_compare_square_metrics.csv
          -DCOMPARE=$<TARGET_FILE:daectl_compare_csv>
          "-DCOMPARE_ARGS=${_pkm_tols};--rows;dntsmc_rbf"
          -P "${PROJECT_SOURCE_DIR}/tests/regression/compare_example.cmake")
add_test(NAME harness.pkm_square_test_points
  COMMAND "${CMAKE_COMMAND}" -DDAECTL=${_daectl} "-DARGS=run;${_scenarios}/pkm_dntsmc_rbf_square.toml;${_pkm_one_lap}"
          -DOUT=${CMAKE_BINARY_DIR}/harness/pkm_square_test_points -DNAME=dntsmc_rbf -DPASSES=1
          -P "${CMAKE_CURRENT_SOURCE_DIR}/pkm_test_points.cmake")
add_test(NAME harness.pkm_resolved_roundtrip
  COMMAND "${CMAKE_COMMAND}" -DDAECTL=${_daectl} -DSCENARIO=${_scenarios}/pkm_dntsmc_rbf_square.toml
          "-DSET=duration_s=0.5;output.every=7;compensator.kind=adaptive_rbf;compensator.adapt_rate=0.5;compensator.leakage_per_s=0.1;controller.intermediate_rate=filtered;disturbance.sinusoid[0].amplitude=[0.5,0,0.01];disturbance.sinusoid[0].frequency_rad_per_s=20;disturbance.sinusoid[0].phase_rad=[0,0.3,0]"
          -DNAME=dntsmc_rbf -DOUT=${CMAKE_BINARY_DIR}/harness/pkm_roundtrip
          -P "${CMAKE_CURRENT_SOURCE_DIR}/roundtrip.cmake")
list(APPEND _pkm_tests harness.pkm_dntsmc_rbf_square_metrics harness.pkm_square_test_points harness.pkm_resolved_roundtrip)
# A missing network file is bad input like any other value: exit 2 and nothing runs.
set(_pkm_bad_adaptive_with_smc "run;${_scenarios}/pkm_smc_rbf_circle.toml;--set;compensator.kind=adaptive_rbf")
set(_pkm_bad_adaptive_with_smc_expect "compensator\\.kind = \"adaptive_rbf\" needs controller\\.kind = \"dntsmc\", got controller\\.kind = \"smc\"")
set(_pkm_bad_missing_network_file "run;${_scenarios}/pkm_dntsmc_rbf_circle.toml;--set;compensator.network_file=\"${CMAKE_BINARY_DIR}/harness/no_such_network.rbf\"")
set(_pkm_bad_missing_network_file_expect "compensator\\.network_file = \"[^\"]*no_such_network\\.rbf\": rbf file '[^']*no_such_network\\.rbf': cannot open for reading")
foreach(_case adaptive_with_smc missing_network_file)
  daectl_add_bad_input("pkm_" ${_case} "${_pkm_bad_${_case}}" "${_pkm_bad_${_case}_expect}" _pkm_tests)
endforeach()
set_tests_properties(${_pkm_tests} PROPERTIES LABELS harness TIMEOUT 120)

# ---------------------------------------------------------------------------------------------
# Sweeps (`daectl sweep`, src/sweep/, docs/sweeps.md; specs in tests/harness/data/sweeps/): label
# harness, each test a few seconds at most. The scripts read the databases with the sqlite3
# program (Debian: sqlite3).
#   harness.sweep_unit              the draws' moments and bounds, determinism of (seed, k), the
#                                   grid product order, spec errors (sweep_sampler_test.cpp); the
#                                   thread pool and the database without the CLI (sweep_engine_test.cpp)
#   harness.sweep_bad_input.*       a bad spec: exit 2 naming file:line:column and the key, nothing written
#   harness.sweep_threads           --threads 1 and --threads 2: equal databases (wall times aside)
#   harness.sweep_resume            SIGKILL mid-sweep, then the same command: the uninterrupted run's database
#   harness.sweep_lock              a second sweep on a running one's folder refuses; SIGTERM keeps the finished
#   harness.sweep_failed_variant    failing variants recorded with reason and time, the others complete, exit 1
#   harness.sweep_changed_spec      the same command again runs nothing; another spec on the folder is refused
#   harness.sweep_busy_reader       an sqlite3 reader holds sweep.sqlite as daectl opens it: daectl waits, then runs
#   harness.sweep_outputs           summary, --export-csv, worst variants, `--variant K --resolved` = daectl run
#   harness.sweep_worst_metric      a misspelt worst_metrics name stops the sweep early (exit 2); the fix resumes
#   harness.sweep_example_spec.*    scenarios/sweeps/delta_*_mass_mismatch.toml load; their variants resolve
#   harness.sweep_mpi_equals_threads  mpirun -n 2 and -n 3: the database of --threads 1 (with MPI only)
#   harness.sweep_mpi_resume        rank 0 killed mid-sweep under mpirun, then mpirun again: the uninterrupted database
if(TARGET daectl_sweep)
  set(_sweeps "${CMAKE_CURRENT_SOURCE_DIR}/data/sweeps")
  add_executable(daectl_sweep_unit_test sweep_sampler_test.cpp sweep_engine_test.cpp)
  target_link_libraries(daectl_sweep_unit_test PRIVATE daectl_sweep GTest::gtest_main daectl_warnings)
  daectl_compile_tests_at_o1(daectl_sweep_unit_test)
  # The binary also holds the tuner's tests (below, harness.tune_unit); each ctest entry runs its own.
  add_test(NAME harness.sweep_unit COMMAND daectl_sweep_unit_test --gtest_filter=-Tune*)
  set(_sweep_tests harness.sweep_unit)

  set(_sweep_bad_unknown_key_expect "bad_unknown_key\\.toml:9:1: sweep\\.vary\\.\"plant\\.masss\": unknown key 'plant\\.masss'")
  set(_sweep_bad_unknown_sweep_key_expect "bad_unknown_sweep_key\\.toml:6:1: unknown key 'sweep\\.sample'; did you mean 'samples'\\?")
  set(_sweep_bad_distribution_expect "bad_distribution\\.toml:9:37: sweep\\.vary\\.\"plant\\.mismatch\"\\.distribution = \"unifrom\": unknown distribution; did you mean 'uniform'\\?")
  set(_sweep_bad_low_high_expect "bad_low_high\\.toml:9:54: sweep\\.vary\\.\"plant\\.mismatch\": low = 0\\.3 > high = 0\\.2")
  set(_sweep_bad_missing_field_expect "bad_missing_field\\.toml:9:1: sweep\\.vary\\.\"plant\\.mismatch\": missing 'std'")
  set(_sweep_bad_out_of_range_expect "bad_out_of_range\\.toml:9:54: sweep\\.vary\\.\"plant\\.mismatch\"\\.low: plant\\.mismatch = -1\\.5: out of range, allowed \\(-1, \\+inf\\)")
  set(_sweep_bad_empty_grid_expect "bad_empty_grid\\.toml:9:59: sweep\\.vary\\.\"controller\\.c1_per_s\"\\.values: a grid of zero values")
  set(_sweep_bad_zero_samples_expect "bad_zero_samples\\.toml:6:11: sweep\\.samples = 0: must be at least 1")
  set(_sweep_bad_integer_key_expect "bad_integer_key\\.toml:9:68: sweep\\.vary\\.\"disturbance\\.white_noise\\.seed\"\\.low: disturbance\\.white_noise\\.seed: expected an integer, got real 0\\.5")
  foreach(_case unknown_key unknown_sweep_key distribution low_high missing_field out_of_range empty_grid zero_samples integer_key)
    daectl_add_bad_input("sweep_" ${_case} "sweep;${_sweeps}/bad_${_case}.toml" "${_sweep_bad_${_case}_expect}" _sweep_tests)
  endforeach()
  # --set of the [sweep] table: checked like the file's keys, blamed on the argument.
  daectl_add_bad_input("sweep_" set_zero_samples "sweep;${_sweeps}/small.toml;--set;sweep.samples=0"
                       "--set sweep\\.samples=0: sweep\\.samples must be an integer >= 1, got '0'" _sweep_tests)
  daectl_add_bad_input("sweep_" set_vary "sweep;${_sweeps}/small.toml;--set;sweep.vary.x=1"
                       "--set sweep\\.vary\\.x=1: of the \\[sweep\\] table only sweep\\.seed, sweep\\.samples and sweep\\.worst can be set" _sweep_tests)

  foreach(_law dsc_smc backstepping)
    add_test(NAME harness.sweep_example_spec.${_law}
      COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sweep_example_spec.sh" ${_daectl}
              ${_scenarios}/sweeps/delta_${_law}_mass_mismatch.toml ${CMAKE_BINARY_DIR}/harness/sweep/example_spec_${_law})
    list(APPEND _sweep_tests harness.sweep_example_spec.${_law})
  endforeach()

  find_program(DAECTL_SQLITE3 sqlite3)
  if(DAECTL_SQLITE3)
    set(_sweep_out ${CMAKE_BINARY_DIR}/harness/sweep)
    add_test(NAME harness.sweep_worst_metric
      COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sweep_worst_metric.sh" ${_daectl} ${_sweeps}/bad_worst_metric.toml
              ${_sweeps}/small.toml ${_sweep_out}/worst_metric)
    list(APPEND _sweep_tests harness.sweep_worst_metric)
    foreach(_case "threads|small" "resume|long" "lock|long" "failed|failing" "changed_spec|small" "outputs|small")
      string(REPLACE "|" ";" _fields "${_case}")
      list(GET _fields 0 _test)
      list(GET _fields 1 _spec)
      set(_name harness.sweep_${_test})
      if(_test STREQUAL "failed")
        set(_name harness.sweep_failed_variant)
      endif()
      add_test(NAME ${_name}
        COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sweep_${_test}.sh" ${_daectl} ${_sweeps}/${_spec}.toml ${_sweep_out}/${_test})
      list(APPEND _sweep_tests ${_name})
    endforeach()
    # A reader (sqlite3, a plot script) holding DIR/sweep.sqlite when daectl opens it to resume:
    # daectl waits for it instead of failing with "database is locked" (db_busy_reader.sh).
    # daectl tune creates its database afresh, so no reader can hold it beforehand; it has the
    # same busy timeout (src/tune/history_database.cpp) for one that opens it in the first moment.
    add_test(NAME harness.sweep_busy_reader
      COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/db_busy_reader.sh" ${_daectl} sweep ${_sweeps}/small.toml ${_sweep_out}/busy_reader)
    list(APPEND _sweep_tests harness.sweep_busy_reader)
    # Under MPI (DAECTL_WITH_MPI, src/CMakeLists.txt): the same databases from 1 and 2 worker
    # ranks, and a resume after rank 0 is killed. CI runs as root on 2 cores: OpenMPI needs
    # --allow-run-as-root and --oversubscribe (3 ranks on 2 slots).
    if(DAECTL_WITH_MPI AND MPIEXEC_EXECUTABLE)
      set(_mpirun "${MPIEXEC_EXECUTABLE}")
      execute_process(COMMAND "${MPIEXEC_EXECUTABLE}" --version OUTPUT_VARIABLE _mpi_version ERROR_QUIET)
      if(_mpi_version MATCHES "Open MPI|OpenRTE")
        list(APPEND _mpirun --allow-run-as-root --oversubscribe)
      endif()
      add_test(NAME harness.sweep_mpi_equals_threads
        COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sweep_threads.sh" ${_daectl} ${_sweeps}/small.toml ${_sweep_out}/mpi_threads ${_mpirun})
      add_test(NAME harness.sweep_mpi_resume
        COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sweep_resume.sh" ${_daectl} ${_sweeps}/long.toml ${_sweep_out}/mpi_resume ${_mpirun} -n 3)
      list(APPEND _sweep_tests harness.sweep_mpi_equals_threads harness.sweep_mpi_resume)
    endif()
  else()
    message(STATUS "daectl: the sweep database tests are skipped: the sqlite3 program is not installed (Debian: sqlite3)")
  endif()
  set_tests_properties(${_sweep_tests} PROPERTIES LABELS harness TIMEOUT 60)
endif()

# ---------------------------------------------------------------------------------------------
# Determinism and a full disk (issue 15; docs/testing.md, "Determinism", "Fault injection"):
#   harness.run_twice_identical.<robot>  the same scenario and seed with white noise on, run twice
#                                        (once from another directory, LC_ALL=C): the same CSV,
#                                        byte for byte; another seed: a different CSV
#   harness.disk_full                    under `ulimit -f 64` (KiB) the run exits 1 naming the
#                                        time, the file and EFBIG; only the .partial CSV is left
set(_twice_cases
  "delta|delta_dsc_smc_figure8|dsc_smc|disturbance.white_noise.seed|duration_s=0.5"
  "pkm|pkm_dntsmc_rbf_circle|dntsmc_rbf|disturbance.white_noise.seed|duration_s=0.5"
  "arm|arm_sampled|sampled|disturbance.white_noise.seed|duration_s=0.5+disturbance.white_noise.sigma=[0.5,0.2]")
set(_determinism_tests "")
foreach(_case IN LISTS _twice_cases)
  string(REPLACE "|" ";" _fields "${_case}")
  list(GET _fields 0 _robot)
  list(GET _fields 1 _scenario)
  list(GET _fields 2 _name)
  list(GET _fields 3 _seed_key)
  list(GET _fields 4 _sets)
  string(REPLACE "+" ";" _sets "${_sets}")  # "+" between the --set values (a value may hold a comma)
  set(_set_args "")
  foreach(_s IN LISTS _sets)
    list(APPEND _set_args --set ${_s})
  endforeach()
  add_test(NAME harness.run_twice_identical.${_robot}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run_twice_identical.sh" ${_daectl} ${_scenarios}/${_scenario}.toml ${_name}
            ${_seed_key} ${CMAKE_BINARY_DIR}/harness/run_twice/${_robot} ${_set_args})
  list(APPEND _determinism_tests harness.run_twice_identical.${_robot})
endforeach()
add_test(NAME harness.disk_full
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/disk_full.sh" ${_daectl} ${_scenarios}/delta_backstepping_figure8.toml backstepping
          ${CMAKE_BINARY_DIR}/harness/disk_full)
set_tests_properties(${_determinism_tests} harness.disk_full PROPERTIES LABELS harness TIMEOUT 120)

# ---------------------------------------------------------------------------------------------
# Gain tuning (`daectl tune`, src/tune/, docs/tuning.md; built with NLopt, DAECTL_WITH_NLOPT;
# specs in tests/harness/tune_data/): label harness.
#   harness.tune_unit            the optimiser driver on analytic functions with known minima
#                                (tune_optimiser_test.cpp, in daectl_sweep_unit_test): a log-scaled
#                                gain's optimum to 0.1 %, the global stage leaving the start's basin,
#                                a constrained optimum, failing regions, no feasible point, seeds;
#                                and on a simulated plant with a known optimum (tune_known_optimum_test.cpp):
#                                the oscillator under PD, mean and worst of an LQ cost, the LQR gains found
#   harness.tune_bad_input.*     a bad [tune] table: exit 2 naming file:line:column and the key, nothing written
#   harness.tune_end_to_end      a small Delta tuning: tuned.toml runs with `daectl run`, and its worst-case
#                                objective recomputed from those runs equals the recorded one and is
#                                at most the default gains' (recomputed the same way)
#   harness.tune_threads         --threads 1 and --threads 2: identical evaluation histories
#   harness.tune_infeasible      bounds with no feasible gain set: exit 1 and the message; the history kept
#   harness.tune_unknown_metric  a misspelt objective metric: exit 2 naming it and listing the metrics
#   harness.tune_interrupt       SIGINT / SIGTERM mid-tuning: exit 130 / 143, the finished evaluations kept
#   harness.tune_example_spec.*  scenarios/tuning/*.toml load and resolve (one evaluation on one short plant);
#                                the PKM study's SMC-baseline sweep has its training plants
if(TARGET daectl_tune)
  target_sources(daectl_sweep_unit_test PRIVATE tune_optimiser_test.cpp tune_known_optimum_test.cpp)
  target_link_libraries(daectl_sweep_unit_test PRIVATE daectl_tune daectl::sim)
  # The known-optimum case simulates tests/models/oscillator.hpp (included from the source root).
  set_source_files_properties(tune_known_optimum_test.cpp PROPERTIES INCLUDE_DIRECTORIES "${PROJECT_SOURCE_DIR}")
  add_test(NAME harness.tune_unit COMMAND daectl_sweep_unit_test --gtest_filter=Tune*)
  set(_tune_tests harness.tune_unit)
  set(_tune_data "${CMAKE_CURRENT_SOURCE_DIR}/tune_data")
  set(_tune_bad_unknown_tune_key_expect "bad_unknown_tune_key\\.toml:30:1: unknown key 'tune\\.budgets'; did you mean 'budget'\\?")
  set(_tune_bad_unknown_gain_expect "bad_unknown_gain\\.toml:35:1: tune\\.gains\\.\"controller\\.epsilonn\": unknown key 'controller\\.epsilonn' \\(controller kind \"dsc_smc\"\\); did you mean 'controller\\.epsilon'\\?")
  set(_tune_bad_bounds_expect "bad_bounds\\.toml:35:37: tune\\.gains\\.\"controller\\.epsilon\": low = 2\\.0 >= high = 1\\.0 \\(need low < high\\)")
  set(_tune_bad_scale_expect "bad_scale\\.toml:35:63: tune\\.gains\\.\"controller\\.epsilon\"\\.scale: \"logarithmic\": unknown scale \\(allowed: linear, log\\)")
  set(_tune_bad_log_low_expect "bad_log_low\\.toml:35:37: tune\\.gains\\.\"controller\\.epsilon\"\\.low = 0\\.0: a log scale needs low > 0")
  set(_tune_bad_out_of_range_expect "bad_out_of_range\\.toml:36:38: tune\\.gains\\.\"controller\\.lambda1_per_s\"\\.low: controller\\.lambda1_per_s\\[0\\] = -1\\.0: out of range, allowed \\(0, \\+inf\\)")
  set(_tune_bad_gain_in_sweep_expect "bad_gain_in_sweep\\.toml:36:1: tune\\.gains\\.\"plant\\.mismatch\": 'plant\\.mismatch' also varies in \\[sweep\\.vary\\]")
  set(_tune_bad_no_objective_expect "bad_no_objective\\.toml:28:1: tune: missing 'objective'")
  set(_tune_bad_aggregate_expect "bad_aggregate\\.toml:31:22: tune\\.aggregate = \"worstcase\": unknown \\(allowed: worst, mean\\)")
  foreach(_case unknown_tune_key unknown_gain bounds scale log_low out_of_range gain_in_sweep no_objective aggregate)
    daectl_add_bad_input("tune_" ${_case} "tune;${_tune_data}/bad_${_case}.toml" "${_tune_bad_${_case}_expect}" _tune_tests)
  endforeach()
  daectl_add_bad_input("tune_" set_budget "tune;${_tune_data}/small.toml;--set;tune.budget=0"
                       "--set tune\\.budget=0: tune\\.budget must be an integer >= 1, got '0'" _tune_tests)
  set(_tune_out ${CMAKE_BINARY_DIR}/harness/tune)
  foreach(_test end_to_end threads infeasible unknown_metric interrupt)
    add_test(NAME harness.tune_${_test}
      COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/tune_${_test}.sh" ${_daectl} ${_tune_data} ${_tune_out}/${_test})
    list(APPEND _tune_tests harness.tune_${_test})
  endforeach()
  # The shipped tuning specs (scenarios/tuning/) load and resolve: a one-evaluation trial on one
  # short plant (tune_example_spec.sh), not the study; the PKM's SMC-baseline sweep draws the same plants.
  add_test(NAME harness.tune_example_spec.delta_dsc_smc_worst_case
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/tune_example_spec.sh" ${_daectl}
            ${_scenarios}/tuning/delta_dsc_smc_worst_case.toml ${_tune_out}/example_spec_delta "duration_s=0.2 metrics.transient_s=0.1")
  add_test(NAME harness.tune_example_spec.pkm_dntsmc_circle
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/tune_example_spec.sh" ${_daectl}
            ${_scenarios}/tuning/pkm_dntsmc_circle.toml ${_tune_out}/example_spec_pkm "duration_s=0.2 metrics.transient_s=0.1"
            ${_scenarios}/tuning/pkm_smc_rbf_circle_plants.toml)
  add_test(NAME harness.tune_example_spec.arm_sampled_force
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/tune_example_spec.sh" ${_daectl}
            ${_scenarios}/tuning/arm_sampled_force.toml ${_tune_out}/example_spec_arm "duration_s=0.2 metrics.transient_s=0.1 metrics.torque_jump_from_s=0.1"
            - 1)  # its default gains (Set S's k_sigma = 1000) are infeasible: the study's point
  list(APPEND _tune_tests harness.tune_example_spec.delta_dsc_smc_worst_case harness.tune_example_spec.pkm_dntsmc_circle
       harness.tune_example_spec.arm_sampled_force)
  set_tests_properties(${_tune_tests} PROPERTIES LABELS harness TIMEOUT 120)
else()
  # Without NLopt `daectl tune` exists and says what is missing (exit 2).
  add_test(NAME harness.tune_not_built
    COMMAND "${CMAKE_COMMAND}" -DEXE=${_daectl} "-DARGS=tune;x.toml" -DEXPECT_EXIT=2
            "-DEXPECT_STDERR=daectl tune. is not built into this daectl: it needs NLopt" -P "${PROJECT_SOURCE_DIR}/tests/regression/expect_exit.cmake")
  set_tests_properties(harness.tune_not_built PROPERTIES LABELS harness TIMEOUT 60)
endif()
