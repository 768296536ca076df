// libFuzzer target: the run-configuration reader (src/para/cli/run_config.cpp) and its values
// applied as the command line's (src/para/cli/command_line.cpp). Any input must either give a
// CommandLine or throw an InputError; anything else is a bug the fuzzer reports. Built by
// scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "para/cli/command_line.hpp"
#include "para/cli/run_config.hpp"
#include "para/status.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const para::RunConfig config = para::parse_run_config(text, "fuzz_config.json");
    const para::CommandLine c = para::parse_command_line({}, config);
    if (c.dt && !(*c.dt > 0)) __builtin_trap();
    if (c.t_end && !(*c.t_end > 0)) __builtin_trap();
  } catch (const para::InputError&) {
  }
  return 0;
}
