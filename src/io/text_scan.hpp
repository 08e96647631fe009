#pragma once
// Whitespace-separated token scanner for the text formats; errors name the file and line.
#include <charconv>
#include <string>
#include <string_view>

#include "gcmap/errors.hpp"

namespace gcmap::io {

class TextScanner {
 public:
  TextScanner(std::string_view text, std::string file) : t_(text), file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw IoError(file_ + ": line " + std::to_string(line_) + ": " + what);
  }
  bool at_end() {
    skip_space();
    return p_ >= t_.size();
  }
  int line() const { return line_; }
  void skip_line() {
    while (p_ < t_.size() && t_[p_] != '\n') ++p_;
    if (p_ < t_.size()) {
      ++p_;
      ++line_;
    }
  }
  /// Next token on the current line; empty at end of line.
  std::string_view token_on_line() {
    while (p_ < t_.size() && (t_[p_] == ' ' || t_[p_] == '\t' || t_[p_] == '\r')) ++p_;
    const size_t b = p_;
    while (p_ < t_.size() && !is_space(t_[p_])) ++p_;
    return t_.substr(b, p_ - b);
  }
  std::string_view token(const char* what) {
    skip_space();
    if (p_ >= t_.size()) fail(std::string("unexpected end of file, expected ") + what);
    const size_t b = p_;
    while (p_ < t_.size() && !is_space(t_[p_])) ++p_;
    return t_.substr(b, p_ - b);
  }
  double number(const char* what) { return to_number(token(what), what); }
  long long integer(const char* what) { return to_integer(token(what), what); }
  double to_number(std::string_view tok, const char* what) const {
    double v = 0;
    const char* b = tok.data();
    if (!tok.empty() && tok[0] == '+') ++b;
    auto r = std::from_chars(b, tok.data() + tok.size(), v);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size())
      fail(std::string("expected ") + what + ", found '" + std::string(tok.substr(0, 40)) + "'");
    return v;
  }
  long long to_integer(std::string_view tok, const char* what) const {
    long long v = 0;
    auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size())
      fail(std::string("expected ") + what + ", found '" + std::string(tok.substr(0, 40)) + "'");
    return v;
  }
  size_t pos() const { return p_; }
  size_t remaining() const { return t_.size() - p_; }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
  void skip_space() {
    while (p_ < t_.size() && is_space(t_[p_])) {
      if (t_[p_] == '\n') ++line_;
      ++p_;
    }
  }
  std::string_view t_;
  std::string file_;
  size_t p_ = 0;
  int line_ = 1;
};

}  // namespace gcmap::io
