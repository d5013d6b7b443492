// Fuzz-style test of the scenario loader (issue "Scenario files and the daectl harness
// command"): every shipped scenario, mutated a few hundred ways with a fixed seed — deleted,
// duplicated and truncated lines, values of the wrong type, huge, NaN and infinite numbers,
// unknown and misspelt keys, stray bytes. Each mutation must load or be refused with a
// ScenarioError whose every message names a line (file:line:column), a --set argument or a
// key; nothing else may escape (no crash, no other exception). The mutations that can never be
// valid (wrong type, NaN, unknown or misspelt key, duplicated key, stray bytes) must be refused. A sample of the
// refused files also goes through the `daectl` program: exit 2, and no CSV written.
//
//   daectl_scenario_fuzz SCENARIO_DIR DAECTL WORK_DIR
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace {

namespace fs = std::filesystem;

struct Mutation {
  std::string what;
  std::string text;
  bool must_fail;
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

bool is_key_line(const std::string& line) {
  return !line.empty() && line[0] != '#' && line[0] != '[' && line.find('=') != std::string::npos;
}

/// The value text of `key = value  # comment` (without the comment), and where it starts.
std::pair<std::size_t, std::size_t> value_span(const std::string& line) {
  const std::size_t eq = line.find('=');
  std::size_t begin = line.find_first_not_of(' ', eq + 1);
  std::size_t end = line.find("  #", begin);
  if (end == std::string::npos) end = line.size();
  return {begin, end};
}

/// A value of another type than `value` (never an integer for a real, which TOML would accept).
std::string other_type(const std::string& value, std::mt19937_64& rng) {
  const std::vector<std::string> strings = {"\"fast\"", "\"\"", "\"1.0\""};
  const std::vector<std::string> numbers = {"1.5", "-2.5e3"};
  const std::vector<std::string> others = {"true", "[1.0, 2.0]", "{ a = 1 }", "1979-05-27"};
  std::vector<std::string> pool;
  if (value.front() == '"') {
    pool = numbers;
    pool.insert(pool.end(), others.begin(), others.end());
  } else if (value.front() == '[') {
    pool = strings;
    pool.push_back("2.5");
    pool.push_back("false");
  } else if (value == "true" || value == "false") {
    pool = strings;
    pool.insert(pool.end(), numbers.begin(), numbers.end());
  } else {
    pool = strings;
    pool.push_back("true");
    pool.push_back("[1.0, 2.0]");
    pool.push_back("{ a = 1 }");
  }
  return pool[rng() % pool.size()];
}

std::vector<Mutation> mutations_of(const std::string& text, std::mt19937_64& rng, int count) {
  const std::vector<std::string> lines = lines_of(text);
  std::vector<std::size_t> key_lines;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (is_key_line(lines[i])) key_lines.push_back(i);
  }
  const std::vector<std::string> extreme = {"1e308", "-1e308", "nan", "-nan", "inf", "-inf", "0.0", "-0.0", "1e-320",
                                            "9223372036854775807", "-9223372036854775808"};
  std::vector<Mutation> out;
  for (int n = 0; n < count; ++n) {
    std::vector<std::string> m = lines;
    const std::size_t k = key_lines[rng() % key_lines.size()];
    const auto [vb, ve] = value_span(m[k]);
    const std::string key = m[k].substr(0, m[k].find_first_of(" ="));
    switch (n % 8) {
      case 0:  // a deleted line: valid (the default) or refused
        m.erase(m.begin() + static_cast<long>(k));
        out.push_back({"deleted " + key, join(m), false});
        break;
      case 1:  // a value of the wrong type
        m[k] = m[k].substr(0, vb) + other_type(m[k].substr(vb, ve - vb), rng);
        out.push_back({"wrong type for " + key, join(m), true});
        break;
      case 2: {  // an extreme number in place of a value, or of one entry of an array
        const std::string x = extreme[rng() % extreme.size()];
        const std::string value = m[k].substr(vb, ve - vb);
        if (value.front() == '[') {
          m[k] = m[k].substr(0, vb) + "[" + x + value.substr(value.find_first_of(",]"));
        } else {
          m[k] = m[k].substr(0, vb) + x;
        }
        out.push_back({"extreme " + x + " for " + key, join(m), x.find("nan") != std::string::npos});  // NaN: never valid
        break;
      }
      case 3:  // an unknown key in a table
        m.insert(m.begin() + static_cast<long>(k) + 1, "no_such_key_" + std::to_string(n) + " = 1.0");
        out.push_back({"unknown key after " + key, join(m), true});
        break;
      case 4: {  // a misspelt key: one letter changed
        std::string name = key;
        name[rng() % name.size()] = 'q';
        if (name == key) name += "q";
        m[k] = name + m[k].substr(key.size());
        out.push_back({"misspelt " + key + " as " + name, join(m), true});
        break;
      }
      case 5:  // a duplicated key: a TOML error
        m.insert(m.begin() + static_cast<long>(k), m[k]);
        out.push_back({"duplicated " + key, join(m), true});
        break;
      case 6: {  // truncated at a random byte
        const std::string all = join(m);
        out.push_back({"truncated", all.substr(0, rng() % all.size()), false});
        break;
      }
      default: {  // stray bytes in a value
        const std::vector<std::string> junk = {"\x01", "\xff\xfe", "@@", "= =", "\"unterminated"};
        m[k] = m[k].substr(0, vb) + junk[rng() % junk.size()] + m[k].substr(vb);
        out.push_back({"stray bytes in " + key, join(m), true});
        break;
      }
    }
  }
  return out;
}

/// A message names a place (file:line:column or a --set argument) or a key path.
bool names_place_or_key(const std::string& message, const std::string& source) {
  // "<source>: <key path> = ...", "<source>: <key path>: ..." or "<source>: <key path> (not given...".
  static const std::regex key_path(R"(^[a-z][a-z0-9_]*(\.[a-z][a-z0-9_]*|\[[0-9]+\])*(:| =| \())");
  if (message.rfind(source + ":", 0) != 0) return message.rfind("--set ", 0) == 0;
  const std::string rest = message.substr(source.size() + 1);
  if (!rest.empty() && std::isdigit(static_cast<unsigned char>(rest.front()))) return true;  // file:line:column
  return rest.size() > 1 && std::regex_search(rest.substr(1), key_path);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: daectl_scenario_fuzz SCENARIO_DIR DAECTL WORK_DIR\n";
    return 2;
  }
  const fs::path scenario_dir = argv[1], daectl = argv[2], work = argv[3];
  fs::remove_all(work);
  fs::create_directories(work);
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(scenario_dir)) {
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::mt19937_64 rng(20261218);
  int total = 0, refused = 0, failures = 0, program_runs = 0;
  for (const fs::path& file : files) {
    std::ifstream in(file);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::vector<Mutation> mutations = mutations_of(buffer.str(), rng, 600 / static_cast<int>(files.size()) + 8);
    for (const Mutation& m : mutations) {
      ++total;
      const std::string source = file.filename().string() + " (" + m.what + ")";
      auto fail = [&](const std::string& why) {
        ++failures;
        std::cerr << "FAIL " << source << ": " << why << "\n";
      };
      try {
        (void)daectl::scenario::load_text(m.text, source);
        if (m.must_fail) fail("accepted");
        continue;
      } catch (const daectl::scenario::ScenarioError& e) {
        ++refused;
        for (const std::string& p : e.problems()) {
          if (!names_place_or_key(p, source)) fail("message names no line or key: " + p);
        }
      } catch (const std::exception& e) {
        fail(std::string("escaped exception: ") + e.what());
        continue;
      }
      // Every tenth refused file through the program: exit 2 and no CSV.
      if (refused % 10 != 1) continue;
      ++program_runs;
      const fs::path input = work / ("mutation_" + std::to_string(total) + ".toml");
      const fs::path out = work / ("out_" + std::to_string(total));
      std::ofstream(input) << m.text;
      const std::string command = "\"" + daectl.string() + "\" run \"" + input.string() + "\" --out \"" + out.string() +
                                  "\" >/dev/null 2>&1";
      const int status = std::system(command.c_str());
      const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      if (rc != 2) fail("daectl run exited " + std::to_string(rc) + ", expected 2");
      if (fs::exists(out)) fail("daectl run created its output directory " + out.string());
    }
  }
  std::cout << total << " mutations of " << files.size() << " scenarios: " << refused << " refused with a named line or key, "
            << total - refused << " valid; " << program_runs << " run through daectl (exit 2, no output); " << failures
            << " failures\n";
  return failures == 0 ? 0 : 1;
}
