#pragma once
/// A small, strict JSON reader (RFC 8259) for scene files. Every value keeps the line and column
/// where it starts, so that a later check can point into the user's file.
///
/// Strict means: no comments, no trailing commas, no NaN or Infinity, no leading '+' or leading
/// zeros, no duplicate keys in an object, no raw control characters in strings, valid UTF-8
/// only. Numbers are converted with std::from_chars; one outside the range of a double is an
/// error. Strings decode every escape, \uXXXX and surrogate pairs included, to UTF-8. A leading
/// UTF-8 byte-order mark is skipped. Nesting is limited to kMaxDepth levels.
///
/// Lines and columns are 1-based; a column counts characters (UTF-8 code points), a tab is one.
/// Errors throw json::ParseError: "SOURCE:LINE:COL: expected ..., found ...".
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "para/status.hpp"

namespace para::json {

/// Where a value or key starts in its source text (1-based).
struct Location {
  int line = 0;
  int column = 0;
};

enum class Type { Null, Boolean, Number, String, Array, Object };

/// "null", "a boolean", "a number", "a string", "an array", "an object".
std::string_view type_name(Type t);

/// Deepest nesting of arrays and objects accepted.
inline constexpr int kMaxDepth = 200;

/// One parsed JSON value. Objects keep their members in source order.
class Value {
 public:
  /// Type of this value.
  Type type() const { return type_; }
  /// Where the value starts in the source.
  Location location() const { return location_; }

  /// Whether this is null.
  bool is_null() const { return type_ == Type::Null; }
  /// Whether this is true or false.
  bool is_bool() const { return type_ == Type::Boolean; }
  /// Whether this is a number.
  bool is_number() const { return type_ == Type::Number; }
  /// Whether this is a number written without fraction or exponent ("12", "-3", not "12.0").
  bool is_integer() const { return type_ == Type::Number && integer_; }
  /// Whether this is a string.
  bool is_string() const { return type_ == Type::String; }
  /// Whether this is an array.
  bool is_array() const { return type_ == Type::Array; }
  /// Whether this is an object.
  bool is_object() const { return type_ == Type::Object; }

  /// The boolean; std::logic_error if this is not one.
  bool as_bool() const;
  /// The number; std::logic_error if this is not one.
  double as_number() const;
  /// The decoded (UTF-8) string; std::logic_error if this is not one.
  const std::string& as_string() const;

  /// Number of elements (array) or members (object); 0 for anything else.
  std::size_t size() const { return items_.size(); }
  /// Array elements, or object member values in source order.
  const std::vector<Value>& items() const { return items_; }
  /// Key of object member i.
  const std::string& key(std::size_t i) const { return keys_.at(i); }
  /// Where the key of object member i starts.
  Location key_location(std::size_t i) const { return key_locations_.at(i); }
  /// The member named `key` of an object, or nullptr (also if this is not an object).
  const Value* find(std::string_view key) const;
  /// Index of the member named `key`, or -1.
  int find_index(std::string_view key) const;

 private:
  friend class Parser;
  Type type_ = Type::Null;
  Location location_;
  bool boolean_ = false;
  bool integer_ = false;
  double number_ = 0;
  std::string string_;
  std::vector<Value> items_;             ///< array elements or object member values
  std::vector<std::string> keys_;        ///< object keys, parallel to items_
  std::vector<Location> key_locations_;  ///< object key locations, parallel to items_
};

/// A syntax error, with the place it was found.
class ParseError : public InputError {
 public:
  /// `message` is the full text "SOURCE:LINE:COL: expected ...".
  ParseError(const std::string& message, Location where) : InputError(message), where_(where) {}
  /// Line and column of the error.
  Location location() const { return where_; }

 private:
  Location where_;
};

/// Parses one JSON document; `source` names it in error messages (usually the file path).
Value parse(std::string_view text, const std::string& source);

/// Reads and parses the file at `path`; a file that cannot be read is an InputError naming it.
Value parse_file(const std::string& path);

/// Reads a whole file into a string; an InputError naming `path` if it cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace para::json
