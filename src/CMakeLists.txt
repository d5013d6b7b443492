# The offline simulation harness beside the header-only library (docs/scenarios.md):
#
#   daectl_harness   static library: experiments as plain C++ values, their key tables, run()
#                    (daectl::sim only: no TOML, no CLI); the Delta example programs use its
#                    CSV schema, so it is built whenever the examples or the program are
#   daectl_scenario  static library: TOML scenario files <-> experiments (toml++)
#   daectl_sweep     static library: sweeps of scenarios (docs/sweeps.md): the spec and its
#                    samplers, the thread pool, the SQLite results (toml++, SQLite3, threads);
#                    it goes through scenario::load_text/run and instantiates no model itself
#   daectl_tune      static library: gain tuning over a sweep's plants (docs/tuning.md): the
#                    [tune] spec, the NLopt optimiser driver, the history database (NLopt)
#   daectl_cli       the `daectl` program (CLI11), installed to bin/
#
# None of these is exported: daectl::daectl and daectl::sim pull no TOML or CLI dependency.

add_library(daectl_harness STATIC
  harness/arm_run.cpp
  harness/arm_schema.cpp
  harness/delta_run.cpp
  harness/delta_schema.cpp
  harness/key_table.cpp
  harness/pkm_run.cpp
  harness/pkm_schema.cpp
  harness/output_files.cpp
  harness/stop_signal.cpp)
target_include_directories(daectl_harness PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(daectl_harness PUBLIC daectl::sim PRIVATE daectl_warnings)

if(NOT DAECTL_BUILD_HARNESS)
  return()
endif()

find_package(tomlplusplus 3 QUIET)
find_package(CLI11 2 QUIET)
if(NOT tomlplusplus_FOUND OR NOT CLI11_FOUND)
  set(_missing "")
  if(NOT tomlplusplus_FOUND)
    list(APPEND _missing "toml++ (Debian: libtomlplusplus-dev)")
  endif()
  if(NOT CLI11_FOUND)
    list(APPEND _missing "CLI11 (Debian: libcli11-dev)")
  endif()
  string(REPLACE ";" ", " _missing "${_missing}")
  message(STATUS "daectl: the daectl program is not built: ${_missing} not found. "
                 "Install libtomlplusplus-dev libcli11-dev (scripts/install-deps.sh does) or set -DDAECTL_BUILD_HARNESS=OFF.")
  unset(_missing)
  return()
endif()

add_library(daectl_scenario STATIC scenario/scenario.cpp)
target_link_libraries(daectl_scenario PUBLIC daectl_harness PRIVATE tomlplusplus::tomlplusplus daectl_warnings)

add_executable(daectl_cli main.cpp)
set_target_properties(daectl_cli PROPERTIES OUTPUT_NAME daectl)
target_link_libraries(daectl_cli PRIVATE daectl_scenario CLI11::CLI11 daectl_warnings)

# `daectl sweep` needs SQLite (Debian: libsqlite3-dev); without it the program is built without
# the subcommand and configuring says so.
find_package(SQLite3 QUIET)
find_package(Threads REQUIRED)
if(SQLite3_FOUND)
  add_library(daectl_sweep STATIC
    sweep/database.cpp
    sweep/engine.cpp
    sweep/sampler.cpp
    sweep/spec.cpp
    sweep/spec_problems.cpp
    sweep/sweep_command.cpp)
  target_link_libraries(daectl_sweep PUBLIC daectl_scenario Threads::Threads
                                     PRIVATE tomlplusplus::tomlplusplus SQLite::SQLite3 daectl_warnings)
  # MPI (Debian: libopenmpi-dev): `mpirun -n K daectl sweep ...` runs the variants on K - 1 ranks.
  # Only the C API is used (from C++): no MPI C++ bindings.
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX QUIET)
  option(DAECTL_WITH_MPI "daectl sweep over MPI ranks (mpirun); needs MPI" ${MPI_CXX_FOUND})
  if(DAECTL_WITH_MPI)
    if(NOT MPI_CXX_FOUND)
      message(FATAL_ERROR "daectl: DAECTL_WITH_MPI is ON but MPI was not found (Debian: libopenmpi-dev)")
    endif()
    target_sources(daectl_sweep PRIVATE sweep/mpi_pool.cpp)
    target_link_libraries(daectl_sweep PRIVATE MPI::MPI_CXX)
    target_compile_definitions(daectl_sweep PRIVATE DAECTL_WITH_MPI=1)
  else()
    message(STATUS "daectl: `daectl sweep` runs threaded only: MPI not found or DAECTL_WITH_MPI=OFF (Debian: libopenmpi-dev)")
  endif()
  target_link_libraries(daectl_cli PRIVATE daectl_sweep)
  target_compile_definitions(daectl_cli PRIVATE DAECTL_WITH_SWEEP=1)

  # `daectl tune` (docs/tuning.md) needs NLopt's C++ API (Debian: libnlopt-cxx-dev); without it
  # `daectl tune` says what is missing. Only daectl_tune links it. Debian's libnlopt-dev (C) and
  # libnlopt-cxx-dev both ship an NLoptConfig.cmake, and nlopt.hpp (inline wrappers of the C API)
  # comes with the latter only, so it is looked for as well.
  find_package(NLopt QUIET)
  find_path(DAECTL_NLOPT_HPP_DIR nlopt.hpp HINTS ${NLOPT_INCLUDE_DIRS})
  set(_nlopt_usable OFF)
  if(NLopt_FOUND AND DAECTL_NLOPT_HPP_DIR AND (TARGET NLopt::nlopt_cxx OR TARGET NLopt::nlopt))
    set(_nlopt_usable ON)
  endif()
  option(DAECTL_WITH_NLOPT "daectl tune: gain tuning with NLopt; needs NLopt's C++ header" ${_nlopt_usable})
  if(DAECTL_WITH_NLOPT)
    if(NOT _nlopt_usable)
      message(FATAL_ERROR "daectl: DAECTL_WITH_NLOPT is ON but NLopt with nlopt.hpp was not found (Debian: libnlopt-cxx-dev)")
    endif()
    if(TARGET NLopt::nlopt_cxx)
      set(_nlopt NLopt::nlopt_cxx)
    else()
      set(_nlopt NLopt::nlopt)
    endif()
    add_library(daectl_tune STATIC
      tune/history_database.cpp
      tune/optimiser.cpp
      tune/robust_objective.cpp
      tune/spec.cpp
      tune/tune_command.cpp)
    target_link_libraries(daectl_tune PUBLIC daectl_sweep
                                      PRIVATE ${_nlopt} tomlplusplus::tomlplusplus SQLite::SQLite3 daectl_warnings)
    target_link_libraries(daectl_cli PRIVATE daectl_tune)
    target_compile_definitions(daectl_cli PRIVATE DAECTL_WITH_TUNE=1)
    unset(_nlopt)
  else()
    message(STATUS "daectl: `daectl tune` is not built: NLopt (with nlopt.hpp) not found or DAECTL_WITH_NLOPT=OFF. Install libnlopt-cxx-dev (scripts/install-deps.sh does).")
  endif()
  unset(_nlopt_usable)
else()
  message(STATUS "daectl: `daectl sweep` is not built: SQLite3 not found. Install libsqlite3-dev (scripts/install-deps.sh does).")
endif()

if(DAECTL_INSTALL)
  install(TARGETS daectl_cli RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()
