#include "common/formats/json_syntax.h"

#include <cstdio>

#include <cctype>
#include <string>

#include "absl/strings/str_cat.h"

namespace bpmcal {
namespace {

constexpr int kMaxDepth = 200;

class Checker {
 public:
  explicit Checker(absl::string_view text) : s_(text) {}

  absl::Status Run() {
    SkipSpace();
    if (AtEnd()) return Error("empty file (expected a JSON value)");
    if (!Value(0)) return error_;
    SkipSpace();
    if (!AtEnd())
      return Error(absl::StrCat("unexpected ", Describe(), " after the end of the value"));
    return absl::OkStatus();
  }

 private:
  bool AtEnd() const { return i_ >= s_.size(); }
  char Peek() const { return AtEnd() ? '\0' : s_[i_]; }

  std::string Describe() const {
    if (AtEnd()) return "end of file";
    const unsigned char c = static_cast<unsigned char>(s_[i_]);
    if (c < 0x20 || c >= 0x7f) return absl::StrCat("byte 0x", absl::Hex(c, absl::kZeroPad2));
    return absl::StrCat("'", std::string(1, s_[i_]), "'");
  }

  // Records the first error at the current position; always returns false.
  bool Fail(const std::string& reason) {
    if (error_.ok()) error_ = Error(reason);
    return false;
  }
  absl::Status Error(const std::string& reason) const {
    int line = 1, column = 1;
    for (size_t k = 0; k < i_ && k < s_.size(); ++k) {
      if (s_[k] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    return absl::InvalidArgumentError(
        absl::StrCat("line ", line, ", column ", column, ": ", reason));
  }

  void SkipSpace() {
    while (!AtEnd() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }

  bool Literal(absl::string_view word) {
    if (s_.substr(i_, word.size()) != word) return Fail(absl::StrCat("unexpected ", Describe()));
    i_ += word.size();
    return true;
  }

  bool Value(int depth) {
    if (depth > kMaxDepth) return Fail("nesting deeper than 200 levels");
    switch (Peek()) {
      case '{':
        return Object(depth);
      case '[':
        return Array(depth);
      case '"':
        return String();
      case 't':
        return Literal("true");
      case 'f':
        return Literal("false");
      case 'n':
        return Literal("null");
      case '/':
        return Fail("comments are not JSON");
      case '\'':
        return Fail("strings take double quotes in JSON");
      default:
        if (Peek() == '-' || (Peek() >= '0' && Peek() <= '9')) return Number();
        return Fail(absl::StrCat("expected a value, found ", Describe()));
    }
  }

  bool Object(int depth) {
    ++i_;  // '{'
    SkipSpace();
    if (Peek() == '}') return ++i_, true;
    for (;;) {
      SkipSpace();
      if (Peek() == '}') return Fail("trailing comma before '}'");
      if (Peek() != '"') return Fail(absl::StrCat("expected a \"field name\", found ", Describe()));
      if (!String()) return false;
      SkipSpace();
      if (Peek() != ':')
        return Fail(absl::StrCat("expected ':' after the field name, found ", Describe()));
      ++i_;
      SkipSpace();
      if (!Value(depth + 1)) return false;
      SkipSpace();
      if (Peek() == ',') {
        ++i_;
        continue;
      }
      if (Peek() == '}') return ++i_, true;
      return Fail(absl::StrCat("expected ',' or '}', found ", Describe()));
    }
  }

  bool Array(int depth) {
    ++i_;  // '['
    SkipSpace();
    if (Peek() == ']') return ++i_, true;
    for (;;) {
      SkipSpace();
      if (Peek() == ']') return Fail("trailing comma before ']'");
      if (!Value(depth + 1)) return false;
      SkipSpace();
      if (Peek() == ',') {
        ++i_;
        continue;
      }
      if (Peek() == ']') return ++i_, true;
      return Fail(absl::StrCat("expected ',' or ']', found ", Describe()));
    }
  }

  bool String() {
    ++i_;  // opening quote
    while (!AtEnd()) {
      const unsigned char c = static_cast<unsigned char>(s_[i_]);
      if (c == '"') return ++i_, true;
      if (c < 0x20) return Fail("control character in a string (escape it, e.g. \\n)");
      if (c == '\\') {
        ++i_;
        const char e = Peek();
        if (e == 'u') {
          for (int k = 1; k <= 4; ++k) {
            const char h = i_ + k < s_.size() ? s_[i_ + k] : '\0';
            if (!std::isxdigit(static_cast<unsigned char>(h))) {
              i_ += k;
              return Fail("\\u needs 4 hex digits");
            }
          }
          i_ += 5;
          continue;
        }
        if (std::string("\"\\/bfnrt").find(e) == std::string::npos || e == '\0') {
          return Fail(absl::StrCat("bad escape \\", Describe()));
        }
      }
      ++i_;
    }
    return Fail("unterminated string");
  }

  bool Digits() {
    if (!(Peek() >= '0' && Peek() <= '9'))
      return Fail(absl::StrCat("expected a digit, found ", Describe()));
    while (Peek() >= '0' && Peek() <= '9') ++i_;
    return true;
  }

  bool Number() {
    if (Peek() == '-') ++i_;
    if (Peek() == '0') {
      ++i_;
      if (Peek() >= '0' && Peek() <= '9') return Fail("numbers may not have leading zeros");
    } else if (!Digits()) {
      return false;
    }
    if (Peek() == '.') {
      ++i_;
      if (!Digits()) return false;
    }
    if (Peek() == 'e' || Peek() == 'E') {
      ++i_;
      if (Peek() == '+' || Peek() == '-') ++i_;
      if (!Digits()) return false;
    }
    return true;
  }

  absl::string_view s_;
  size_t i_ = 0;
  absl::Status error_;
};

}  // namespace

absl::Status CheckJsonSyntax(absl::string_view text) { return Checker(text).Run(); }

std::string JsonQuote(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
  return out;
}

}  // namespace bpmcal
