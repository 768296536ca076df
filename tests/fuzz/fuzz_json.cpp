// libFuzzer target: the strict JSON reader (src/para/io/json.cpp). Any input must either parse or
// throw json::ParseError (an InputError); anything else (another exception, a crash, undefined
// behaviour, a leak) is a bug the fuzzer reports. Built by scripts/fuzz.sh (PARA_FUZZ=ON, clang).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "para/io/json.hpp"

namespace {

/// Walks the whole tree, so that every accessor runs on what the parser built.
std::size_t visit(const para::json::Value& v) {
  std::size_t n = 1;
  if (v.is_string()) n += v.as_string().size();
  if (v.is_number()) n += v.as_number() > 0 ? 1 : 0;
  if (v.is_bool()) n += v.as_bool() ? 1 : 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v.is_object()) {
      n += v.key(i).size() + static_cast<std::size_t>(v.key_location(i).line);
      if (v.find(v.key(i)) != &v.items()[i]) __builtin_trap();  // keys are unique
    }
    n += visit(v.items()[i]);
  }
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const para::json::Value v = para::json::parse(text, "fuzz.json");
    volatile std::size_t sink = visit(v);
    (void)sink;
  } catch (const para::InputError&) {
  }
  return 0;
}
