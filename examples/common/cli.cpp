// OptionParser (common/cli.hpp) on CLI11: the only translation unit of the examples that
// includes CLI11.
#include "common/cli.hpp"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <system_error>

namespace daectl::examples {
namespace {

std::string with_default(const std::string& help, const std::string& value) {
  return value.empty() ? help : help + " (default: " + value + ")";
}

std::string format_default(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

OptionParser::OptionParser(std::string program, std::string summary)
    : program_(std::move(program)), app_(std::make_unique<CLI::App>(std::move(summary), program_)) {
  app_->allow_extras();  // reported by parse_or_exit as "unknown option", with the usage
  app_->get_formatter()->column_width(34);
}

OptionParser::~OptionParser() = default;

void OptionParser::add(const std::string& name, const std::string& value_name, const std::string& help, double* target) {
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

void OptionParser::add(const std::string& name, const std::string& value_name, const std::string& help,
                       std::uint64_t* target) {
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

void OptionParser::add(const std::string& name, const std::string& value_name, const std::string& help, std::string* target) {
  app_->add_option("--" + name, *target, with_default(help, *target))->type_name(value_name);
}

void OptionParser::add_choice(const std::string& name, const std::string& help, std::string* target,
                              std::vector<std::string> choices) {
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

void OptionParser::add_flag(const std::string& name, const std::string& help, bool* target) {
  app_->add_flag("--" + name, *target, help)->disable_flag_override();  // `--flag=value` is an error
}

void OptionParser::parse_or_exit(int argc, char** argv) const {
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

void OptionParser::print_usage(std::ostream& os) const { os << app_->help(); }

void OptionParser::fail(const std::string& message) const {
  std::cerr << program_ << ": error: " << message << "\n\n";
  print_usage(std::cerr);
  std::exit(2);
}

}  // namespace daectl::examples
