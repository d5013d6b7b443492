// Private to daectl (a detail/ header, not API): the record syntax of the RBF text format.
#pragma once
/// \file
/// Constants, exact number text and the line reader of the RBF text format
/// (rbf_text_format.hpp).

#include <Eigen/Core>

#include <charconv>
#include <cmath>
#include <ios>
#include <istream>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace daectl::approximation::detail {

inline constexpr std::string_view kRbfMagic = "daectl-rbf";
inline constexpr int kRbfFormatVersion = 1;
/// Upper bound on a file's centre count (guards allocation from a corrupt dynamic-size file).
inline constexpr long long kRbfMaxCentres = 10'000'000;

/// `v` with 17 significant digits (`%.17g`, by std::to_chars: exact and locale-independent).
inline std::string exact_text(double v) {
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, 17);
  return {buf, r.ptr};
}

/// A token as a message shows it: at most 32 characters, bytes outside printable ASCII as \xHH,
/// and the token's length when it was cut (a corrupt file never floods a message).
inline std::string quoted_token(std::string_view t) {
  constexpr std::size_t kShown = 32;
  std::string out;
  for (std::size_t i = 0; i < t.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(t[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  if (t.size() > kShown) out += "... (" + std::to_string(t.size()) + " bytes)";
  return out;
}

/// Line-oriented reader of the text format with line-numbered errors
/// (std::runtime_error "rbf file '<name>', line <k>: <what>"). A line longer than
/// `max_line_length()` is refused as soon as that many bytes are read, so a corrupt file (a
/// gigabyte without a newline) costs no more memory than the longest valid record.
class RbfTextReader {
 public:
  /// The longest header line (`daectl-rbf 1`, `sizes n p m`) of a valid file, with room to spare.
  static constexpr std::size_t kHeaderLineLength = 256;

  RbfTextReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

  /// Lines longer than `n` bytes (without the newline) fail; set from the file's sizes once known.
  void set_max_line_length(std::size_t n) noexcept { max_line_length_ = n; }
  [[nodiscard]] std::size_t max_line_length() const noexcept { return max_line_length_; }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw std::runtime_error("rbf file '" + name_ + "', line " + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void fail(const std::string& what) const { fail(line_no_, what); }
  [[nodiscard]] int line_number() const noexcept { return line_no_; }

  /// Reads the next line and splits it into tokens; `expected` describes the record.
  const std::vector<std::string_view>& next(const std::string& expected) {
    if (!read_line()) {
      if (in_.bad()) fail(line_no_ + 1, "read error while expecting " + expected);
      fail(line_no_ + 1, "expected " + expected + ", found end of file");
    }
    ++line_no_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    tokens_.clear();
    std::size_t i = 0;
    while (i < line_.size()) {
      while (i < line_.size() && (line_[i] == ' ' || line_[i] == '\t')) ++i;
      const std::size_t start = i;
      while (i < line_.size() && line_[i] != ' ' && line_[i] != '\t') ++i;
      if (i > start) tokens_.emplace_back(line_.data() + start, i - start);
    }
    if (tokens_.empty()) fail("expected " + expected + ", found an empty line");
    return tokens_;
  }

  /// Next line must be `keyword v_0 … v_{count−1}` (finite numbers); returns the values.
  /// With `index` ≥ 0 the line is `keyword index v_0 …`.
  void record(std::string_view keyword, long long index, Eigen::Index count, const std::string& what,
              double* out) {
    expect_record(keyword, index, count, what);
    record_values(count, what, out);
  }

  /// The first half of `record`: reads the next line and checks its keyword, index and number
  /// of values, so that storage for them can be made only once the line holds them.
  void expect_record(std::string_view keyword, long long index, Eigen::Index count, const std::string& what) {
    const std::string head = index >= 0 ? std::string(keyword) + " " + std::to_string(index) : std::string(keyword);
    const std::vector<std::string_view>& tok = next("'" + head + "' with " + std::to_string(count) + " " + what);
    if (tok[0] != keyword) {
      fail("expected '" + std::string(keyword) + "' (" + what + "), found '" + quoted_token(tok[0]) + "'");
    }
    std::size_t first = 1;
    if (index >= 0) {
      long long k = -1;
      if (tok.size() < 2 || !parse_int(tok[1], k)) {
        fail("expected index " + std::to_string(index) + " after '" + std::string(keyword) + "'" +
             (tok.size() < 2 ? std::string(", found nothing") : ", found '" + quoted_token(tok[1]) + "'"));
      }
      if (k != index) {
        fail("expected '" + head + "', found index " + std::to_string(k) + " (records out of order or missing)");
      }
      first = 2;
    }
    const std::size_t found = tok.size() - first;
    if (found != static_cast<std::size_t>(count)) {
      fail("expected " + std::to_string(count) + " " + what + ", found " + std::to_string(found));
    }
    first_value_ = first;
  }

  /// The second half of `record`: the `count` values of the line `expect_record` accepted.
  void record_values(Eigen::Index count, const std::string& what, double* out) const {
    for (Eigen::Index k = 0; k < count; ++k) {
      const std::string_view t = tokens_[first_value_ + static_cast<std::size_t>(k)];
      double v = 0.0;
      const std::from_chars_result r = std::from_chars(t.data(), t.data() + t.size(), v);
      if (r.ec != std::errc{} || r.ptr != t.data() + t.size()) {
        fail("expected a number for " + what + " " + std::to_string(k) + ", found '" + quoted_token(t) + "'");
      }
      if (!std::isfinite(v)) {
        fail(what + " " + std::to_string(k) + " is not finite ('" + quoted_token(t) + "')");
      }
      out[k] = v;
    }
  }

  /// After the last record: only blank lines may follow.
  void expect_eof() {
    while (read_line()) {
      ++line_no_;
      if (line_.find_first_not_of(" \t\r") != std::string::npos) fail("unexpected content after 'end'");
    }
  }

  static bool parse_int(std::string_view t, long long& v) {
    const std::from_chars_result r = std::from_chars(t.data(), t.data() + t.size(), v);
    return r.ec == std::errc{} && r.ptr == t.data() + t.size();
  }

 private:
  /// std::getline with the length bound: false at end of input with nothing read.
  bool read_line() {
    line_.clear();
    std::streambuf* buf = in_.rdbuf();
    if (buf == nullptr || !in_.good()) return false;
    for (;;) {
      const int c = buf->sbumpc();
      if (c == std::char_traits<char>::eof()) {
        in_.setstate(std::ios::eofbit);
        return !line_.empty();
      }
      if (c == '\n') return true;
      if (line_.size() >= max_line_length_) {
        fail(line_no_ + 1, "line longer than " + std::to_string(max_line_length_) +
                               " bytes, the longest record of a valid file of these sizes (not an rbf file, or corrupt)");
      }
      line_ += static_cast<char>(c);
    }
  }

  std::istream& in_;
  std::string name_;
  std::string line_;
  std::vector<std::string_view> tokens_;
  std::size_t first_value_ = 0;  ///< index in tokens_ of the record's first value (expect_record)
  int line_no_ = 0;
  std::size_t max_line_length_ = kHeaderLineLength;
};

}  // namespace daectl::approximation::detail
