#pragma once
// The example programs' command line, parsed by CLI11 (Debian libcli11-dev), the parser of the
// `daectl` program too.
//
// Conventions (README.md, docs/examples.md): `--name value` or `--name=value`; `--help`
// prints the usage and exits 0; an unknown option, a missing or malformed value prints the
// error and the usage to stderr and exits 2. Numbers must be finite; a choice must be one of
// its values; a switch takes no value; every option shows its default in the usage.

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace daectl::examples {

class OptionParser {
 public:
  OptionParser(std::string program, std::string summary)
      : program_(std::move(program)), app_(std::make_unique<CLI::App>(std::move(summary), program_)) {
    app_->allow_extras();  // reported by parse_or_exit as "unknown option", with the usage
    app_->get_formatter()->column_width(34);
  }

  void add(const std::string& name, const std::string& value_name, const std::string& help, double* target) {
    app_->add_option("--" + name, *target, with_default(help, format_default(*target)))
        ->type_name(value_name)
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
              double value = 0.0;
              const char* end = text.data() + text.size();
              const auto [ptr, ec] = std::from_chars(text.data(), end, value);
              if (ec != std::errc() || ptr != end || !std::isfinite(value)) return "expected a finite number, got '" + text + "'";
              return {};
            },
            ""));
  }
  void add(const std::string& name, const std::string& value_name, const std::string& help, std::uint64_t* target) {
    app_->add_option("--" + name, *target, with_default(help, std::to_string(*target)))
        ->type_name(value_name)
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
              std::uint64_t value = 0;
              const char* end = text.data() + text.size();
              const auto [ptr, ec] = std::from_chars(text.data(), end, value);
              if (ec != std::errc() || ptr != end) return "expected a non-negative integer, got '" + text + "'";
              return {};
            },
            ""));
  }
  void add(const std::string& name, const std::string& value_name, const std::string& help, std::string* target) {
    app_->add_option("--" + name, *target, with_default(help, *target))->type_name(value_name);
  }
  /// An option whose value must be one of `choices`.
  void add_choice(const std::string& name, const std::string& help, std::string* target, std::vector<std::string> choices) {
    std::string value_name;
    for (const auto& c : choices) value_name += (value_name.empty() ? "" : "|") + c;
    app_->add_option("--" + name, *target, with_default(help, *target))
        ->type_name(value_name)
        ->check(CLI::Validator(
            [choices, value_name](std::string& text) -> std::string {
              for (const auto& c : choices) {
                if (c == text) return {};
              }
              return "'" + text + "' is not one of " + value_name;
            },
            ""));
  }
  /// A switch without a value.
  void add_flag(const std::string& name, const std::string& help, bool* target) {
    app_->add_flag("--" + name, *target, help)->disable_flag_override();  // `--flag=value` is an error
  }

  /// Parses argv; on --help prints the usage and exits 0, on an error exits 2.
  void parse_or_exit(int argc, char** argv) const {
    try {
      app_->parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      print_usage(std::cout);
      std::exit(0);
    } catch (const CLI::ParseError& e) {
      fail(e.what());
    }
    const std::vector<std::string> extra = app_->remaining();
    if (!extra.empty()) {
      fail((extra.front().rfind("--", 0) == 0 ? "unknown option '" : "unexpected argument '") + extra.front() + "'");
    }
  }

  void print_usage(std::ostream& os) const { os << app_->help(); }

 private:
  static std::string with_default(const std::string& help, const std::string& value) {
    return value.empty() ? help : help + " (default: " + value + ")";
  }
  static std::string format_default(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }
  [[noreturn]] void fail(const std::string& message) const {
    std::cerr << program_ << ": error: " << message << "\n\n";
    print_usage(std::cerr);
    std::exit(2);
  }

  std::string program_;
  std::unique_ptr<CLI::App> app_;
};

}  // namespace daectl::examples
