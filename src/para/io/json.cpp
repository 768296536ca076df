#include "para/io/json.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>
#include <system_error>

#include "para/excerpt.hpp"

namespace para::json {

std::string_view type_name(Type t) {
  switch (t) {
    case Type::Null:
      return "null";
    case Type::Boolean:
      return "a boolean";
    case Type::Number:
      return "a number";
    case Type::String:
      return "a string";
    case Type::Array:
      return "an array";
    case Type::Object:
      return "an object";
  }
  return "?";
}

bool Value::as_bool() const {
  if (type_ != Type::Boolean) throw std::logic_error("json: not a boolean");
  return boolean_;
}

double Value::as_number() const {
  if (type_ != Type::Number) throw std::logic_error("json: not a number");
  return number_;
}

const std::string& Value::as_string() const {
  if (type_ != Type::String) throw std::logic_error("json: not a string");
  return string_;
}

int Value::find_index(std::string_view key) const {
  if (type_ != Type::Object) return -1;
  for (std::size_t i = 0; i < keys_.size(); ++i)
    if (keys_[i] == key) return static_cast<int>(i);
  return -1;
}

const Value* Value::find(std::string_view key) const {
  const int i = find_index(key);
  return i < 0 ? nullptr : &items_[static_cast<std::size_t>(i)];
}

/// Recursive-descent parser over one text; tracks line and column of the cursor.
class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : s_(text), source_(source) {}

  Value document() {
    if (s_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // byte-order mark
    skip_whitespace();
    Value v = value(0);
    skip_whitespace();
    if (pos_ < s_.size()) fail(here(), "expected the end of the input after the top-level value");
    return v;
  }

 private:
  std::string_view s_;
  const std::string& source_;
  std::size_t pos_ = 0;
  int line_ = 1, column_ = 1;

  Location here() const { return {line_, column_}; }
  bool at_end() const { return pos_ >= s_.size(); }
  unsigned char peek() const { return static_cast<unsigned char>(s_[pos_]); }

  void advance() {
    const unsigned char c = peek();
    ++pos_;
    if (c == '\n') {
      ++line_;
      column_ = 1;
    } else if ((c & 0xC0) != 0x80) {  // continuation bytes belong to the previous character
      ++column_;
    }
  }

  static std::string quoted(std::string_view text) {
    std::string out;
    out.reserve(text.size() + 2);
    out.push_back('\'');
    out.append(text);
    out.push_back('\'');
    return out;
  }

  /// What the cursor is on, for "found ..." in messages.
  std::string found() const {
    if (at_end()) return "the end of the input";
    const unsigned char c = peek();
    if (c == '\n') return "a line break";
    if (c == '\r') return "a carriage return";
    if (c == '\t') return "a tab";
    if (std::isalnum(c)) {  // a word: show it whole ("NaN", "tru", "Infinity")
      std::size_t e = pos_;
      while (e < s_.size() && e - pos_ < 24 &&
             (std::isalnum(static_cast<unsigned char>(s_[e])) || s_[e] == '_'))
        ++e;
      return quoted(s_.substr(pos_, e - pos_));
    }
    if (c >= 0x20 && c < 0x7F) return quoted(s_.substr(pos_, 1));
    char buf[16];
    std::snprintf(buf, sizeof buf, "byte 0x%02X", c);
    return buf;
  }

  [[noreturn]] void fail(Location at, const std::string& expected, bool with_found = true) const {
    std::string msg =
        source_ + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": " + expected;
    if (with_found) msg += ", found " + found();
    throw ParseError(msg, at);
  }

  void skip_whitespace() {
    while (!at_end()) {
      const unsigned char c = peek();
      if (c != ' ' && c != '\t' && c != '\n' && c != '\r') break;
      advance();
    }
  }

  Value value(int depth) {
    if (at_end()) fail(here(), "expected a value (an object, array, string, number, true, false or null)");
    const unsigned char c = peek();
    switch (c) {
      case '{':
        return object(depth);
      case '[':
        return array(depth);
      case '"': {
        Value v;
        v.type_ = Type::String;
        v.location_ = here();
        v.string_ = string();
        return v;
      }
      case 't':
        return literal("true", Type::Boolean, true);
      case 'f':
        return literal("false", Type::Boolean, false);
      case 'n':
        return literal("null", Type::Null, false);
      default:
        if (c == '-' || (c >= '0' && c <= '9')) return number();
        if (c == '/') fail(here(), "expected a value (comments are not allowed in JSON)");
        fail(here(), "expected a value (an object, array, string, number, true, false or null)");
    }
  }

  Value literal(std::string_view word, Type type, bool b) {
    Value v;
    v.location_ = here();
    if (s_.substr(pos_, word.size()) != word)
      fail(here(), "expected a value (an object, array, string, number, true, false or null)");
    for (std::size_t i = 0; i < word.size(); ++i) advance();
    v.type_ = type;
    v.boolean_ = b;
    return v;
  }

  void enter(int depth) const {
    if (depth >= kMaxDepth)
      fail(here(), "expected at most " + std::to_string(kMaxDepth) + " nested arrays and objects", false);
  }

  Value object(int depth) {
    enter(depth);
    Value v;
    v.type_ = Type::Object;
    v.location_ = here();
    advance();  // '{'
    skip_whitespace();
    if (!at_end() && peek() == '}') {
      advance();
      return v;
    }
    std::map<std::string, Location> seen;
    bool after_comma = false;
    for (;;) {
      if (at_end() || peek() != '"')
        fail(here(), after_comma ? "expected a string key after ',' (trailing commas are not allowed)"
                                 : "expected a string key or '}'");
      const Location key_at = here();
      std::string key = string();
      if (const auto it = seen.find(key); it != seen.end())
        fail(key_at,
             "expected each key once in an object: \"" + excerpt(key) + "\" is repeated (first at line " +
                 std::to_string(it->second.line) + ", column " + std::to_string(it->second.column) + ")",
             false);
      seen.emplace(key, key_at);
      skip_whitespace();
      if (at_end() || peek() != ':') fail(here(), "expected ':' after the key \"" + excerpt(key) + "\"");
      advance();
      skip_whitespace();
      v.items_.push_back(value(depth + 1));
      v.keys_.push_back(std::move(key));
      v.key_locations_.push_back(key_at);
      skip_whitespace();
      if (!at_end() && peek() == ',') {
        advance();
        skip_whitespace();
        after_comma = true;
        continue;
      }
      if (!at_end() && peek() == '}') {
        advance();
        return v;
      }
      fail(here(), "expected ',' or '}' after the value of \"" + excerpt(v.keys_.back()) + "\"");
    }
  }

  Value array(int depth) {
    enter(depth);
    Value v;
    v.type_ = Type::Array;
    v.location_ = here();
    advance();  // '['
    skip_whitespace();
    if (!at_end() && peek() == ']') {
      advance();
      return v;
    }
    for (;;) {
      if (!at_end() && peek() == ']' && !v.items_.empty())
        fail(here(), "expected a value after ',' (trailing commas are not allowed)", false);
      v.items_.push_back(value(depth + 1));
      skip_whitespace();
      if (!at_end() && peek() == ',') {
        advance();
        skip_whitespace();
        continue;
      }
      if (!at_end() && peek() == ']') {
        advance();
        return v;
      }
      fail(here(), "expected ',' or ']' after an array element");
    }
  }

  static void append_utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  /// Four hex digits after "\u" (the cursor is on the first).
  unsigned hex4() {
    unsigned cp = 0;
    for (int k = 0; k < 4; ++k) {
      if (at_end() || !std::isxdigit(peek())) fail(here(), "expected 4 hex digits after \\u");
      const unsigned char c = peek();
      cp = 16 * cp + static_cast<unsigned>(c <= '9' ? c - '0' : (c | 0x20) - 'a' + 10);
      advance();
    }
    return cp;
  }

  /// Copies one raw UTF-8 character of 2–4 bytes, checking it is well formed.
  void utf8_char(std::string& out) {
    const Location at = here();
    const unsigned char c = peek();
    int n = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      n = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 2;
      if (c == 0xE0) lo = 0xA0;  // no overlong forms
      if (c == 0xED) hi = 0x9F;  // no UTF-16 surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 3;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;  // ≤ U+10FFFF
    } else {
      fail(at, "expected valid UTF-8 text");
    }
    out += static_cast<char>(c);
    advance();
    for (int k = 0; k < n; ++k) {
      const unsigned char b = at_end() ? 0 : peek();
      if (b < (k == 0 ? lo : 0x80) || b > (k == 0 ? hi : 0xBF)) fail(at, "expected valid UTF-8 text", false);
      out += static_cast<char>(b);
      advance();
    }
  }

  /// A string; the cursor is on the opening quote.
  std::string string() {
    const Location start = here();
    const std::string started =
        " that starts at line " + std::to_string(start.line) + ", column " + std::to_string(start.column);
    advance();
    std::string out;
    for (;;) {
      if (at_end()) fail(here(), "expected '\"' to close the string" + started);
      const unsigned char c = peek();
      if (c == '"') {
        advance();
        return out;
      }
      if (c == '\n' || c == '\r')
        fail(here(), "expected '\"' to close the string" + started +
                         " (a line break inside a string must be written \\n)");
      if (c < 0x20)
        fail(here(), "expected a printable character in the string (control characters must be escaped)");
      if (c >= 0x80) {
        utf8_char(out);
        continue;
      }
      if (c != '\\') {
        out += static_cast<char>(c);
        advance();
        continue;
      }
      const Location esc = here();
      advance();  // '\\'
      const unsigned char e = at_end() ? 0 : peek();
      static constexpr std::string_view kSimple = "\"\\/bfnrt", kDecoded = "\"\\/\b\f\n\r\t";
      if (e == 'u') {
        advance();
        unsigned cp = hex4();
        if (cp >= 0xDC00 && cp <= 0xDFFF)
          fail(esc, "expected a high surrogate (\\uD800-\\uDBFF) before the low surrogate \\u" + hex(cp),
               false);
        if (cp >= 0xD800 && cp <= 0xDBFF) {
          const Location at = here();
          if (s_.substr(pos_, 2) != "\\u")
            fail(at, "expected a low surrogate (\\uDC00-\\uDFFF) after the high surrogate \\u" + hex(cp));
          advance();
          advance();
          const unsigned low = hex4();
          if (low < 0xDC00 || low > 0xDFFF)
            fail(at,
                 "expected a low surrogate (\\uDC00-\\uDFFF) after the high surrogate \\u" + hex(cp) +
                     ", found \\u" + hex(low),
                 false);
          cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
        }
        append_utf8(out, cp);
      } else if (e != 0 && kSimple.find(static_cast<char>(e)) != std::string_view::npos) {
        out += kDecoded[kSimple.find(static_cast<char>(e))];
        advance();
      } else {
        fail(here(), "expected an escape (\\\" \\\\ \\/ \\b \\f \\n \\r \\t or \\uXXXX) after '\\'");
      }
    }
  }

  static std::string hex(unsigned cp) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "%04X", cp);
    return buf;
  }

  bool digit() const { return !at_end() && peek() >= '0' && peek() <= '9'; }

  Value number() {
    Value v;
    v.type_ = Type::Number;
    v.location_ = here();
    const std::size_t begin = pos_;
    bool integer = true;
    if (peek() == '-') advance();
    if (!digit()) fail(here(), "expected a digit after '-'");
    if (peek() == '0') {
      advance();
      if (digit())
        fail(here(),
             "expected '.', 'e' or the end of the number after a leading 0 (leading zeros are not allowed)");
    } else {
      while (digit()) advance();
    }
    if (!at_end() && peek() == '.') {
      integer = false;
      advance();
      if (!digit()) fail(here(), "expected a digit after the decimal point");
      while (digit()) advance();
    }
    if (!at_end() && (peek() == 'e' || peek() == 'E')) {
      integer = false;
      advance();
      if (!at_end() && (peek() == '+' || peek() == '-')) advance();
      if (!digit()) fail(here(), "expected a digit in the exponent");
      while (digit()) advance();
    }
    const char* first = s_.data() + begin;
    const char* last = s_.data() + pos_;
    double x = 0;
    const auto [ptr, ec] = std::from_chars(first, last, x);
    if (ec == std::errc::result_out_of_range || ptr != last)
      fail(v.location_,
           "expected a number within the range of a double, found " + excerpt(std::string_view(first, last)),
           false);
    v.number_ = x;
    v.integer_ = integer;
    return v;
  }
};

Value parse(std::string_view text, const std::string& source) {
  return Parser(text, source).document();
}

namespace {

const char* file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

/// Closes a file descriptor when it goes out of scope.
struct FdCloser {
  int fd;
  ~FdCloser() { ::close(fd); }
};

}  // namespace

std::string read_text_file(const std::string& path) {
  // Regular files only: a FIFO would block the open (O_NONBLOCK makes it return at once, and the
  // fstat then refuses it) and a device such as /dev/zero would never end.
  const std::string name = excerpt(path, 1024);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(name + ": cannot open the file for reading (" + std::strerror(errno) + ")");
  const FdCloser closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(name + ": cannot stat the file (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode))
    throw InputError(name + ": expected a regular file, found " + file_kind(st.st_mode));
  std::string text;
  text.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(name + ": read error (" + std::strerror(errno) + ")");
    }
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

Value parse_file(const std::string& path) {
  return parse(read_text_file(path), path);
}

}  // namespace para::json
