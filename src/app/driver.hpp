#pragma once
/// The parabench driver: parses the command line (para/cli/command_line.hpp), makes the problem
/// (or scene), the model and the integrator from the registries, runs them with a progress line
/// and an optional HDF5 run file, and prints the resolved parameters and a summary table.
///   exit codes: 0 success; 1 the run stopped early; 2 bad input; 130 / 143 SIGINT / SIGTERM.
#include <iosfwd>
#include <string>
#include <vector>

namespace para::app {

/// Where the driver writes, and how it shows progress (not with --quiet): on a terminal a line
/// redrawn in place; otherwise, if log_every > 0, a log line every log_every seconds of wall time.
struct Io {
  std::ostream& out;
  std::ostream& err;
  bool terminal = false;
  double log_every = 0;  ///< s; 0: no progress log lines
};

/// Runs parabench with `args` (without the program name); returns the exit code.
int run_command(const std::vector<std::string>& args, const Io& io);

/// main(): std::cout / std::cerr; the progress line if isatty(2), else a log line every 5 s.
int main(int argc, char** argv);

}  // namespace para::app
