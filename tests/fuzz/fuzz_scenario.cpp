// libFuzzer target: the scenario loader (src/scenario/scenario.hpp) on arbitrary text. Only
// parsing and the loader's checks run here (load_text, resolved_toml): never a simulation.
//
// Properties (any other outcome aborts, which libFuzzer records as a finding):
//  - load_text returns a scenario or throws ScenarioError with at least one problem, each
//    "fuzz.toml:<line>:<column>: ..." or "fuzz.toml: <key path>..." (the place or the key is
//    named, as harness.scenario_fuzz requires); any other exception is a finding;
//  - what loads is written by resolved_toml, that text loads again (no ScenarioError: the writer
//    only writes what the reader accepts), to the same model, name and duration, and its
//    resolved text is the same string (the round trip `daectl run resolved.toml` relies on);
//  - no allocation beyond libFuzzer's -malloc_limit_mb (scripts/run-fuzz.sh), no sanitizer report.
//
// A scenario may name a network file (compensator.network_file, relative to the working
// directory): the loader's check opens it. scripts/run-fuzz.sh runs this target in an empty
// temporary directory.
#include <cctype>
#include <cstdint>
#include <optional>
#include <string>

#include "fuzz_check.hpp"
#include "scenario/scenario.hpp"

namespace {

using daectl::fuzz::fail;
namespace sc = daectl::scenario;

constexpr const char* kSource = "fuzz.toml";

/// "<source>:<digit>..." (a place) or "<source>: <key path>( = |: | (|...)" (a key).
bool names_place_or_key(const std::string& p) {
  const std::string head = std::string(kSource) + ":";
  if (p.rfind(head, 0) != 0) return false;
  const std::string rest = p.substr(head.size());
  if (!rest.empty() && std::isdigit(static_cast<unsigned char>(rest.front()))) return true;
  if (rest.size() < 2 || rest[0] != ' ' || !std::islower(static_cast<unsigned char>(rest[1]))) return false;
  std::size_t i = 1;
  while (i < rest.size() && (std::islower(static_cast<unsigned char>(rest[i])) || std::isdigit(static_cast<unsigned char>(rest[i])) ||
                             rest[i] == '_' || rest[i] == '.' || rest[i] == '[' || rest[i] == ']')) {
    ++i;
  }
  return i < rest.size() && (rest[i] == ':' || rest[i] == ' ');
}

std::string problems_of(const sc::ScenarioError& e) {
  std::string out;
  for (const std::string& p : e.problems()) out += p + "\n";
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<sc::Scenario> loaded;
  try {
    loaded.emplace(sc::load_text(text, kSource));
  } catch (const sc::ScenarioError& e) {
    if (e.problems().empty()) fail("ScenarioError without a problem", text);
    for (const std::string& p : e.problems()) {
      if (!names_place_or_key(p)) fail("a problem names neither a place nor a key: " + p, text);
    }
    return 0;
  } catch (...) {
    daectl::fuzz::fail_unexpected_exception("load_text");
  }

  std::string resolved;
  try {
    resolved = sc::resolved_toml(*loaded, kSource);
  } catch (...) {
    daectl::fuzz::fail_unexpected_exception("resolved_toml of a loaded scenario");
  }
  std::optional<sc::Scenario> again;
  try {
    again.emplace(sc::load_text(resolved, kSource));
  } catch (const sc::ScenarioError& e) {
    fail("the resolved text of a loaded scenario is refused:\n" + problems_of(e), resolved);
  } catch (...) {
    daectl::fuzz::fail_unexpected_exception("load_text of the resolved text");
  }
  if (again->model != loaded->model) fail("the resolved text loads as model " + again->model + ", not " + loaded->model, resolved);
  if (sc::run_name(*again) != sc::run_name(*loaded)) fail("the resolved text changes the run's name", resolved);
  if (!(sc::duration(*again) == sc::duration(*loaded))) fail("the resolved text changes the duration", resolved);
  std::string twice;
  try {
    twice = sc::resolved_toml(*again, kSource);
  } catch (...) {
    daectl::fuzz::fail_unexpected_exception("resolved_toml of the reloaded scenario");
  }
  if (twice != resolved) fail("resolved -> load -> resolved changed the text", resolved + "\n---\n" + twice);
  return 0;
}
