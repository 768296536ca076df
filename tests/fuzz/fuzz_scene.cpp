// libFuzzer target: the scene-file reader (src/para/io/scene_file.cpp) on the JSON reader and,
// for "mesh": {"file": "square.msh"}, the Gmsh reader (the scene is named as if it were in
// tests/data, so the seed scenes find their mesh). Any input must either give a scene that makes
// a StructuralModel and an initial state, or throw an InputError; anything else is a bug the
// fuzzer reports. Built by scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "para/fe/structural_model.hpp"
#include "para/io/scene_file.hpp"
#include "para/status.hpp"

#ifndef PARA_FUZZ_DATA_DIR
#error "PARA_FUZZ_DATA_DIR (the folder of the seed meshes) must be defined"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  static const std::string path = std::string(PARA_FUZZ_DATA_DIR) + "/fuzz_scene.json";
  try {
    const para::SceneFile f = para::parse_scene_file(text, path);
    const para::StructuralModel model(f.scene);
    const para::State s = para::initial_state(f, model.dofs());
    if (s.u.size() != model.n_dofs()) __builtin_trap();
    for (const auto& p : f.probes)
      if (p.node < 0 || p.node >= model.n_nodes()) __builtin_trap();
  } catch (const para::InputError&) {
  }
  return 0;
}
