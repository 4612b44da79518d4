// Line-oriented scanner over an in-memory text buffer, shared by the text readers (ASCII STL,
// OBJ, ASCII PLY, OFF). One pointer walk, std::from_chars for numbers, no per-token allocation.
// It enforces the text rules: no NUL bytes, no UTF-16, lines at most kMaxLineBytes, finite
// numbers; every error names the file and the line.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "pipeline/core/error.h"
#include "pipeline/core/text.h"

namespace meshprep::io {

inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;  // 1 MiB

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

class TextScanner {
 public:
  TextScanner(std::string_view data, std::string_view name) : name_(name) {
    const auto* u = reinterpret_cast<const unsigned char*>(data.data());
    if (data.size() >= 2 && ((u[0] == 0xFF && u[1] == 0xFE) || (u[0] == 0xFE && u[1] == 0xFF)))
      throw Error(ExitCode::InvalidInput, std::string(name_) + ": byte 0",
                  "UTF-16 text (byte order mark) is not supported; save the file as ASCII/UTF-8");
    if (data.size() >= 3 && u[0] == 0xEF && u[1] == 0xBB && u[2] == 0xBF) data.remove_prefix(3);
    p_ = next_ = data.data();
    end_ = data.data() + data.size();
    eol_ = p_;
  }

  // Advances to the next line; false at the end of the data. Checks length and NUL bytes.
  bool next_line() {
    if (next_ >= end_) return false;
    ++line_;
    p_ = next_;
    const std::size_t left = static_cast<std::size_t>(end_ - p_);
    const std::size_t window = left < kMaxLineBytes + 1 ? left : kMaxLineBytes + 1;
    const char* nl = static_cast<const char*>(std::memchr(p_, '\n', window));
    if (!nl) {
      if (left > kMaxLineBytes) fail("line longer than 1 MiB (binary data or a broken file?)");
      nl = end_;
    }
    if (static_cast<std::size_t>(nl - p_) > kMaxLineBytes) fail("line longer than 1 MiB");
    eol_ = nl;
    next_ = nl < end_ ? nl + 1 : end_;
    if (std::memchr(p_, '\0', static_cast<std::size_t>(eol_ - p_)))
      fail("NUL byte in text (binary data, or UTF-16 text which is not supported)");
    return true;
  }
  // Advances to the next line that holds a token not starting with `comment` (0: none).
  bool next_content_line(char comment) {
    while (next_line()) {
      skip_space();
      if (p_ < eol_ && *p_ != comment) return true;
    }
    return false;
  }

  void skip_space() {
    while (p_ < eol_ && is_space(*p_)) ++p_;
  }
  bool at_eol() {
    skip_space();
    return p_ >= eol_;
  }
  // Next whitespace-delimited token of the current line (empty at the end of the line).
  std::string_view token() {
    skip_space();
    const char* b = p_;
    while (p_ < eol_ && !is_space(*p_)) ++p_;
    return {b, static_cast<std::size_t>(p_ - b)};
  }
  // The next token of the current line without taking it.
  std::string_view peek_token() {
    skip_space();
    const char* e = p_;
    while (e < eol_ && !is_space(*e)) ++e;
    return {p_, static_cast<std::size_t>(e - p_)};
  }
  // Rest of the current line with surrounding white space removed.
  std::string_view rest() {
    skip_space();
    const char* e = eol_;
    while (e > p_ && is_space(e[-1])) --e;
    std::string_view r(p_, static_cast<std::size_t>(e - p_));
    p_ = eol_;
    return r;
  }

  // A finite double, delimited by white space or the end of the line.
  double read_double(const char* what) {
    skip_space();
    if (p_ >= eol_) fail(std::string("missing ") + what);
    const char* b = p_ + (*p_ == '+' ? 1 : 0);
    double v = 0;
    auto [ptr, ec] = std::from_chars(b, eol_, v);
    if (ec == std::errc::result_out_of_range) v = parse_out_of_range(b, ptr);
    else if (ec != std::errc() || (ptr < eol_ && !is_space(*ptr)))
      fail(std::string("expected a number for ") + what + ", found '" + show(b) + "'");
    if (!std::isfinite(v)) fail(std::string("non-finite number for ") + what + ": '" + show(b) + "'");
    p_ = ptr;
    return v;
  }
  // A decimal integer; stops at the first character that cannot continue it (e.g. '/').
  std::int64_t read_int(const char* what) {
    skip_space();
    if (p_ >= eol_) fail(std::string("missing ") + what);
    const char* b = p_ + (*p_ == '+' ? 1 : 0);
    std::int64_t v = 0;
    auto [ptr, ec] = std::from_chars(b, eol_, v);
    if (ec == std::errc::result_out_of_range) fail(std::string(what) + " out of range: '" + show(b) + "'");
    if (ec != std::errc()) fail(std::string("expected an integer for ") + what + ", found '" + show(b) + "'");
    p_ = ptr;
    return v;
  }
  // Like read_int, but the integer must end at white space or the end of the line.
  std::int64_t read_int_token(const char* what) {
    const std::int64_t v = read_int(what);
    if (p_ < eol_ && !is_space(*p_)) fail(std::string("expected an integer for ") + what + ", found '" + show(p_) + "'");
    return v;
  }
  // True at white space or the end of the line (does not move).
  bool at_delim() const { return p_ >= eol_ || is_space(*p_); }
  bool peek(char c) const { return p_ < eol_ && *p_ == c; }
  void advance() { if (p_ < eol_) ++p_; }
  void skip_nonspace() { while (p_ < eol_ && !is_space(*p_)) ++p_; }
  void skip_line() { p_ = eol_; }

  std::size_t line() const { return line_; }
  std::size_t remaining_bytes() const { return static_cast<std::size_t>(end_ - p_); }
  std::string where() const { return std::string(name_) + ": line " + std::to_string(line_); }
  // Byte offset of the start of the next line (for switching to binary after a text header).
  std::size_t next_offset(const char* base) const { return static_cast<std::size_t>(next_ - base); }
  [[noreturn]] void fail(const std::string& reason) const {
    throw Error(ExitCode::InvalidInput, where(), reason);
  }
  [[noreturn]] void fail(ExitCode code, const std::string& reason) const { throw Error(code, where(), reason); }

 private:
  // from_chars reports underflow and overflow alike; strtod tells them apart (underflow -> 0 or
  // subnormal, accepted; overflow -> inf, rejected by the caller).
  double parse_out_of_range(const char* b, const char* e) const {
    char buf[128];
    const std::size_t n = static_cast<std::size_t>(e - b) < sizeof(buf) - 1 ? static_cast<std::size_t>(e - b) : sizeof(buf) - 1;
    std::memcpy(buf, b, n);
    buf[n] = '\0';
    return std::strtod(buf, nullptr);
  }
  // At most 40 bytes of the token at b, printable ASCII as it is and every other byte as \xNN:
  // an error quotes the file without passing on binary content (or a secret's bytes) verbatim.
  std::string show(const char* b) const {
    std::string out;
    for (const char* e = b; e < eol_ && !is_space(*e) && e - b < 40; ++e) {
      const auto c = static_cast<unsigned char>(*e);
      if (c >= 0x20 && c < 0x7F) out += *e;
      else append_escaped_byte(out, c);
    }
    return out;
  }

  std::string_view name_;
  const char* p_ = nullptr;     // cursor inside the current line
  const char* eol_ = nullptr;   // end of the current line (at '\n' or the end)
  const char* next_ = nullptr;  // start of the next line
  const char* end_ = nullptr;
  std::size_t line_ = 0;
};

}  // namespace meshprep::io
