# daectl — header-only C++20 library: constrained robot models as DAEs, controllers, and a
# SUNDIALS IDA adapter. See docs/design.md §4 for the export layout.
#
# Targets:
#   daectl::daectl  core headers, Eigen only
#   daectl::sim     core + SUNDIALS (IDA, serial N_Vector, dense matrix and linear solver)
#
# Usable via find_package(daectl) after installation or via add_subdirectory().

# 3.21: PROJECT_IS_TOP_LEVEL. Tested with 3.25 (Debian 12).
cmake_minimum_required(VERSION 3.21...3.25)

project(daectl
  VERSION 0.1.0
  DESCRIPTION "Header-only C++20 DAE models and controllers for constrained robots"
  LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---------------------------------------------------------------------------------------------
# Options (tests, examples, benchmarks and warnings only when we are the top-level project)
# ---------------------------------------------------------------------------------------------
option(DAECTL_BUILD_TESTS      "Build daectl tests"      ${PROJECT_IS_TOP_LEVEL})
option(DAECTL_BUILD_EXAMPLES   "Build daectl examples"   ${PROJECT_IS_TOP_LEVEL})
option(DAECTL_BUILD_BENCHMARKS "Build daectl benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(DAECTL_WERROR           "Treat warnings as errors on daectl's own targets" OFF)
option(DAECTL_INSTALL          "Generate daectl install rules" ON)
option(DAECTL_BUILD_HARNESS    "Build the daectl program (scenario files; needs toml++ and CLI11)" ${PROJECT_IS_TOP_LEVEL})

if(PROJECT_IS_TOP_LEVEL)
  get_property(_daectl_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
  if(NOT _daectl_multi_config AND NOT CMAKE_BUILD_TYPE)
    message(STATUS "daectl: no build type given, defaulting to Release")
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
    set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
  endif()
  unset(_daectl_multi_config)
endif()
# Note for add_subdirectory() users: the Eigen3::Eigen and SUNDIALS::* imported targets found
# below stay local to this directory, which is enough: CMake resolves the names linked by
# daectl/daectl_sim in this directory's scope (checked by the consumer_add_subdirectory test).

# ---------------------------------------------------------------------------------------------
# Version header consistency: include/daectl/version.hpp is hand-written and must agree with
# project(VERSION).
# ---------------------------------------------------------------------------------------------
file(STRINGS "${PROJECT_SOURCE_DIR}/include/daectl/version.hpp" _daectl_version_lines
  REGEX "^#define DAECTL_VERSION_(MAJOR|MINOR|PATCH|STRING) ")
foreach(_part MAJOR MINOR PATCH)
  set(_daectl_hdr_${_part} "")
  foreach(_line IN LISTS _daectl_version_lines)
    if(_line MATCHES "^#define DAECTL_VERSION_${_part} +([0-9]+)")
      set(_daectl_hdr_${_part} "${CMAKE_MATCH_1}")
    endif()
  endforeach()
endforeach()
set(_daectl_hdr_string "")
foreach(_line IN LISTS _daectl_version_lines)
  if(_line MATCHES "^#define DAECTL_VERSION_STRING +\"([^\"]*)\"")
    set(_daectl_hdr_string "${CMAKE_MATCH_1}")
  endif()
endforeach()
set(_daectl_hdr_version "${_daectl_hdr_MAJOR}.${_daectl_hdr_MINOR}.${_daectl_hdr_PATCH}")
if(NOT _daectl_hdr_version STREQUAL PROJECT_VERSION OR
   NOT _daectl_hdr_string STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR
    "include/daectl/version.hpp says ${_daectl_hdr_version} (string \"${_daectl_hdr_string}\") "
    "but project(VERSION) is ${PROJECT_VERSION}; update one of them.")
endif()
unset(_daectl_hdr_string)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  "${PROJECT_SOURCE_DIR}/include/daectl/version.hpp")
unset(_daectl_version_lines)
unset(_daectl_hdr_version)

# ---------------------------------------------------------------------------------------------
# Dependencies (Debian packages only: libeigen3-dev, libsundials-dev)
# ---------------------------------------------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
set(DAECTL_SUNDIALS_COMPONENTS ida nvecserial sunlinsoldense sunmatrixdense)
find_package(SUNDIALS CONFIG REQUIRED COMPONENTS ${DAECTL_SUNDIALS_COMPONENTS})
# The history shift of sampled loops (sim/ida_stepper.hpp) reads IDA's internal memory layout,
# which daectl supports for SUNDIALS 6.x only (tested: 6.4.1). With another major version the
# loops re-initialize IDA at every sample instead (correct, several times slower), and
# LoopResult::restart_policy says so at run time.
if(SUNDIALS_VERSION VERSION_GREATER_EQUAL 6 AND SUNDIALS_VERSION VERSION_LESS 7)
  message(STATUS "daectl: SUNDIALS ${SUNDIALS_VERSION}: IDA history shift supported (default restart policy)")
else()
  message(WARNING "daectl: SUNDIALS ${SUNDIALS_VERSION} is not 6.x: the IDA history shift is not supported; "
                  "sampled loops re-initialize IDA at every sample instead (slower). Tested: SUNDIALS 6.4.1.")
endif()
# Space-separated copy for the generated daectlConfig.cmake (readability of the installed file).
string(REPLACE ";" " " DAECTL_SUNDIALS_COMPONENTS_SPACED "${DAECTL_SUNDIALS_COMPONENTS}")

# ---------------------------------------------------------------------------------------------
# Targets
# ---------------------------------------------------------------------------------------------
add_library(daectl INTERFACE)
add_library(daectl::daectl ALIAS daectl)
target_compile_features(daectl INTERFACE cxx_std_20)
target_include_directories(daectl INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(daectl INTERFACE Eigen3::Eigen)

add_library(daectl_sim INTERFACE)
add_library(daectl::sim ALIAS daectl_sim)
set_target_properties(daectl_sim PROPERTIES EXPORT_NAME sim)
target_link_libraries(daectl_sim INTERFACE
  daectl
  SUNDIALS::ida
  SUNDIALS::nvecserial
  SUNDIALS::sunlinsoldense
  SUNDIALS::sunmatrixdense)

# Warning flags for daectl's own tests/examples/benchmarks. Not exported, never installed.
if(PROJECT_IS_TOP_LEVEL)
  add_library(daectl_warnings INTERFACE)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(daectl_warnings INTERFACE -Wall -Wextra -Wpedantic
      $<$<BOOL:${DAECTL_WERROR}>:-Werror>)
  elseif(MSVC)
    target_compile_options(daectl_warnings INTERFACE /W4 $<$<BOOL:${DAECTL_WERROR}>:/WX>)
  endif()
endif()

# ---------------------------------------------------------------------------------------------
# Install + package config (share/cmake/daectl, architecture independent)
# ---------------------------------------------------------------------------------------------
if(DAECTL_INSTALL)
  set(DAECTL_INSTALL_CMAKEDIR "${CMAKE_INSTALL_DATADIR}/cmake/daectl"
    CACHE STRING "Install directory for daectl's CMake package files")

  install(TARGETS daectl daectl_sim EXPORT daectlTargets)
  # Every header, the private ones under */detail/ included: the API headers include them. What
  # is API is said in docs/architecture.md ("API and private headers"); the API reference
  # (docs/Doxyfile.in) leaves detail/ out.
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/"
    DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
    FILES_MATCHING PATTERN "*.hpp")
  install(EXPORT daectlTargets
    NAMESPACE daectl::
    DESTINATION "${DAECTL_INSTALL_CMAKEDIR}")

  configure_package_config_file(
    "${PROJECT_SOURCE_DIR}/cmake/daectlConfig.cmake.in"
    "${PROJECT_BINARY_DIR}/daectlConfig.cmake"
    INSTALL_DESTINATION "${DAECTL_INSTALL_CMAKEDIR}")
  write_basic_package_version_file(
    "${PROJECT_BINARY_DIR}/daectlConfigVersion.cmake"
    VERSION "${PROJECT_VERSION}"
    COMPATIBILITY SameMajorVersion
    ARCH_INDEPENDENT)
  install(FILES
    "${PROJECT_BINARY_DIR}/daectlConfig.cmake"
    "${PROJECT_BINARY_DIR}/daectlConfigVersion.cmake"
    DESTINATION "${DAECTL_INSTALL_CMAKEDIR}")
  # Licence (BSD-3-Clause) and the dependencies' licences; project() has no licence field in
  # CMake 3.25, so the installed package carries them as files (share/doc/daectl).
  install(FILES "${PROJECT_SOURCE_DIR}/LICENSE" "${PROJECT_SOURCE_DIR}/NOTICE"
    DESTINATION "${CMAKE_INSTALL_DOCDIR}")
endif()

# ---------------------------------------------------------------------------------------------
# API reference: cmake --build build --target docs (Doxygen, warnings are errors). Doxygen is
# not needed for anything else; scripts/install-deps.sh --docs installs it.
# ---------------------------------------------------------------------------------------------
if(PROJECT_IS_TOP_LEVEL)
  find_package(Doxygen QUIET)
  if(DOXYGEN_FOUND)
    configure_file("${PROJECT_SOURCE_DIR}/docs/Doxyfile.in" "${CMAKE_BINARY_DIR}/Doxyfile" @ONLY)
    add_custom_target(docs
      COMMAND Doxygen::doxygen "${CMAKE_BINARY_DIR}/Doxyfile"
      WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
      COMMENT "daectl API reference into ${CMAKE_BINARY_DIR}/api/html (warnings are errors)"
      VERBATIM)
  else()
    add_custom_target(docs
      COMMAND "${CMAKE_COMMAND}" -E echo
              "daectl: doxygen not found; install it with scripts/install-deps.sh --docs, then re-run cmake"
      COMMAND "${CMAKE_COMMAND}" -E false
      VERBATIM)
  endif()
endif()

# ---------------------------------------------------------------------------------------------
# The harness (src/: the daectl program and the libraries it is made of; never exported), then
# tests, examples, benchmarks
# ---------------------------------------------------------------------------------------------
if(PROJECT_IS_TOP_LEVEL AND (DAECTL_BUILD_HARNESS OR DAECTL_BUILD_EXAMPLES))
  add_subdirectory(src)
endif()

if(PROJECT_IS_TOP_LEVEL AND DAECTL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(PROJECT_IS_TOP_LEVEL AND DAECTL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(PROJECT_IS_TOP_LEVEL AND DAECTL_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# libFuzzer targets (clang only; tests/fuzz/CMakeLists.txt, docs/testing.md "Fuzzing", scripts/run-fuzz.sh).
option(DAECTL_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(DAECTL_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
