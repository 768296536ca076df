#pragma once
/// The parabench driver: parses the command line (para/cli/command_line.hpp), makes the problem
/// (or scene), the model and the integrator from the registries, runs them with a progress line
/// and an optional HDF5 run file, and prints the resolved parameters and a summary table.
///   exit codes: 0 success; 1 the run stopped early; 2 bad input; 130 / 143 SIGINT / SIGTERM.
#include <iosfwd>
#include <string>
#include <vector>

namespace para::app {

/// Where the driver writes, and whether a progress line may be drawn (stderr is a terminal).
struct Io {
  std::ostream& out;
  std::ostream& err;
  bool terminal = false;
};

/// Runs parabench with `args` (without the program name); returns the exit code.
int run_command(const std::vector<std::string>& args, const Io& io);

/// main(): std::cout / std::cerr, progress only if isatty(2).
int main(int argc, char** argv);

}  // namespace para::app
