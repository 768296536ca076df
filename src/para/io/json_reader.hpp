#pragma once
/// Checked access to parsed JSON (json.hpp) for the project's input files (scene files, problem
/// files, run configurations): every failure is an InputError naming the file, the line and
/// column, the key path ("nodes[3].x") and what was expected; an unknown key gets the nearest
/// allowed one as a suggestion ("did you mean 'drag_area'?").
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "para/io/json.hpp"
#include "para/types.hpp"

namespace para::json {

/// A short description of a value for "got ..." in messages ("null", "1.5", "\"text\"", "an object").
std::string describe(const Value& v);

/// "; did you mean 'x'?" for the candidate nearest to `word` (edit distance, or `word` a prefix
/// of it), or "" when none is near.
std::string suggestion(std::string_view word, const std::vector<std::string>& candidates);

/// "path.key" and "path[i]": key paths for messages (the key cut to a readable length).
std::string child(const std::string& path, std::string_view key);
std::string child(const std::string& path, std::size_t i);

/// Checked access to JSON values of one file.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }

  /// "FILE:LINE:COL" of a value.
  std::string where(Location at) const;

  [[noreturn]] void fail(Location at, const std::string& path, const std::string& msg) const;
  [[noreturn]] void fail(const Value& at, const std::string& path, const std::string& msg) const;
  /// "expected WHAT, got <the value>".
  [[noreturn]] void expected(const Value& v, const std::string& path, const std::string& what) const;

  const Value& object(const Value& v, const std::string& path, const std::string& what = "an object") const;
  const Value& array(const Value& v, const std::string& path, const std::string& what = "an array") const;
  const Value& nonempty_array(const Value& v, const std::string& path, const std::string& what) const;

  /// Rejects keys not in `allowed`, suggesting the nearest allowed one.
  void keys(const Value& obj, const std::string& path, std::initializer_list<const char*> allowed) const;
  void keys(const Value& obj, const std::string& path, const std::vector<std::string>& allowed) const;

  const Value& required(const Value& obj, const std::string& path, const char* key,
                        const std::string& what) const;

  double number(const Value& v, const std::string& path, const std::string& what) const;
  double positive(const Value& v, const std::string& path, const std::string& what) const;
  double non_negative(const Value& v, const std::string& path, const std::string& what) const;
  const std::string& string(const Value& v, const std::string& path, const std::string& what) const;
  bool boolean(const Value& v, const std::string& path, const std::string& what) const;
  /// An integer written without fraction or exponent, |x| <= 2e9.
  long integer(const Value& v, const std::string& path, const std::string& what) const;
  Vec3 vec3(const Value& v, const std::string& path, const std::string& what) const;

  /// A name (the string `v`) that is not one of `names`: "unknown KIND "x"; did you mean ...".
  [[noreturn]] void unknown_name(const Value& v, const std::string& path, const std::string& kind,
                                 const std::vector<std::string>& names) const;

 private:
  std::string file_;
};

/// Rejects a NUL character in any key or string below `v`: the run file stores names and text as
/// C strings (HDF5 attributes), which end at the first NUL, and a file name would name another file.
void reject_nul(const Reader& r, const Value& v, const std::string& path);

/// A number as JSON text that reads back as the same double (shortest round trip, std::to_chars).
std::string number_text(double x);

}  // namespace para::json
