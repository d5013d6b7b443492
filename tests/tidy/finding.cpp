// The fixture of `scripts/run-tidy.sh --self-test`: two findings that the checked-in
// .clang-tidy must report, or the static-analysis job could pass by analysing nothing.
// tests/tidy/clean.cpp is the same code fixed. Not part of any build.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

// performance-unnecessary-value-param: the vector is copied only to be read.
std::size_t total_length(std::vector<std::string> names) {
  std::size_t n = 0;
  for (const std::string& s : names) n += s.size();
  return n;
}

// bugprone-use-after-move: `text` is read after it was moved from.
std::size_t kept_length(std::string text) {
  std::vector<std::string> kept;
  kept.push_back(std::move(text));
  return text.size() + kept.size();
}
