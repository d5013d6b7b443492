#pragma once
// What a fuzz target does with a broken property: print why (and the text involved, cut) and
// abort, which libFuzzer records as a crash and saves the input of (tests/fuzz/CMakeLists.txt).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <typeinfo>

namespace daectl::fuzz {

/// `text` as at most `limit` bytes, non-printable bytes as \xHH.
inline std::string shown(std::string_view text, std::size_t limit = 2000) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < limit; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c >= 0x20 && c < 0x7f) || c == '\n') {
      out += static_cast<char>(c);
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  if (text.size() > limit) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

[[noreturn]] inline void fail(const std::string& what, std::string_view detail = {}) {
  std::fprintf(stderr, "\n==fuzz== PROPERTY BROKEN: %s\n", what.c_str());
  if (!detail.empty()) std::fprintf(stderr, "==fuzz== %s\n", shown(detail).c_str());
  std::fflush(stderr);
  std::abort();
}

/// For `catch (...)` after the expected types: names the escaping exception and aborts.
[[noreturn]] inline void fail_unexpected_exception(const std::string& where) {
  try {
    throw;
  } catch (const std::exception& e) {
    fail(where + ": unexpected exception " + typeid(e).name() + ": " + e.what());
  } catch (...) {
    fail(where + ": unexpected exception of a non-std type");
  }
}

}  // namespace daectl::fuzz
