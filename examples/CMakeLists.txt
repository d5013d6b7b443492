# Every examples/*.cpp becomes an executable of the same name (build/examples/<name>), linking
# daectl::sim. Examples write CSV (see scripts/plot.py for the recognised schemas).
# Shared example code lives in headers under examples/common/ and is included as
# "common/<name>.hpp" (examples/ is on the include path); only top-level .cpp files become
# executables.
# The programs' command lines are parsed by CLI11 (examples/common/cli.hpp), as the daectl
# program's is.
find_package(CLI11 2 QUIET)
if(NOT CLI11_FOUND)
  message(FATAL_ERROR "daectl: the example programs need CLI11 (Debian: libcli11-dev; scripts/install-deps.sh "
                      "installs it); or configure with -DDAECTL_BUILD_EXAMPLES=OFF.")
endif()
# OptionParser (common/cli.hpp) is compiled once: CLI11 is header-only and expensive to compile.
add_library(daectl_example_cli STATIC "${CMAKE_CURRENT_SOURCE_DIR}/common/cli.cpp")
target_include_directories(daectl_example_cli PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(daectl_example_cli PRIVATE CLI11::CLI11 daectl_warnings)
target_compile_features(daectl_example_cli PUBLIC cxx_std_20)

file(GLOB DAECTL_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(SORT DAECTL_EXAMPLE_SOURCES)
foreach(_src IN LISTS DAECTL_EXAMPLE_SOURCES)
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(${_name} "${_src}")
  # daectl_harness: the Delta CSV schema shared with the daectl program (src/harness/delta_csv.hpp).
  target_link_libraries(${_name} PRIVATE daectl::sim daectl_harness daectl_example_cli daectl_warnings)
  target_include_directories(${_name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(${_name} PRIVATE DAECTL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
