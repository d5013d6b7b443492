#pragma once
// The example programs' command line, parsed by CLI11 (Debian libcli11-dev), the parser of the
// `daectl` program too.
//
// Conventions (README.md, docs/examples.md): `--name value` or `--name=value`; `--help`
// prints the usage and exits 0; an unknown option, a missing or malformed value prints the
// error and the usage to stderr and exits 2. Numbers must be finite; a choice must be one of
// its values; a switch takes no value; every option shows its default in the usage.
//
// CLI11 2.1 is header-only and costs about 11 s of CPU to compile in each translation unit that
// includes it, so only examples/common/cli.cpp does (the library daectl_example_cli).

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace daectl::examples {

class OptionParser {
 public:
  OptionParser(std::string program, std::string summary);
  ~OptionParser();
  OptionParser(const OptionParser&) = delete;
  OptionParser& operator=(const OptionParser&) = delete;

  /// A number that must be finite.
  void add(const std::string& name, const std::string& value_name, const std::string& help, double* target);
  /// A non-negative integer.
  void add(const std::string& name, const std::string& value_name, const std::string& help, std::uint64_t* target);
  void add(const std::string& name, const std::string& value_name, const std::string& help, std::string* target);
  /// An option whose value must be one of `choices`.
  void add_choice(const std::string& name, const std::string& help, std::string* target, std::vector<std::string> choices);
  /// A switch without a value.
  void add_flag(const std::string& name, const std::string& help, bool* target);

  /// Parses argv; on --help prints the usage and exits 0, on an error exits 2.
  void parse_or_exit(int argc, char** argv) const;

  void print_usage(std::ostream& os) const;

 private:
  [[noreturn]] void fail(const std::string& message) const;

  std::string program_;
  std::unique_ptr<CLI::App> app_;
};

}  // namespace daectl::examples
