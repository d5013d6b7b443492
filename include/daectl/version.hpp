#pragma once
/// \file
/// Library version. Kept in sync with `project(daectl VERSION ...)` in the top-level
/// CMakeLists.txt, which refuses to configure when the two disagree.

/// Major version: incremented on incompatible API changes (find_package uses SameMajorVersion).
#define DAECTL_VERSION_MAJOR 0
/// Minor version: incremented on backwards-compatible additions.
#define DAECTL_VERSION_MINOR 1
/// Patch version: incremented on backwards-compatible fixes.
#define DAECTL_VERSION_PATCH 0

/// Single comparable number, e.g. `#if DAECTL_VERSION >= 100` for 0.1.0.
#define DAECTL_VERSION (DAECTL_VERSION_MAJOR * 10000 + DAECTL_VERSION_MINOR * 100 + DAECTL_VERSION_PATCH)

/// Version as a string literal, "0.1.0".
#define DAECTL_VERSION_STRING "0.1.0"

namespace daectl {

/// Compile-time version of the headers in use.
struct Version {
  int major;
  int minor;
  int patch;
};

/// The version of these headers.
inline constexpr Version kVersion{DAECTL_VERSION_MAJOR, DAECTL_VERSION_MINOR, DAECTL_VERSION_PATCH};

}  // namespace daectl
