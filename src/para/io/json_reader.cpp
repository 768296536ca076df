#include "para/io/json_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "para/excerpt.hpp"
#include "para/params.hpp"
#include "para/status.hpp"

namespace para::json {

/// A short description of a value for "got ..." in messages.
std::string describe(const Value& v) {
  switch (v.type()) {
    case json::Type::Null:
      return "null";
    case json::Type::Boolean:
      return v.as_bool() ? "true" : "false";
    case json::Type::Number:
      return format_time(v.as_number());
    case json::Type::String: {
      std::string quoted(1, '"');  // not "\"" + ...: GCC 12 warns falsely (-Wrestrict) there
      quoted += excerpt(v.as_string(), 40);
      quoted += '"';
      return quoted;
    }
    case json::Type::Array:
      return "an array of " + std::to_string(v.size());
    case json::Type::Object:
      return "an object";
  }
  return "?";
}

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

/// "; did you mean 'x'?" for the nearest candidate, if it is near.
std::string suggestion(std::string_view word, const std::vector<std::string>& candidates) {
  const std::size_t near = std::max<std::size_t>(2, word.size() / 3);
  std::size_t best = std::string::npos;
  std::string pick;
  for (const auto& c : candidates) {
    // The distance is at least the difference of the lengths: skip the far ones unmeasured (a
    // 10 MB word against every candidate would take seconds).
    const std::size_t gap = word.size() > c.size() ? word.size() - c.size() : c.size() - word.size();
    if (gap > near || gap >= best) continue;
    const std::size_t d = edit_distance(word, c);
    if (d < best) best = d, pick = c;
  }
  if (!pick.empty() && best <= near) return "; did you mean '" + excerpt(pick) + "'?";
  if (word.size() >= 3)  // an abbreviation: "drag" for "drag_area"
    for (const auto& c : candidates)
      if (c.rfind(word, 0) == 0) return "; did you mean '" + excerpt(c) + "'?";
  return "";
}

/// "path.key", the key cut for messages (a key path only ever appears in messages).
std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? excerpt(key) : path + "." + excerpt(key);
}
std::string child(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string Reader::where(Location at) const {
  return file_ + ":" + std::to_string(at.line) + ":" + std::to_string(at.column);
}

void Reader::fail(Location at, const std::string& path, const std::string& msg) const {
  throw InputError(where(at) + ": " + path + ": " + msg);
}

void Reader::fail(const Value& at, const std::string& path, const std::string& msg) const {
  fail(at.location(), path, msg);
}

void Reader::expected(const Value& v, const std::string& path, const std::string& what) const {
  fail(v, path, "expected " + what + ", got " + describe(v));
}

const Value& Reader::object(const Value& v, const std::string& path, const std::string& what) const {
  if (!v.is_object()) expected(v, path, what);
  return v;
}

const Value& Reader::array(const Value& v, const std::string& path, const std::string& what) const {
  if (!v.is_array()) expected(v, path, what);
  return v;
}

const Value& Reader::nonempty_array(const Value& v, const std::string& path, const std::string& what) const {
  if (!v.is_array() || v.size() == 0) expected(v, path, what);
  return v;
}

void Reader::keys(const Value& obj, const std::string& path,
                  std::initializer_list<const char*> allowed) const {
  keys(obj, path, std::vector<std::string>(allowed.begin(), allowed.end()));
}

void Reader::keys(const Value& obj, const std::string& path, const std::vector<std::string>& allowed) const {
  for (std::size_t i = 0; i < obj.size(); ++i) {
    const std::string& k = obj.key(i);
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    fail(obj.key_location(i), child(path, k),
         "unknown key" + suggestion(k, allowed) + " (expected one of: " + join_names(allowed) + ")");
  }
}

const Value& Reader::required(const Value& obj, const std::string& path, const char* key,
                              const std::string& what) const {
  const Value* v = obj.find(key);
  if (!v) fail(obj, path, "missing required key '" + std::string(key) + "' (" + what + ")");
  return *v;
}

double Reader::number(const Value& v, const std::string& path, const std::string& what) const {
  if (!v.is_number()) expected(v, path, what);
  return v.as_number();
}

double Reader::positive(const Value& v, const std::string& path, const std::string& what) const {
  const double x = number(v, path, what + " > 0");
  if (!(x > 0)) expected(v, path, what + " > 0");
  return x;
}

double Reader::non_negative(const Value& v, const std::string& path, const std::string& what) const {
  const double x = number(v, path, what + " >= 0");
  if (!(x >= 0)) expected(v, path, what + " >= 0");
  return x;
}

const std::string& Reader::string(const Value& v, const std::string& path, const std::string& what) const {
  if (!v.is_string()) expected(v, path, what);
  return v.as_string();
}

bool Reader::boolean(const Value& v, const std::string& path, const std::string& what) const {
  if (!v.is_bool()) expected(v, path, what);
  return v.as_bool();
}

long Reader::integer(const Value& v, const std::string& path, const std::string& what) const {
  if (!v.is_integer() || std::abs(v.as_number()) > 2e9) expected(v, path, what);
  return static_cast<long>(v.as_number());
}

Vec3 Reader::vec3(const Value& v, const std::string& path, const std::string& what) const {
  if (!v.is_array() || v.size() != 3) expected(v, path, what + " [x, y, z]");
  Vec3 x;
  for (std::size_t i = 0; i < 3; ++i)
    x[static_cast<Eigen::Index>(i)] = number(v.items()[i], child(path, i), "a number");
  return x;
}

void Reader::unknown_name(const Value& v, const std::string& path, const std::string& kind,
                          const std::vector<std::string>& names) const {
  fail(v, path,
       "unknown " + kind + " \"" + excerpt(v.as_string()) + "\"" + suggestion(v.as_string(), names) +
           " (expected one of: " + join_names(names) + ")");
}

/// Rejects a NUL character in any key or string: the run file stores names and text as C strings
/// (HDF5 attributes), which end at the first NUL, and a file name would name another file.
void reject_nul(const Reader& r, const Value& v, const std::string& path) {
  if (v.is_string() && v.as_string().find('\0') != std::string::npos)
    r.fail(v, path.empty() ? "(top level)" : path,
           "expected text without NUL characters (\\u0000), got " + describe(v));
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Value& item = v.items()[i];
    if (v.is_object() && v.key(i).find('\0') != std::string::npos)
      r.fail(v.key_location(i), child(path, v.key(i)),
             "expected a key without NUL characters (\\u0000), got \"" + excerpt(v.key(i)) + "\"");
    if (item.is_string() || item.size() > 0)
      reject_nul(r, item, v.is_object() ? child(path, v.key(i)) : child(path, i));
  }
}

std::string number_text(double x) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  if (ec != std::errc()) throw std::logic_error("number_text: to_chars failed");
  return std::string(buf, end);  // finite x: a valid JSON number ("0.3025", "1e-08")
}

}  // namespace para::json
