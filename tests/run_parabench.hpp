#pragma once
// The parabench driver called in-process, with its exit code and output: shared by the tests.
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "driver.hpp"
#include "para/io/json.hpp"

namespace para::test_support {

struct Result {
  int code;
  std::string out, err;
};

inline Result run_parabench(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = app::run_command(args, app::Io{out, err, false});
  return {code, out.str(), err.str()};
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// An empty folder of the test's own (name + process id) in the temporary directory.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// The member `key` of a JSON object (a run summary); throws naming it if absent.
inline const json::Value& at(const json::Value& v, const std::string& key) {
  const json::Value* p = v.find(key);
  if (!p) throw std::runtime_error("summary: no '" + key + "'");
  return *p;
}

}  // namespace para::test_support
