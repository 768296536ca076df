// Scene files: a JSON scene on a Gmsh mesh loads into the expected Scene and StructuralModel
// (DOFs, mass, pressure groups, schedules, run settings), and every kind of bad scene is an
// InputError naming the file, the line and column, the key path and what was expected.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "para/fe/structural_model.hpp"
#include "para/io/json.hpp"
#include "para/io/scene_file.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;

std::string data_path(const std::string& name) {
  return (fs::path(__FILE__).parent_path() / "data" / name).string();
}

/// A folder for the scenes written by these tests, removed at exit.
const fs::path& scratch() {
  struct Dir {
    fs::path path = fs::temp_directory_path() / ("parabench-scene-tests-" + std::to_string(::getpid()));
    Dir() { fs::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = (scratch() / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// "L:C" of the first occurrence of `anchor` in `text` (1-based; the texts here are ASCII).
std::string place_of(const std::string& text, const std::string& anchor) {
  const auto pos = text.find(anchor);
  EXPECT_NE(pos, std::string::npos) << "scene text lacks the anchor: " << anchor;
  if (pos == std::string::npos) return "?";
  const auto line_start = text.rfind('\n', pos == 0 ? 0 : pos - 1);
  const std::size_t column = line_start == std::string::npos || pos == 0 ? pos + 1 : pos - line_start;
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n');
  return std::to_string(line) + ":" + std::to_string(column);
}

struct Edit {
  std::string from, to;
};

std::string edited(std::string text, const std::vector<Edit>& edits) {
  for (const auto& e : edits) {
    const auto pos = text.find(e.from);
    EXPECT_NE(pos, std::string::npos) << "scene text lacks: " << e.from;
    if (pos != std::string::npos) text.replace(pos, e.from.size(), e.to);
  }
  return text;
}

/// Writes `text` as bad.json, loads it, and checks the error names "FILE:L:C: PATH: " at the
/// anchor, and contains every word.
void expect_scene_error(const std::string& text, const std::string& anchor, const std::string& key_path,
                        const std::vector<std::string>& words) {
  const std::string file = write("bad.json", text);
  try {
    load_scene_file(file);
    ADD_FAILURE() << "accepted a bad scene (" << key_path << ")";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    const std::string where =
        file + ":" + place_of(text, anchor) + ": " + (key_path.empty() ? "" : key_path + ": ");
    EXPECT_EQ(msg.rfind(where, 0), 0u) << "message: " << msg << "\nwanted prefix: " << where;
    for (const auto& w : words)
      EXPECT_NE(msg.find(w), std::string::npos) << "message: " << msg << "\nmissing: " << w;
  }
}

// ---- the round trip on square.msh -------------------------------------------------------------

constexpr double kE = 0.207e9, kNu = 0.3, kH = 3.048e-5, kRho = 309.3, kTapeArea = 9.29e-6;

TEST(SceneFile, MeshSceneLoads) {
  const SceneFile f = load_scene_file(data_path("square_scene.json"));
  const Scene& s = f.scene;
  EXPECT_EQ(f.description.substr(0, 11), "A 2 m x 1 m");
  EXPECT_TRUE(fs::equivalent(f.mesh_file, data_path("square.msh")));
  // Nodes in $Nodes order, all used; the tags come along.
  ASSERT_EQ(s.nodes.size(), 7u);
  EXPECT_EQ(f.node_tags, (std::vector<std::int64_t>{1, 2, 3, 4, 5, 7, 10}));
  EXPECT_EQ(s.nodes[5], Vec3(1, 1, 0));
  EXPECT_EQ(s.nodes[6], Vec3(1, 0.5, -2));
  // Membranes: two triangles and the quadrangle, all fabric.
  ASSERT_EQ(s.membranes.size(), 3u);
  EXPECT_EQ(s.membranes[0].nodes, (std::vector<int>{0, 4, 5}));     // tags 1 5 7
  EXPECT_EQ(s.membranes[2].nodes, (std::vector<int>{4, 1, 2, 5}));  // tags 5 2 3 7
  ASSERT_EQ(s.membrane_properties.size(), 1u);
  const auto& fabric = s.membrane_properties[0];
  EXPECT_EQ(fabric.name, "fabric");
  EXPECT_EQ(fabric.youngs_modulus, kE);
  EXPECT_EQ(fabric.poisson_ratio, kNu);
  EXPECT_EQ(fabric.thickness, kH);
  EXPECT_EQ(fabric.density, kRho);
  // Cables: 6 edge tapes at the node distance (1 m each), then 4 lines at 1.02 × √5.25 m.
  ASSERT_EQ(s.cables.size(), 10u);
  ASSERT_EQ(s.cable_properties.size(), 2u);
  EXPECT_DOUBLE_EQ(s.cable_properties[0].axial_stiffness, kE * kTapeArea);
  EXPECT_DOUBLE_EQ(s.cable_properties[0].linear_density, kRho * kTapeArea);
  EXPECT_EQ(s.cable_properties[1].axial_stiffness, 2000.0);
  EXPECT_EQ(s.cable_properties[1].diameter, 0.002);
  EXPECT_EQ(s.cable_properties[1].drag_coefficient, 1.1);
  const double line_L0 = 1.02 * std::sqrt(1.0 + 0.25 + 4.0);
  for (int k = 0; k < 6; ++k) {
    EXPECT_DOUBLE_EQ(s.cables[k].cut_length, 1.0) << k;
    EXPECT_EQ(s.cables[k].property, 0);
    EXPECT_EQ(s.cables[k].schedule, -1);
  }
  for (int k = 6; k < 10; ++k) {
    EXPECT_DOUBLE_EQ(s.cables[k].cut_length, line_L0) << k;
    EXPECT_EQ(s.cables[k].property, 1);
    EXPECT_EQ(s.cables[k].nodes[1], 6);
    ASSERT_GE(s.cables[k].schedule, 0);
    EXPECT_DOUBLE_EQ(s.schedules[static_cast<std::size_t>(s.cables[k].schedule)](5.0), 1.05);  // "reel"
  }
  // Payload, load, gravity, air, damping, mass matrix choice.
  ASSERT_EQ(s.point_masses.size(), 1u);
  EXPECT_EQ(s.point_masses[0].node, 6);
  EXPECT_EQ(s.point_masses[0].mass, 10.0);
  EXPECT_EQ(s.point_masses[0].drag_area, 0.5);
  ASSERT_EQ(s.nodal_loads.size(), 1u);
  EXPECT_EQ(s.nodal_loads[0].node, 5);  // tag 7
  EXPECT_EQ(s.nodal_loads[0].force, Vec3(0, 0, 5));
  EXPECT_DOUBLE_EQ(s.schedules[static_cast<std::size_t>(s.nodal_loads[0].schedule)](3.0), 0.75);  // "open"
  EXPECT_EQ(s.schedules.size(), 2u);
  EXPECT_EQ(s.gravity, Vec3(0, 0, -9.81));
  EXPECT_EQ(s.air.density, 1.222);
  EXPECT_EQ(s.air.wind, Vec3(1, 0, 0));
  EXPECT_DOUBLE_EQ(s.damping.eta(2.5), 2.0 + 0.5 * (0.1 - 2.0));
  EXPECT_DOUBLE_EQ(s.damping.eta(7.0), 0.1);
  EXPECT_EQ(s.damping.lambda, 0.001);
  EXPECT_FALSE(s.lumped_mass);
  EXPECT_TRUE(s.lumped_cable_mass);
  // Pressure groups: "canopy" (3 elements) with ψ = "open", "right" (the quadrangle) with inline ψ.
  ASSERT_EQ(s.pressure_groups.size(), 2u);
  EXPECT_EQ(s.pressure_groups[0].name, "all");
  EXPECT_EQ(s.pressure_groups[0].membranes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(s.pressure_groups[0].pressure, 100.0);
  EXPECT_EQ(s.pressure_groups[0].factor(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(s.pressure_groups[0].factor(1.0), 0.5);
  EXPECT_DOUBLE_EQ(s.pressure_groups[0].factor(3.0), 0.75);
  EXPECT_DOUBLE_EQ(s.pressure_groups[0].factor(5.0), 0.5);
  EXPECT_EQ(s.pressure_groups[1].name, "right");
  EXPECT_EQ(s.pressure_groups[1].membranes, (std::vector<int>{2}));
  EXPECT_EQ(s.pressure_groups[1].pressure, -20.0);
  EXPECT_DOUBLE_EQ(s.pressure_groups[1].factor(0.25), 0.25);
  // Fixed: tag 1 entirely, the other edge nodes in z, the payload free.
  ASSERT_EQ(s.fixed.size(), 7u);
  EXPECT_EQ(s.fixed[0], (std::array<bool, 3>{true, true, true}));
  for (int N = 1; N <= 5; ++N)
    EXPECT_EQ(s.fixed[static_cast<std::size_t>(N)], (std::array<bool, 3>{false, false, true})) << N;
  EXPECT_EQ(s.fixed[6], (std::array<bool, 3>{false, false, false}));
  // Run settings, initial state, probes.
  EXPECT_EQ(f.t_end, 10.0);
  ASSERT_TRUE(f.dt.has_value());
  EXPECT_EQ(*f.dt, 0.01);
  EXPECT_EQ(f.output_every, 0.1);
  EXPECT_EQ(f.snapshot_interval, 0.0);
  EXPECT_EQ(f.snapshot_times, (std::vector<double>{0, 1, 5}));
  EXPECT_EQ(Vec3(f.initial_displacement.col(6)), Vec3(0.1, 0, 0));
  EXPECT_EQ(Vec3(f.initial_velocity.col(6)), Vec3(0, 0, -5));
  EXPECT_EQ(f.initial_displacement.leftCols(6).norm() + f.initial_velocity.leftCols(6).norm(), 0.0);
  ASSERT_EQ(f.probes.size(), 2u);
  EXPECT_EQ(f.probes[0].name, "apex");
  EXPECT_EQ(f.probes[0].node, 5);
  EXPECT_EQ(f.probes[1].name, "payload");
  EXPECT_EQ(f.probes[1].node, 6);
}

TEST(SceneFile, MeshSceneGivesTheExpectedModel) {
  const SceneFile f = load_scene_file(data_path("square_scene.json"));
  const StructuralModel m(f.scene);
  // 7 nodes × 3 − (3 at tag 1 + z at the 5 other edge nodes).
  EXPECT_EQ(m.n_dofs(), 7 * 3 - (3 + 5));
  // ρ h A (A = 2 m²) + tapes ρ a · 6 m + lines μ · 4 · 1.02 √5.25 + payload.
  const double expected =
      kRho * kH * 2.0 + kRho * kTapeArea * 6.0 + 0.004 * 4 * 1.02 * std::sqrt(5.25) + 10.0;
  EXPECT_NEAR(m.total_mass(), expected, 1e-12 * expected);
  EXPECT_TRUE(m.terms().pressure);
  EXPECT_TRUE(m.terms().drag);
  EXPECT_TRUE(m.terms().cut_length_schedule);
  // The initial state on the free DOFs: payload x displaced by 0.1, payload z moving at −5 m/s.
  const State st = initial_state(f, m.dofs());
  ASSERT_EQ(st.u.size(), m.n_dofs());
  EXPECT_EQ(st.u[m.dofs().dof(6, 0)], 0.1);
  EXPECT_EQ(st.v[m.dofs().dof(6, 2)], -5.0);
  EXPECT_EQ(st.u.cwiseAbs().sum(), 0.1);
  EXPECT_EQ(st.v.cwiseAbs().sum(), 5.0);
  EXPECT_EQ(st.a.norm(), 0.0);
}

TEST(SceneFile, InlineSceneLoads) {
  const SceneFile f = load_scene_file(data_path("inline_scene.json"));
  const Scene& s = f.scene;
  EXPECT_TRUE(f.mesh_file.empty());
  EXPECT_TRUE(f.node_tags.empty());
  ASSERT_EQ(s.nodes.size(), 5u);
  EXPECT_TRUE(s.fixed.empty());
  EXPECT_EQ(s.cable_properties[0].axial_stiffness, 1e9 * 1e-6);
  EXPECT_EQ(s.cable_properties[0].linear_density, 1000 * 1e-6);
  EXPECT_EQ(s.cables[0].cut_length, 1.5);
  EXPECT_DOUBLE_EQ(s.cables[1].cut_length, std::sqrt(0.25 + 0.25 + 1.0));
  ASSERT_EQ(s.pressure_groups.size(), 1u);
  EXPECT_EQ(s.pressure_groups[0].membranes, (std::vector<int>{1}));
  EXPECT_EQ(s.pressure_groups[0].factor(3.0), 1.0);  // no factor: constant 1
  EXPECT_EQ(s.damping.eta(0.0), 0.5);
  EXPECT_FALSE(f.dt.has_value());
  EXPECT_EQ(f.snapshot_interval, 0.25);
  // "all" first, then the "top" set overrides its two nodes.
  for (int N : {0, 1, 4}) EXPECT_EQ(Vec3(f.initial_velocity.col(N)), Vec3(-30, 0, 0)) << N;
  for (int N : {2, 3}) EXPECT_EQ(Vec3(f.initial_velocity.col(N)), Vec3(-30, 0, 1)) << N;
  const StructuralModel m(s);
  EXPECT_EQ(m.n_dofs(), 15);
  // ρ h · 1 m² + μ (1.5 + √1.5) + 2 kg.
  const double expected = 500 * 1e-4 * 1.0 + 1e-3 * (1.5 + std::sqrt(1.5)) + 2.0;
  EXPECT_NEAR(m.total_mass(), expected, 1e-12 * expected);
}

// ---- bad inline scenes ------------------------------------------------------------------------

const std::string kInline = R"({
  "units": "SI",
  "nodes": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, -1]],
  "membrane_properties": {
    "fabric": {"E": 2.07e8, "nu": 0.3, "thickness": 3e-5, "density": 300}
  },
  "cable_properties": {
    "line": {"EA": 1000, "linear_density": 0.01}
  },
  "membranes": [
    {"nodes": [0, 1, 2, 3], "property": "fabric"}
  ],
  "cables": [
    {"nodes": [0, 4], "property": "line", "cut_length": 1.3},
    {"nodes": [2, 4], "property": "line", "cut_length": "distance"}
  ],
  "point_masses": [{"node": 4, "mass": 2}],
  "schedules": {"ramp": {"times": [0, 1], "values": [0, 1]}},
  "pressure_groups": [{"elements": [0], "pressure": 50, "factor": "ramp"}],
  "node_sets": {"corners": [0, 1]},
  "fixed": [{"group": "corners"}],
  "probes": {"tip": 4},
  "time": {"t_end": 2, "dt": 0.01}
}
)";

void bad_inline(const std::vector<Edit>& edits, const std::string& anchor, const std::string& key_path,
                const std::vector<std::string>& words) {
  expect_scene_error(edited(kInline, edits), anchor, key_path, words);
}

TEST(SceneFile, BaseOfTheBadScenesIsGood) {
  const SceneFile f = parse_scene_file(kInline, write("good.json", kInline).c_str());
  EXPECT_EQ(f.scene.nodes.size(), 5u);
  EXPECT_EQ(f.probes.at(0).node, 4);
  EXPECT_EQ(StructuralModel(f.scene).n_dofs(), 15 - 6);
}

TEST(SceneFile, MalformedJson) {
  const std::string text = edited(kInline, {{"\"units\": \"SI\",", "\"units\": \"SI\",,"}});
  expect_scene_error(text, ",\n  \"nodes\"", "", {"expected a string key after ','"});
  const std::string dup = edited(kInline, {{"{\"tip\": 4}", "{\"tip\": 4, \"tip\": 3}"}});
  expect_scene_error(dup, "\"tip\": 3", "", {"\"tip\" is repeated"});
}

TEST(SceneFile, MissingRequiredKeys) {
  bad_inline({{", \"thickness\": 3e-5", ""}}, "{\"E\": 2.07e8", "membrane_properties.fabric",
             {"missing required key 'thickness'"});
  bad_inline({{",\n  \"time\": {\"t_end\": 2, \"dt\": 0.01}", ""}}, "{\n  \"units\"", "(top level)",
             {"missing required key 'time'"});
  bad_inline({{"{\"EA\": 1000, \"linear_density\": 0.01}", "{\"E\": 1e9, \"linear_density\": 0.01}"}},
             "{\"E\": 1e9", "cable_properties.line", {"missing required key 'area'"});
  bad_inline({{"{\"node\": 4, \"mass\": 2}", "{\"node\": 4}"}}, "{\"node\": 4}", "point_masses[0]",
             {"missing required key 'mass'"});
}

TEST(SceneFile, WrongTypes) {
  bad_inline({{"\"nu\": 0.3", "\"nu\": \"0.3\""}}, "\"0.3\"", "membrane_properties.fabric.nu",
             {"expected Poisson's ratio nu in (-1, 0.5)", "got \"0.3\""});
  bad_inline({{"\"dt\": 0.01", "\"dt\": \"small\""}}, "\"small\"", "time.dt",
             {"a time step (s) > 0", "got \"small\""});
  bad_inline({{"{\"tip\": 4}", "[4]"}}, "[4]", "probes", {"an object {name: node}", "got an array of 1"});
  bad_inline({{"\"units\": \"SI\",", "\"units\": \"SI\",\n  \"gravity\": [0, -9.81],"}}, "[0, -9.81]",
             "gravity", {"[x, y, z]", "got an array of 2"});
  bad_inline({{"\"nodes\": [0, 4]", "\"nodes\": [0, 4.0]"}}, "4.0]", "cables[0].nodes[1]",
             {"an index in [0, 5)"});
  bad_inline({{"[0, 1, 2, 3]", "[0, 1, 2, 3, 4]"}}, "[0, 1, 2, 3, 4]", "membranes[0].nodes",
             {"3 (triangle) or 4 (quadrilateral) nodes"});
}

TEST(SceneFile, UnknownKeysSuggestTheNearest) {
  bad_inline({{"\"thickness\"", "\"thicknes\""}}, "\"thicknes\"", "membrane_properties.fabric.thicknes",
             {"unknown key", "did you mean 'thickness'?"});
  bad_inline({{"\"units\": \"SI\"", "\"unit\": \"SI\""}}, "\"unit\"", "unit",
             {"unknown key", "did you mean 'units'?"});
  bad_inline({{"\"cut_length\": 1.3", "\"cut_lenght\": 1.3"}}, "\"cut_lenght\"", "cables[0].cut_lenght",
             {"did you mean 'cut_length'?", "expected one of: nodes, property, cut_length, schedule"});
}

TEST(SceneFile, OutOfRangeValues) {
  bad_inline({{"\"E\": 2.07e8", "\"E\": 0"}}, "0, \"nu\"", "membrane_properties.fabric.E",
             {"expected Young's modulus E (Pa) > 0", "got 0"});
  bad_inline({{"\"nu\": 0.3", "\"nu\": 0.5"}}, "0.5, \"thickness\"", "membrane_properties.fabric.nu",
             {"(-1, 0.5)", "got 0.5"});
  bad_inline({{"\"nu\": 0.3", "\"nu\": -1"}}, "-1,", "membrane_properties.fabric.nu",
             {"(-1, 0.5)", "got -1"});
  bad_inline({{"\"thickness\": 3e-5", "\"thickness\": -3e-5"}}, "-3e-5",
             "membrane_properties.fabric.thickness", {"a thickness (m) > 0", "got -3e-05"});
  bad_inline({{"\"density\": 300", "\"density\": -300"}}, "-300", "membrane_properties.fabric.density",
             {"a density (kg/m^3) >= 0", "got -300"});
  bad_inline({{"\"cut_length\": 1.3", "\"cut_length\": -1.3"}}, "-1.3", "cables[0].cut_length",
             {"a cut length (m) > 0", "got -1.3"});
  bad_inline({{"\"cut_length\": \"distance\"", "\"cut_length\": \"dist\""}}, "\"dist\"",
             "cables[1].cut_length", {"\"distance\" or {\"factor\": f}", "got \"dist\""});
  bad_inline({{"\"cut_length\": \"distance\"", "\"cut_length\": {\"factor\": 0}"}}, "0}}",
             "cables[1].cut_length.factor", {"a factor > 0"});
  bad_inline({{"\"t_end\": 2", "\"t_end\": 0"}}, "0, \"dt\"", "time.t_end", {"an end time (s) > 0", "got 0"});
  bad_inline({{"\"mass\": 2", "\"mass\": -2"}}, "-2}", "point_masses[0].mass", {"a mass (kg) > 0"});
  bad_inline({{"\"units\": \"SI\"", "\"units\": \"imperial\""}}, "\"imperial\"", "units", {"\"SI\""});
  bad_inline({{"{\"group\": \"corners\"}", "{\"group\": \"corners\", \"components\": \"xw\"}"}}, "\"xw\"",
             "fixed[0].components", {"subset of \"xyz\""});
  bad_inline({{"\"times\": [0, 1]", "\"times\": [1, 1]"}}, "1], \"values\"", "schedules.ramp.times[1]",
             {"increase strictly"});
  bad_inline({{"\"values\": [0, 1]", "\"values\": [0]"}}, "[0]}", "schedules.ramp.values",
             {"expected 2 values", "got 1"});
  bad_inline({{"\"units\": \"SI\",",
               "\"units\": \"SI\",\n  \"damping\": {\"eta\": {\"times\": [0, 1], \"values\": [1, -1]}},"}},
             "{\"times\": [0, 1], \"values\": [1, -1]}", "damping.eta", {">= 0", "minimum of -1"});
  bad_inline({{"\"cut_length\": 1.3}",
               "\"cut_length\": 1.3, \"schedule\": {\"times\": [0, 1], \"values\": [1, 0]}}"}},
             "{\"times\": [0, 1], \"values\": [1, 0]}}", "cables[0].schedule", {"stays > 0", "minimum of 0"});
  bad_inline({{"\"dt\": 0.01}", "\"dt\": 0.01, \"snapshot_times\": [0, 3]}"}}, "3]}",
             "time.snapshot_times[1]", {"a time in [0, t_end = 2]"});
}

TEST(SceneFile, ConflictingKeys) {
  bad_inline({{"\"units\": \"SI\",", "\"units\": \"SI\",\n  \"mesh\": {\"file\": \"x.msh\"},"}},
             "{\"file\": \"x.msh\"}", "mesh", {"either \"nodes\" or \"mesh\""});
  bad_inline(
      {{"{\"EA\": 1000, \"linear_density\": 0.01}", "{\"EA\": 1000, \"E\": 1e9, \"linear_density\": 0.01}"}},
      "\"E\": 1e9", "cable_properties.line.E", {"either \"EA\" or \"E\""});
  bad_inline({{"\"linear_density\": 0.01}", "\"linear_density\": 0.01, \"drag_coefficient\": 1.2}"}}, "1.2}",
             "cable_properties.line.drag_coefficient", {"\"diameter\" > 0"});
  bad_inline({{"{\"group\": \"corners\"}", "{\"group\": \"corners\", \"nodes\": [0]}"}},
             "{\"group\": \"corners\", \"nodes\"", "fixed[0]",
             {"exactly one of 'node', 'nodes', 'group' or 'all'", "got 2"});
  bad_inline({{"\"dt\": 0.01}", "\"dt\": 0.01, \"snapshot_interval\": 1, \"snapshot_times\": [0]}"}}, "[0]}",
             "time.snapshot_times", {"either \"snapshot_interval\" or \"snapshot_times\""});
  // The old name of the interval is named with its new one (it meant seconds, --snapshot-every counts).
  bad_inline({{"\"dt\": 0.01}", "\"dt\": 0.01, \"snapshot_every\": 1}"}}, "\"snapshot_every\"",
             "time.snapshot_every", {"renamed \"snapshot_interval\"", "counts outputs"});
  bad_inline(
      {{"\"probes\"", "\"initial\": {\"velocity\": [{\"all\": true, \"value\": [2, 0, 0]}]},\n  \"probes\""}},
      "[2, 0, 0]", "initial.velocity[0].value",
      {"expected 0 in component x of node 0, which is fixed", "got 2"});
}

TEST(SceneFile, DanglingNodeReferences) {
  bad_inline({{"\"nodes\": [0, 4]", "\"nodes\": [0, 9]"}}, "9]", "cables[0].nodes[1]",
             {"an index in [0, 5) into \"nodes\"", "got 9"});
  bad_inline({{"[0, 1, 2, 3]", "[0, 1, 2, 7]"}}, "7]", "membranes[0].nodes[3]",
             {"an index in [0, 5)", "got 7"});
  bad_inline({{"{\"node\": 4, \"mass\": 2}", "{\"node\": 5, \"mass\": 2}"}}, "5, \"mass\"",
             "point_masses[0].node", {"got 5"});
  bad_inline({{"\"tip\": 4", "\"tip\": -1"}}, "-1}", "probes.tip", {"got -1"});
  bad_inline({{"\"corners\": [0, 1]", "\"corners\": [0, 11]"}}, "11]", "node_sets.corners[1]", {"got 11"});
  bad_inline({{"\"elements\": [0]", "\"elements\": [1]"}}, "1], \"pressure\"",
             "pressure_groups[0].elements[0]", {"an index in [0, 1) into \"membranes\"", "got 1"});
  bad_inline({{"[0, 1, 2, 3]", "[0, 1, 2, 1]"}}, "1], \"property\"", "membranes[0].nodes[3]",
             {"distinct nodes"});
}

TEST(SceneFile, UnknownNames) {
  bad_inline({{"\"property\": \"fabric\"", "\"property\": \"fabirc\""}}, "\"fabirc\"",
             "membranes[0].property", {"unknown membrane property \"fabirc\"", "did you mean 'fabric'?"});
  bad_inline({{"\"property\": \"line\"", "\"property\": \"rope\""}}, "\"rope\"", "cables[0].property",
             {"unknown cable property \"rope\"", "expected one of: line"});
  bad_inline({{"\"factor\": \"ramp\"", "\"factor\": \"rmap\""}}, "\"rmap\"", "pressure_groups[0].factor",
             {"unknown schedule \"rmap\"", "did you mean 'ramp'?"});
  bad_inline({{"{\"group\": \"corners\"}", "{\"group\": \"corner\"}"}}, "\"corner\"}", "fixed[0].group",
             {"unknown group \"corner\"", "did you mean 'corners'?"});
}

TEST(SceneFile, CableGroups) {
  // Inline cables name their group; "cable_groups" sets a group's options.
  const std::string text =
      edited(kInline,
             {{"\"cut_length\": 1.3}", "\"cut_length\": 1.3, \"group\": \"lines\"}"},
              {"\"cut_length\": \"distance\"}", "\"cut_length\": \"distance\", \"group\": \"lines\"}"},
              {"\"point_masses\"", "\"cable_groups\": {\"lines\": {\"line\": false}},\n  \"point_masses\""}});
  const SceneFile f = parse_scene_file(text, write("groups.json", text));
  ASSERT_EQ(f.scene.cable_groups.size(), 1u);
  EXPECT_EQ(f.scene.cable_groups[0].name, "lines");
  EXPECT_EQ(f.scene.cable_groups[0].cables, (std::vector<int>{0, 1}));
  EXPECT_FALSE(f.scene.cable_groups[0].is_line);
  // Mesh cables are grouped by their Gmsh group names, in mesh.cables order.
  const SceneFile mesh = load_scene_file(data_path("square_scene.json"));
  ASSERT_EQ(mesh.scene.cable_groups.size(), 2u);
  EXPECT_EQ(mesh.scene.cable_groups[0].name, "edge");
  EXPECT_EQ(mesh.scene.cable_groups[1].name, "lines");
  EXPECT_EQ(mesh.scene.cable_groups[0].cables.size() + mesh.scene.cable_groups[1].cables.size(),
            mesh.scene.cables.size());
  EXPECT_TRUE(mesh.scene.cable_groups[1].is_line);
  // Bad names and options.
  bad_inline({{"\"cut_length\": 1.3}", "\"cut_length\": 1.3, \"group\": \"a/b\"}"}}, "\"a/b\"",
             "cables[0].group", {"expected a cable group name of letters", "got \"a/b\""});
  bad_inline({{"\"cut_length\": 1.3}", "\"cut_length\": 1.3, \"group\": 3}"}}, "3}", "cables[0].group",
             {"expected a cable group name, got 3"});
  bad_inline({{"\"cut_length\": 1.3}", "\"cut_length\": 1.3, \"group\": \"lines\"}"},
              {"\"point_masses\"", "\"cable_groups\": {\"line\": {\"line\": false}},\n  \"point_masses\""}},
             "\"line\": {\"line\"", "cable_groups.line",
             {"unknown cable group \"line\"", "did you mean 'lines'?"});
  bad_inline({{"\"cut_length\": 1.3}", "\"cut_length\": 1.3, \"group\": \"lines\"}"},
              {"\"point_masses\"", "\"cable_groups\": {\"lines\": {\"line\": 1}},\n  \"point_masses\""}},
             "1}}", "cable_groups.lines.line", {"expected true or false, got 1"});
  bad_inline({{"\"cut_length\": 1.3}", "\"cut_length\": 1.3, \"group\": \"lines\"}"},
              {"\"point_masses\"", "\"cable_groups\": {\"lines\": {\"lines\": true}},\n  \"point_masses\""}},
             "\"lines\": true", "cable_groups.lines.lines", {"unknown key"});
}

TEST(SceneFile, ModelChecksAreRethrownWithTheFileName) {
  // Node 2 moved onto the x axis: the quadrilateral (0, 1, 2, 3) is no longer a valid element.
  const std::string text = edited(kInline, {{"[1, 1, 0]", "[2, 0, 0]"}});
  const std::string file = write("bad.json", text);
  try {
    load_scene_file(file);
    ADD_FAILURE() << "accepted a degenerate quadrilateral";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(file + ": membrane element 0", 0), 0u) << msg;
    EXPECT_NE(msg.find("membrane element 0 is membranes[0]"), std::string::npos) << msg;
  }
}

// ---- bad mesh scenes --------------------------------------------------------------------------

std::string mesh_scene(const std::string& mesh_path) {
  return R"({
  "mesh": {
    "file": ")" +
         mesh_path + R"(",
    "membranes": {"canopy": "fabric"},
    "cables": {"lines": "line"}
  },
  "membrane_properties": {"fabric": {"E": 2.07e8, "nu": 0.3, "thickness": 3e-5, "density": 300}},
  "cable_properties": {"line": {"EA": 1000, "linear_density": 0.01}},
  "point_masses": [{"node": 10, "mass": 2}],
  "pressure_groups": [{"group": "canopy", "pressure": 10}],
  "fixed": [{"group": "edge", "components": "z"}],
  "time": {"t_end": 1}
}
)";
}

void bad_mesh_scene(const std::vector<Edit>& edits, const std::string& anchor, const std::string& key_path,
                    const std::vector<std::string>& words) {
  expect_scene_error(edited(mesh_scene(data_path("square.msh")), edits), anchor, key_path, words);
}

TEST(SceneFile, MeshBaseIsGood) {
  const SceneFile f = load_scene_file(write("mesh_good.json", mesh_scene(data_path("square.msh"))));
  EXPECT_EQ(f.scene.nodes.size(), 7u);
  EXPECT_EQ(f.scene.cables.size(), 4u);
  EXPECT_EQ(StructuralModel(f.scene).n_dofs(), 21 - 6);
}

TEST(SceneFile, BadMeshFile) {
  // Missing.
  const std::string missing = mesh_scene("/nonexistent/none.msh");
  expect_scene_error(missing, "\"/nonexistent/none.msh\"", "mesh.file",
                     {"/nonexistent/none.msh", "cannot open"});
  // Version 2.2: the scene's place first, then the mesh file's line.
  const std::string square = json::read_text_file(data_path("square.msh"));
  const std::string v22 = write("v22.msh", edited(square, {{"4.1 0 8", "2.2 0 8"}}));
  expect_scene_error(mesh_scene(v22), "\"" + v22 + "\"", "mesh.file",
                     {v22 + ":2: ", "version 2.2", "4.1 ASCII"});
  // A used group holding second-order quadrangles.
  const std::string q8_text = edited(square, {{"2 2 3 1\n13 5 2 3 7\n", "2 2 16 1\n13 5 2 3 7 1 2 3 4\n"}});
  const std::string q8 = write("q8.msh", q8_text);
  const auto block_line =
      1 + std::count(q8_text.begin(), q8_text.begin() + static_cast<std::ptrdiff_t>(q8_text.find("2 2 16 1")),
                     '\n');
  expect_scene_error(mesh_scene(q8), "\"canopy\": \"fabric\"", "mesh.membranes.canopy",
                     {q8 + ":" + std::to_string(block_line) + ": ", "type 16"});
}

TEST(SceneFile, BadMeshReferences) {
  bad_mesh_scene({{"{\"canopy\": \"fabric\"}", "{\"canopi\": \"fabric\"}"}}, "\"canopi\"",
                 "mesh.membranes.canopi", {"unknown surface group \"canopi\"", "did you mean 'canopy'?"});
  bad_mesh_scene({{"{\"lines\": \"line\"}", "{\"canopy\": \"line\"}"}}, "\"canopy\": \"line\"",
                 "mesh.cables.canopy", {"a curve group (dimension 1)", "of dimension 2"});
  bad_mesh_scene({{"{\"node\": 10, \"mass\": 2}", "{\"node\": 6, \"mass\": 2}"}}, "6, \"mass\"",
                 "point_masses[0].node", {"a node tag of", "got 6 (no such node)"});
  bad_mesh_scene({{"{\"group\": \"canopy\", \"pressure\": 10}", "{\"group\": \"edge\", \"pressure\": 10}"}},
                 "\"edge\", \"pressure\"", "pressure_groups[0].group", {"a surface group (dimension 2)"});
  bad_mesh_scene(
      {{"{\"group\": \"edge\", \"components\": \"z\"}", "{\"group\": \"edges\", \"components\": \"z\"}"}},
      "\"edges\"", "fixed[0].group", {"unknown group \"edges\"", "did you mean 'edge'?"});
  // Without lines and payload, tag 10 is in no element: it is left out, and a probe on it is an error.
  bad_mesh_scene({{"\"lines\": \"line\"", ""},
                  {"\"point_masses\": [{\"node\": 10, \"mass\": 2}],", "\"probes\": {\"p\": 10},"}},
                 "10}", "probes.p", {"node tag 10", "in no membrane, cable or point mass"});
}

TEST(SceneFile, DuplicateMeshElementsAreErrors) {
  // A Gmsh element on the nodes of an earlier one (turned over, or a line given b -> a) would
  // count its stiffness, mass and pressure twice: refused, naming both elements.
  const std::string square = json::read_text_file(data_path("square.msh"));
  const std::string tri =
      write("dup_tri.msh",
            edited(square, {{"8 14 1 30", "8 15 1 30"},
                            {"2 1 2 2\n11 1 5 7\n12 1 7 4\n", "2 1 2 3\n11 1 5 7\n12 1 7 4\n14 7 5 1\n"}}));
  expect_scene_error(mesh_scene(tri), "\"canopy\": \"fabric\"", "mesh.membranes.canopy",
                     {"expected distinct elements", "Gmsh element 11", "in Gmsh element 14"});
  const std::string line = write("dup_line.msh", edited(square, {{"8 14 1 30", "8 15 1 30"},
                                                                 {"1 5 1 4\n", "1 5 1 5\n"},
                                                                 {"24 4 10\n", "24 4 10\n25 10 1\n"}}));
  expect_scene_error(mesh_scene(line), "\"lines\": \"line\"", "mesh.cables.lines",
                     {"expected distinct elements", "Gmsh element 21", "in Gmsh element 25"});
}

TEST(SceneFile, ModelErrorsOnMeshScenesNameTheGmshTag) {
  // Massless fabric: the edge mid-nodes (tags 5, 7) are only in membranes, so they carry no mass.
  const std::string text =
      edited(mesh_scene(data_path("square.msh")), {{"\"density\": 300", "\"density\": 0"}});
  const std::string file = write("bad.json", text);
  try {
    load_scene_file(file);
    ADD_FAILURE() << "accepted massless nodes";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(file + ": node 4", 0), 0u) << msg;
    EXPECT_NE(msg.find("no mass"), std::string::npos) << msg;
    EXPECT_NE(msg.find("model node 4 is Gmsh node tag 5"), std::string::npos) << msg;
  }
}

// ---- input that used to be accepted silently --------------------------------------------------

TEST(SceneFile, NodeSetsListEachNodeOnce) {
  // A node listed twice in a set doubled a nodal load applied through the set.
  bad_inline({{"\"corners\": [0, 1]", "\"corners\": [0, 1, 0]"}}, "0]},\n  \"fixed\"", "node_sets.corners[2]",
             {"expected distinct nodes", "node 0 twice", "node_sets.corners[0]"});
}

TEST(SceneFile, DuplicateInlineElementsAreErrors) {
  // The same quadrilateral again, starting at another corner and turned the other way.
  bad_inline({{"{\"nodes\": [0, 1, 2, 3], \"property\": \"fabric\"}",
               "{\"nodes\": [0, 1, 2, 3], \"property\": \"fabric\"},\n"
               "    {\"nodes\": [2, 1, 0, 3], \"property\": \"fabric\"}"}},
             "[2, 1, 0, 3]", "membranes[1].nodes",
             {"expected distinct elements", "the nodes of membranes[0]"});
  // A cable between the same nodes, given the other way round.
  bad_inline({{"{\"nodes\": [2, 4], \"property\": \"line\", \"cut_length\": \"distance\"}",
               "{\"nodes\": [4, 0], \"property\": \"line\", \"cut_length\": \"distance\"}"}},
             "[4, 0]", "cables[1].nodes", {"expected distinct elements", "the nodes of cables[0]"});
  // Two triangles sharing three of four nodes are not duplicates.
  const std::string two = edited(kInline, {{"{\"nodes\": [0, 1, 2, 3], \"property\": \"fabric\"}",
                                            "{\"nodes\": [0, 1, 2], \"property\": \"fabric\"},\n"
                                            "    {\"nodes\": [0, 2, 3], \"property\": \"fabric\"}"}});
  EXPECT_EQ(parse_scene_file(two, write("two.json", two)).scene.membranes.size(), 2u);
}

TEST(SceneFile, NulInANameIsAnError) {
  // The run file keeps names as C strings: "t\u0000ip" would become "t".
  bad_inline({{"{\"tip\": 4}", "{\"t\\u0000ip\": 4}"}}, "\"t\\u0000ip\"", "probes.t\\x00ip",
             {"NUL", "\\u0000"});
  bad_inline({{"\"units\": \"SI\",", "\"units\": \"SI\", \"description\": \"a\\u0000b\","}}, "\"a\\u0000b\"",
             "description", {"NUL"});
  bad_inline({{"\"fabric\": {\"E\"", "\"fab\\u0000ric\": {\"E\""}}, "\"fab\\u0000ric\"",
             "membrane_properties.fab\\x00ric", {"NUL"});
}

/// The four long-string cases of MessagesCutLongStrings with strings of n bytes: each must be
/// refused with a short message that keeps its place and meaning. Returns the seconds the slowest
/// case took (best of two).
double seconds_to_refuse_long_strings(std::size_t n) {
  const std::string big(n, 'k');
  double slowest = 0;
  auto check = [&](const std::string& text, const std::string& anchor, const std::string& key_path,
                   const std::string& word) {
    const std::string file = write("big.json", text);
    double best = 1e300;
    for (int k = 0; k < 2; ++k) {
      const auto start = std::chrono::steady_clock::now();
      try {
        load_scene_file(file);
        ADD_FAILURE() << "accepted " << word;
      } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_LT(msg.size(), 600u) << msg.substr(0, 600);
        const std::string where = file + ":" + place_of(text, anchor) + ": " + key_path;
        EXPECT_EQ(msg.rfind(where, 0), 0u) << msg.substr(0, 600) << "\nwanted prefix: " << where;
        EXPECT_NE(msg.find(word), std::string::npos) << msg.substr(0, 600);
      }
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    slowest = std::max(slowest, best);
  };
  check(edited(kInline, {{"\"units\": \"SI\"", "\"" + big + "\": 1"}}), "\"kkk", "kkkk", "unknown key");
  check(edited(kInline, {{"\"property\": \"fabric\"", "\"property\": \"" + big + "\""}}), "\"kkk",
        "membranes[0].property", "unknown membrane property");
  check(edited(kInline, {{"\"mass\": 2", std::string("\"mass\": 1").append(n, '0')}}), "10000000000", "",
        "the range of a double");
  check(edited(kInline, {{"{\"tip\": 4}", "{\"tip\": 4, \"" + big + "\": 4,\n \"" + big + "\": 3}"}}),
        "\"" + big + "\": 3", "", "is repeated");
  return slowest;
}

TEST(SceneFile, MessagesCutLongStrings) {
  // 1 MB and 10 MB strings where names and numbers belong (a 10 MB key once took seconds: the
  // "did you mean" distance to every candidate). A complexity check, not a speed limit: ten times
  // the bytes must cost about ten times as much (a quadratic reader: a hundred times), measured
  // as a ratio so that the machine's speed and load cancel.
  const double small = seconds_to_refuse_long_strings(1'000'000);
  const double large = seconds_to_refuse_long_strings(10'000'000);
  EXPECT_LT(large, 40 * std::max(small, 1e-3)) << "1 MB: " << small << " s, 10 MB: " << large << " s";
}

}  // namespace
}  // namespace para

namespace para {
namespace {

TEST(SceneFile, MembraneLaw) {
  const std::string thickness = ", \"thickness\": 3e-5";
  const std::string tf = edited(
      kInline, {{thickness, thickness + ", \"law\": \"tension_field\", \"residual_stiffness\": 0.001"}});
  const SceneFile f = parse_scene_file(tf, write("law.json", tf).c_str());
  const auto* m = dynamic_cast<const TensionFieldMembrane*>(f.scene.membrane_properties.at(0).material.get());
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->residual_stiffness(), 0.001);
  EXPECT_EQ(m->taut_law().thickness(), 3e-5);
  bad_inline({{thickness, thickness + ", \"law\": \"tension\""}}, "\"tension\"",
             "membrane_properties.fabric.law", {"unknown membrane law \"tension\""});
  bad_inline({{thickness, thickness + ", \"residual_stiffness\": 0.25"}}, "0.25",
             "membrane_properties.fabric.residual_stiffness", {"tension_field"});
  bad_inline({{thickness, thickness + ", \"law\": \"tension_field\", \"residual_stiffness\": 1"}},
             "1, \"density\"", "membrane_properties.fabric.residual_stiffness", {"[0, 1)"});
}

}  // namespace
}  // namespace para
