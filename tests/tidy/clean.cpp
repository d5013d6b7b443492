// tests/tidy/finding.cpp with its two findings fixed: `scripts/run-tidy.sh --self-test`
// requires that this passes, so the self-test's failure comes from the findings alone.
// Not part of any build.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

std::size_t total_length(const std::vector<std::string>& names) {
  std::size_t n = 0;
  for (const std::string& s : names) n += s.size();
  return n;
}

std::size_t kept_length(std::string text) {
  std::vector<std::string> kept;
  kept.push_back(std::move(text));
  return kept.back().size() + kept.size();
}
