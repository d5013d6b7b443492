// src/sweep/spec_problems.hpp
#include "sweep/spec_problems.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "scenario/scenario_error.hpp"
#include "sweep/sampler.hpp"

namespace daectl::sweep {
namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string read_spec_file(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw scenario::ScenarioError({file.string() + ": cannot open the " + what + " for reading"});
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(std::string_view(text), std::string_view(source));
  } catch (const toml::parse_error& err) {
    throw scenario::ScenarioError({where_of(source, err.source()) + ": TOML syntax error: " + std::string(err.description())});
  }
}

std::string where_of(const std::string& source, const toml::source_region& r) {
  return source + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
}

std::string suggest(const std::string& got, const std::vector<std::string>& valid) {
  std::string best;
  std::size_t best_d = 4;
  std::string all;
  for (const std::string& v : valid) {
    const std::size_t d = edit_distance(got, v);
    if (d < best_d) best_d = d, best = v;
    all += (all.empty() ? "" : ", ") + v;
  }
  return (best.empty() ? "" : "; did you mean '" + best + "'?") + " (allowed: " + all + ")";
}

std::string describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "string \"" + n.as_string()->get() + "\"";
    case toml::node_type::integer: return "integer " + std::to_string(n.as_integer()->get());
    case toml::node_type::floating_point: return "real " + format_param(n.as_floating_point()->get());
    case toml::node_type::boolean: return n.as_boolean()->get() ? "true" : "false";
    default: return "a date/time";
  }
}

void SpecProblems::add(const toml::source_region& r, const std::string& source, const std::string& message) {
  list_.emplace_back(r.begin.line, where_of(source, r) + ": " + message);
}

void SpecProblems::add_at(unsigned line, const std::string& message) { list_.emplace_back(line, message); }

void SpecProblems::throw_if_any() {
  if (list_.empty()) return;
  std::stable_sort(list_.begin(), list_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  out.reserve(list_.size());
  for (auto& p : list_) out.push_back(std::move(p.second));
  throw scenario::ScenarioError(std::move(out));
}

}  // namespace daectl::sweep
