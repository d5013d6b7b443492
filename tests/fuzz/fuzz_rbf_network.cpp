// libFuzzer target: the RBF network text reader (approximation/rbf_text_format.hpp), for the
// sizes the programs and tests use: 9 inputs / 3 outputs with a run-time centre count (the PKM
// compensator, pkm_compare --network) and with 200 centres, and a small 2 / 1 network (run-time
// count and 3 centres). Each input is read as each of the four types.
//
// Properties (any other outcome aborts, which libFuzzer records as a finding):
//  - `load` returns a network or throws std::runtime_error "rbf file 'fuzz', line <k>: <what>"
//    with 1 <= k <= lines + 1, a message of at most 1024 printable ASCII bytes (corrupt input is
//    never echoed whole, issue 15 defect 2); any other exception (std::invalid_argument from the
//    parameter check, std::bad_alloc, ...) is a finding;
//  - a loaded network saves, reloads without error, and saves to the same text (the format is
//    exact), and both evaluate bit-identically at the input box's corners and centre;
//  - no allocation beyond libFuzzer's -malloc_limit_mb (scripts/run-fuzz.sh), no sanitizer report.
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "daectl/approximation/rbf_network.hpp"
#include "daectl/approximation/rbf_text_format.hpp"
#include "fuzz_check.hpp"

namespace {

using daectl::approximation::GaussianRbf;
using daectl::fuzz::fail;

constexpr std::string_view kName = "fuzz";

void check_message(const std::string& message, const std::string& text, const char* type) {
  const std::string prefix = "rbf file '" + std::string(kName) + "', line ";
  if (message.rfind(prefix, 0) != 0) fail(std::string(type) + ": error message without file and line: " + message, text);
  std::size_t i = prefix.size();
  long long line = 0;
  while (i < message.size() && message[i] >= '0' && message[i] <= '9' && line < 1'000'000'000) {
    line = 10 * line + (message[i++] - '0');
  }
  if (i == prefix.size() || i + 1 >= message.size() || message[i] != ':' || message[i + 1] != ' ') {
    fail(std::string(type) + ": malformed line number in: " + message, text);
  }
  long long lines = 1;
  for (char c : text) lines += c == '\n' ? 1 : 0;
  if (line < 1 || line > lines + 1) {
    fail(std::string(type) + ": line " + std::to_string(line) + " of a text of " + std::to_string(lines) + " lines: " + message,
         text);
  }
  if (message.size() > 1024) fail(std::string(type) + ": message of " + std::to_string(message.size()) + " bytes", message);
  for (char c : message) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) fail(std::string(type) + ": message echoes a non-printable byte", message);
  }
}

template <class Net>
std::string saved(const Net& net, const char* type) {
  std::ostringstream out;
  try {
    net.save(out);
  } catch (...) {
    daectl::fuzz::fail_unexpected_exception(std::string(type) + ": save of a loaded network");
  }
  return out.str();
}

template <class Net>
void check(const std::string& text, const char* type) {
  Net net;
  try {
    std::istringstream in(text);
    net = Net::load(in, std::string(kName));
  } catch (const std::runtime_error& e) {
    check_message(e.what(), text, type);
    return;
  } catch (...) {
    daectl::fuzz::fail_unexpected_exception(std::string(type) + ": load");
  }
  const std::string first = saved(net, type);
  Net back;
  try {
    std::istringstream in(first);
    back = Net::load(in, "resaved");
  } catch (...) {
    daectl::fuzz::fail_unexpected_exception(std::string(type) + ": reload of its own save");
  }
  const std::string second = saved(back, type);
  if (second != first) fail(std::string(type) + ": save -> load -> save changed the text", first + "\n---\n" + second);

  const auto& s = net.input_scaling();
  const typename Net::InputVector points[3] = {s.min, s.max, 0.5 * s.min + 0.5 * s.max};
  for (const auto& x : points) {
    const typename Net::OutputVector a = net.evaluate(x), b = back.evaluate(x);
    if (std::memcmp(a.data(), b.data(), sizeof(double) * Net::kNumOutputs) != 0) {
      fail(std::string(type) + ": the reloaded network evaluates differently", first);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  check<GaussianRbf<9, 3, Eigen::Dynamic>>(text, "GaussianRbf<9, 3, Dynamic>");
  check<GaussianRbf<9, 3, 200>>(text, "GaussianRbf<9, 3, 200>");
  check<GaussianRbf<2, 1, Eigen::Dynamic>>(text, "GaussianRbf<2, 1, Dynamic>");
  check<GaussianRbf<2, 1, 3>>(text, "GaussianRbf<2, 1, 3>");
  return 0;
}
