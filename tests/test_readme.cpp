// The README's small complete scene example is a real scene: it is read from README.md, parsed,
// built and run for a short time through parabench.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "driver.hpp"
#include "para/io/scene_file.hpp"
#include "para/structural_model.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;

std::string readme_scene_example() {
  const fs::path readme = fs::path(__FILE__).parent_path().parent_path() / "README.md";
  std::ifstream in(readme);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const auto section = s.find("A small complete example");
  if (section == std::string::npos) return {};
  const auto begin = s.find("```json\n", section);
  const auto end = s.find("```", begin + 8);
  if (begin == std::string::npos || end == std::string::npos) return {};
  return s.substr(begin + 8, end - begin - 8);
}

TEST(Readme, SceneExampleParsesAndRuns) {
  const std::string json = readme_scene_example();
  ASSERT_FALSE(json.empty()) << "README.md has no scene example";
  const SceneFile f = parse_scene_file(json, "README.md");
  EXPECT_EQ(f.scene.membranes.size(), 2u);
  EXPECT_EQ(f.scene.cables.size(), 4u);
  EXPECT_EQ(f.probes.size(), 2u);
  const fs::path path =
      fs::temp_directory_path() / ("parabench_readme_scene_" + std::to_string(::getpid()) + ".json");
  std::ofstream(path) << json;
  std::ostringstream out, err;
  const int code =
      app::run_command({"--scene", path.string(), "--t-end", "0.05", "--quiet"}, app::Io{out, err, false});
  EXPECT_EQ(code, 0) << err.str();
  fs::remove(path);
}

}  // namespace
}  // namespace para
