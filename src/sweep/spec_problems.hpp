#pragma once
// What the spec readers of `daectl sweep` (sweep/spec.cpp) and `daectl tune` (tune/spec.cpp) say
// about a TOML file they refuse: where a node is ("file:line:column"), what it is, the nearest
// allowed name, and every problem of the file collected and thrown together, in file order, as
// one scenario::ScenarioError (docs/sweeps.md, "Errors").

#include <filesystem>
#include <string>
#include <toml++/toml.h>
#include <utility>
#include <vector>

namespace daectl::sweep {

/// The whole text of a spec file; ScenarioError "<file>: cannot open the <what> for reading".
std::string read_spec_file(const std::filesystem::path& file, const std::string& what);

/// The TOML table of `text`; ScenarioError "<source>:<line>:<column>: TOML syntax error: …".
toml::table parse_toml(const std::string& text, const std::string& source);

/// "<source>:<line>:<column>" of the start of `r`.
std::string where_of(const std::string& source, const toml::source_region& r);

/// "; did you mean 'x'?" for the nearest of `valid` within 3 edits (nothing when none is that
/// near), then " (allowed: a, b, …)".
std::string suggest(const std::string& got, const std::vector<std::string>& valid);

/// What a node is, for "expected …, found <describe(n)>": `real 0.5`, `string "x"`, `a table`.
std::string describe(const toml::node& n);

/// The problems of one file, reported together in file order.
class SpecProblems {
 public:
  /// A problem at `r` of `source`.
  void add(const toml::source_region& r, const std::string& source, const std::string& message);
  /// A problem at a line of its own (0: the command line, reported first).
  void add_at(unsigned line, const std::string& message);
  [[nodiscard]] bool empty() const { return list_.empty(); }
  /// Throws scenario::ScenarioError with every problem, sorted by line (stable), if there is any.
  void throw_if_any();

 private:
  std::vector<std::pair<unsigned, std::string>> list_;
};

}  // namespace daectl::sweep
