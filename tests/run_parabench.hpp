#pragma once
// The parabench driver called in-process, with its exit code and output: shared by the tests.
#include <sstream>
#include <string>
#include <vector>

#include "driver.hpp"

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

}  // namespace para::test_support
