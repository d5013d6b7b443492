// Force-included into the fuzz build's copy of the scenario loader (tests/fuzz/CMakeLists.txt):
// toml++'s internal assertions off, as in the library the daectl program links (Debian's
// libtomlplusplus.so, built by GCC with NDEBUG, where TOML_ASSERT_ASSUME is a no-op), while the
// rest of the loader keeps its assertions. One of them fires in toml++ 3.3.0 on table headers
// such as "[`a]" or "[[[1]]]" before the parser reports its own syntax error: upstream bug
// marzer/tomlplusplus#301, fixed after 3.3.0 (docs/testing.md, "Fuzzing", findings). Without
// this the fuzzer stops at that third-party assertion within seconds and tests nothing of daectl.
#pragma once
#define TOML_ASSERT(expr) static_assert(true)
