#pragma once
// Minimal command-line parsing shared by the example programs.
//
// Conventions (README.md, docs/examples.md): `--name value` or `--name=value`; `--help`
// prints usage and exits 0; an unknown option, a missing or malformed value prints the
// error and the usage to stderr and exits 2.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace daectl::examples {

class OptionParser {
 public:
  OptionParser(std::string program, std::string summary) : program_(std::move(program)), summary_(std::move(summary)) {}

  void add(std::string name, std::string value_name, std::string help, double* target) {
    options_.push_back({std::move(name), std::move(value_name), std::move(help), format_default(*target),
                        [target](const std::string& text, std::string& error) {
                          double value = 0.0;
                          const char* end = text.data() + text.size();
                          const auto [ptr, ec] = std::from_chars(text.data(), end, value);
                          if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
                            error = "expected a finite number, got '" + text + "'";
                            return false;
                          }
                          *target = value;
                          return true;
                        }});
  }
  void add(std::string name, std::string value_name, std::string help, std::uint64_t* target) {
    options_.push_back({std::move(name), std::move(value_name), std::move(help), std::to_string(*target),
                        [target](const std::string& text, std::string& error) {
                          std::uint64_t value = 0;
                          const char* end = text.data() + text.size();
                          const auto [ptr, ec] = std::from_chars(text.data(), end, value);
                          if (ec != std::errc() || ptr != end) {
                            error = "expected a non-negative integer, got '" + text + "'";
                            return false;
                          }
                          *target = value;
                          return true;
                        }});
  }
  void add(std::string name, std::string value_name, std::string help, std::string* target) {
    options_.push_back({std::move(name), std::move(value_name), std::move(help), *target,
                        [target](const std::string& text, std::string&) {
                          *target = text;
                          return true;
                        }});
  }
  /// An option whose value must be one of `choices`.
  void add_choice(std::string name, std::string help, std::string* target, std::vector<std::string> choices) {
    std::string value_name;
    for (const auto& c : choices) value_name += (value_name.empty() ? "" : "|") + c;
    options_.push_back({std::move(name), value_name, std::move(help), *target,
                        [target, choices](const std::string& text, std::string& error) {
                          for (const auto& c : choices) {
                            if (c == text) {
                              *target = text;
                              return true;
                            }
                          }
                          error = "'" + text + "' is not one of the choices";
                          return false;
                        }});
  }
  /// A switch without a value.
  void add_flag(std::string name, std::string help, bool* target) {
    options_.push_back({std::move(name), "", std::move(help), "", [target](const std::string&, std::string&) {
                          *target = true;
                          return true;
                        }});
  }

  /// Parses argv; on --help prints usage and exits 0, on an error exits 2.
  void parse_or_exit(int argc, char** argv) const {
    for (int i = 1; i < argc; ++i) {
      std::string arg = argv[i];
      if (arg == "--help" || arg == "-h") {
        print_usage(std::cout);
        std::exit(0);
      }
      if (arg.rfind("--", 0) != 0) fail("unexpected argument '" + arg + "'");
      std::string name = arg.substr(2);
      std::string value;
      bool has_inline_value = false;
      if (const auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_inline_value = true;
      }
      const Option* opt = find(name);
      if (opt == nullptr) fail("unknown option '--" + name + "'");
      if (opt->value_name.empty()) {
        if (has_inline_value) fail("option '--" + name + "' takes no value");
      } else if (!has_inline_value) {
        if (i + 1 >= argc) fail("option '--" + name + "' needs a value (" + opt->value_name + ")");
        value = argv[++i];
      }
      std::string error;
      if (!opt->apply(value, error)) fail("option '--" + name + "': " + error);
    }
  }

  void print_usage(std::ostream& os) const {
    os << "usage: " << program_ << " [options]\n\n" << summary_ << "\n\noptions:\n";
    for (const Option& o : options_) {
      std::string left = "  --" + o.name + (o.value_name.empty() ? "" : " " + o.value_name);
      if (left.size() < 30) left.resize(30, ' ');
      os << left << " " << o.help;
      if (!o.default_text.empty()) os << " (default: " << o.default_text << ")";
      os << "\n";
    }
    os << "  --help                         print this help and exit\n";
  }

 private:
  struct Option {
    std::string name, value_name, help, default_text;
    std::function<bool(const std::string&, std::string&)> apply;
  };

  static std::string format_default(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }
  const Option* find(const std::string& name) const {
    for (const Option& o : options_) {
      if (o.name == name) return &o;
    }
    return nullptr;
  }
  [[noreturn]] void fail(const std::string& message) const {
    std::cerr << program_ << ": error: " << message << "\n\n";
    print_usage(std::cerr);
    std::exit(2);
  }

  std::string program_, summary_;
  std::vector<Option> options_;
};

}  // namespace daectl::examples
