// libFuzzer target: the Gmsh MSH 4.1 reader (src/para/io/gmsh.cpp). Any input must either give a
// mesh whose indices are all in range or throw an InputError; anything else (another exception,
// a crash, undefined behaviour) is a bug the fuzzer reports. Built by scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "para/io/gmsh.hpp"
#include "para/status.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const para::GmshMesh m = para::GmshMesh::parse(text, "fuzz.msh");
    // What the scene reader relies on: every element and group index is valid.
    for (const auto& e : m.elements())
      for (const int n : e.nodes)
        if (n < 0 || n >= m.n_nodes()) __builtin_trap();
    for (int i = 0; i < m.n_nodes(); ++i)
      if (m.node_index(m.node_tag(i)) != i) __builtin_trap();
    for (const auto& g : m.groups()) {
      if (m.find_group(g.name, g.dim) != &g) __builtin_trap();  // one group per name and dimension
      for (const int e : g.elements)
        if (e < 0 || static_cast<std::size_t>(e) >= m.elements().size()) __builtin_trap();
      for (const int n : g.nodes)
        if (n < 0 || n >= m.n_nodes()) __builtin_trap();
      try {
        m.check_usable(g);
      } catch (const para::InputError&) {
      }
    }
    volatile std::size_t sink = m.group_list().size();
    (void)sink;
  } catch (const para::InputError&) {
  }
  return 0;
}
