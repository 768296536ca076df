// The README's small complete scene example is a real scene: it is read from README.md, parsed,
// built and run for a short time through parabench; and the README's first command (the cross
// canopy's smoke opening) runs as written and reports what the README says it reports.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "driver.hpp"
#include "para/fe/structural_model.hpp"
#include "para/io/scene_file.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;

std::string readme_text() {
  std::ifstream in(fs::path(__FILE__).parent_path().parent_path() / "README.md");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string readme_scene_example() {
  const std::string s = readme_text();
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

/// The arguments of the first `build/src/app/parabench` command in README.md's first code block.
std::vector<std::string> readme_first_command() {
  const std::string s = readme_text();
  const auto block = s.find("```sh\n");
  const std::string exe = "build/src/app/parabench";
  const auto at = s.find(exe, block);
  if (block == std::string::npos || at == std::string::npos) return {};
  std::istringstream line(s.substr(at + exe.size(), s.find('\n', at) - at - exe.size()));
  std::vector<std::string> args;
  for (std::string w; line >> w && w != "#";) args.push_back(w);
  return args;
}

TEST(Readme, TheFirstCommandOpensACrossCanopyAndReportsWhatHappened) {
  std::vector<std::string> args = readme_first_command();
  ASSERT_FALSE(args.empty()) << "README.md's first code block has no parabench command";
  EXPECT_EQ(args.front(), "--problem");
  const fs::path dir = fs::temp_directory_path() / ("parabench_readme_first_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == "--out") args[i + 1] = (dir / args[i + 1]).string();
  std::ostringstream out, err;
  const int code = app::run_command(args, app::Io{out, err, false});
  ASSERT_EQ(code, 0) << err.str();
  for (const char* what : {"problem cross", "opening_time", "peak_line_tension", "descent_speed", "max E err",
                           "run file:", "summary:"})
    EXPECT_NE(out.str().find(what), std::string::npos) << what << "\n" << out.str();
  EXPECT_TRUE(fs::exists(dir / "cross.h5"));
  EXPECT_TRUE(fs::exists(dir / "cross.xdmf"));
  EXPECT_TRUE(fs::exists(dir / "cross.summary.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace para
