// The Gmsh MSH 4.1 reader on a small hand-written mesh (tests/data/square.msh) and on broken
// variants of it: counts, coordinates, tag → index mapping, physical groups, and errors that
// name the file and line.
//
// square.msh: a 2 m × 1 m rectangle in z = 0; the left unit square is two triangles (tags 11,
// 12), the right one a quadrangle (tag 13). Node tags 1 2 3 4 5 7 (no 6) on the rectangle and
// 10 for a payload point at (1, 0.5, -2). Groups: "canopy" (both surfaces), "right" (the
// quadrangle's surface), "edge" (the six boundary lines), "lines" (four lines corner → payload),
// "payload" (the point).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "para/io/gmsh.hpp"
#include "para/io/json.hpp"

namespace para {
namespace {

std::string data_path(const std::string& name) {
  return (std::filesystem::path(__FILE__).parent_path() / "data" / name).string();
}

std::string square_text() {
  return json::read_text_file(data_path("square.msh"));
}

/// 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << "test text lacks: " << needle;
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

/// `text` with the first `from` replaced by `to` (which must be present).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test text lacks: " << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

void expect_mesh_error(const std::string& text, int line, const std::vector<std::string>& words) {
  try {
    GmshMesh::parse(text, "broken.msh");
    ADD_FAILURE() << "accepted a broken mesh; expected an error mentioning '" << words.front() << "'";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    const std::string prefix = "broken.msh:" + std::to_string(line) + ": ";
    EXPECT_EQ(msg.rfind(prefix, 0), 0u) << "message: " << msg << "\nwanted prefix: " << prefix;
    for (const auto& w : words)
      EXPECT_NE(msg.find(w), std::string::npos) << "message: " << msg << "\nmissing: " << w;
  }
}

std::set<std::int64_t> tags_of(const GmshMesh& m, const std::vector<int>& nodes) {
  std::set<std::int64_t> t;
  for (int i : nodes) t.insert(m.node_tag(i));
  return t;
}

TEST(Gmsh, ReadsNodesWithNonContiguousTags) {
  const GmshMesh m = GmshMesh::read(data_path("square.msh"));
  EXPECT_EQ(m.source(), data_path("square.msh"));
  ASSERT_EQ(m.n_nodes(), 7);
  const std::vector<std::int64_t> tags{1, 2, 3, 4, 5, 7, 10};
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(m.node_tag(i), tags[static_cast<std::size_t>(i)]);
    EXPECT_EQ(m.node_index(tags[static_cast<std::size_t>(i)]), i);
  }
  EXPECT_EQ(m.node_index(6), -1);
  EXPECT_EQ(m.node_index(0), -1);
  EXPECT_EQ(m.node_index(11), -1);
  EXPECT_EQ(m.node(m.node_index(7)), Vec3(1, 1, 0));
  EXPECT_EQ(m.node(m.node_index(3)), Vec3(2, 1, 0));
  EXPECT_EQ(m.node(m.node_index(10)), Vec3(1, 0.5, -2));
}

TEST(Gmsh, ReadsElementsOfTheSupportedTypes) {
  const GmshMesh m = GmshMesh::read(data_path("square.msh"));
  ASSERT_EQ(m.elements().size(), 14u);  // 1 point + 6 edge lines + 4 lines + 2 triangles + 1 quadrangle
  int count[16] = {};
  for (const auto& e : m.elements()) ++count[e.type];
  EXPECT_EQ(count[15], 1);
  EXPECT_EQ(count[1], 10);
  EXPECT_EQ(count[2], 2);
  EXPECT_EQ(count[3], 1);
  const auto find = [&](std::int64_t tag) -> const GmshElement& {
    for (const auto& e : m.elements())
      if (e.tag == tag) return e;
    ADD_FAILURE() << "no element " << tag;
    return m.elements().front();
  };
  const GmshElement& tri = find(12);
  EXPECT_EQ(tri.type, 2);
  EXPECT_EQ(tri.nodes, (std::vector<int>{m.node_index(1), m.node_index(7), m.node_index(4)}));
  const GmshElement& quad = find(13);
  EXPECT_EQ(quad.type, 3);
  EXPECT_EQ(quad.nodes,
            (std::vector<int>{m.node_index(5), m.node_index(2), m.node_index(3), m.node_index(7)}));
  EXPECT_EQ(quad.entity_dim, 2);
  EXPECT_EQ(quad.entity_tag, 2);
  EXPECT_EQ(quad.line, line_of(square_text(), "13 5 2 3 7"));
}

TEST(Gmsh, PhysicalGroupsFromEntities) {
  const GmshMesh m = GmshMesh::read(data_path("square.msh"));
  ASSERT_EQ(m.groups().size(), 5u);
  const GmshGroup* canopy = m.find_group("canopy", 2);
  ASSERT_NE(canopy, nullptr);
  EXPECT_EQ(canopy->elements.size(), 3u);
  EXPECT_EQ(tags_of(m, canopy->nodes), (std::set<std::int64_t>{1, 2, 3, 4, 5, 7}));
  const GmshGroup* right = m.find_group("right");
  ASSERT_NE(right, nullptr);
  ASSERT_EQ(right->elements.size(), 1u);
  EXPECT_EQ(m.elements()[static_cast<std::size_t>(right->elements[0])].tag, 13);
  const GmshGroup* edge = m.find_group("edge");
  ASSERT_NE(edge, nullptr);
  EXPECT_EQ(edge->dim, 1);
  EXPECT_EQ(edge->tag, 2);
  EXPECT_EQ(edge->elements.size(), 6u);
  EXPECT_EQ(tags_of(m, edge->nodes), (std::set<std::int64_t>{1, 2, 3, 4, 5, 7}));
  const GmshGroup* lines = m.find_group("lines", 1);
  ASSERT_NE(lines, nullptr);
  EXPECT_EQ(lines->elements.size(), 4u);
  EXPECT_EQ(tags_of(m, lines->nodes), (std::set<std::int64_t>{1, 2, 3, 4, 10}));
  const GmshGroup* payload = m.find_group("payload");
  ASSERT_NE(payload, nullptr);
  EXPECT_EQ(payload->dim, 0);
  EXPECT_EQ(tags_of(m, payload->nodes), (std::set<std::int64_t>{10}));
  EXPECT_EQ(m.find_group("edge", 2), nullptr);
  EXPECT_EQ(m.find_group("nope"), nullptr);
  EXPECT_NO_THROW(m.check_usable(*canopy));
}

TEST(Gmsh, SkipsUnknownSectionsAndParametricCoordinates) {
  std::string text = replaced(square_text(), "$Nodes\n",
                              "$Comments\nmade by hand $Nodes is not a header here\n$EndComments\n$Nodes\n");
  // The payload block becomes a parametric node on curve 5 (one extra coordinate u).
  text = replaced(text, "0 5 0 1\n10\n1 0.5 -2\n", "1 5 1 1\n10\n1 0.5 -2 0.25\n");
  const GmshMesh m = GmshMesh::parse(text, "t.msh");
  EXPECT_EQ(m.n_nodes(), 7);
  EXPECT_EQ(m.node(m.node_index(10)), Vec3(1, 0.5, -2));
  EXPECT_EQ(m.elements().size(), 14u);
}

TEST(Gmsh, UnsupportedTypeIsAnErrorOnlyInAGroupThatIsUsed) {
  const std::string base = square_text();
  // The quadrangle becomes an 8-node second-order quadrangle (type 16).
  const std::string text = replaced(base, "2 2 3 1\n13 5 2 3 7\n", "2 2 16 1\n13 5 2 3 7 1 2 3 4\n");
  const GmshMesh m = GmshMesh::parse(text, "q8.msh");
  EXPECT_EQ(m.elements().size(), 13u);
  EXPECT_NO_THROW(m.check_usable(*m.find_group("edge")));
  const int line = line_of(text, "2 2 16 1");
  for (const char* name : {"right", "canopy"}) {
    try {
      m.check_usable(*m.find_group(name));
      ADD_FAILURE() << "group " << name << " with a type-16 block accepted";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("q8.msh:" + std::to_string(line) + ":", 0), 0u) << msg;
      for (const char* w : {name, "type 16", "8-node second-order quadrangle", "3 = 4-node quadrangle"})
        EXPECT_NE(msg.find(w), std::string::npos) << msg << "\nmissing: " << w;
    }
  }
  // A type the reader does not even know is skipped line by line.
  const std::string odd = replaced(base, "0 5 15 1\n30 10\n", "0 5 99 1\n30 10 11 12\n");
  const GmshMesh m2 = GmshMesh::parse(odd, "odd.msh");
  EXPECT_EQ(m2.elements().size(), 13u);
  EXPECT_THROW(m2.check_usable(*m2.find_group("payload")), InputError);
  EXPECT_NO_THROW(m2.check_usable(*m2.find_group("canopy")));
}

TEST(Gmsh, WrongVersionOrBinaryNamesWhatIsSupported) {
  const std::string base = square_text();
  expect_mesh_error(replaced(base, "4.1 0 8", "2.2 0 8"), 2, {"version 2.2", "4.1 ASCII"});
  expect_mesh_error(replaced(base, "4.1 0 8", "4 0 8"), 2, {"version 4", "4.1"});
  expect_mesh_error(replaced(base, "4.1 0 8", "4.1 1 8"), 2, {"binary", "4.1 ASCII"});
  expect_mesh_error("$Mesh\n", 1, {"$MeshFormat"});
  expect_mesh_error("", 1, {"$MeshFormat", "empty"});
}

TEST(Gmsh, TruncatedFile) {
  const std::string base = square_text();
  // Cut after the first coordinate line of the first node block (node tag 1 at the origin).
  const std::string cut = "7\n0 0 0\n";
  const std::string text = base.substr(0, base.find(cut) + cut.size());
  expect_mesh_error(text, line_of(base, cut) + 1,
                    {"end of file", "$Nodes", "x coordinate of node 2", "truncated"});
  const std::string no_end = base.substr(0, base.find("$EndElements"));
  expect_mesh_error(no_end, line_of(base, "13 5 2 3 7"), {"end of file", "$EndElements"});
}

TEST(Gmsh, DanglingAndRepeatedNodeTags) {
  const std::string base = square_text();
  const std::string dangling = replaced(base, "12 1 7 4", "12 1 6 4");
  expect_mesh_error(dangling, line_of(dangling, "12 1 6 4"), {"node tag 6", "element 12", "$Nodes"});
  const std::string repeated = replaced(base, "4\n5\n7\n", "4\n5\n4\n");
  expect_mesh_error(repeated, line_of(base, "4\n5\n7\n") + 2, {"node tag 4 again", "first at line"});
}

TEST(Gmsh, CountsMustMatchTheHeaders) {
  const std::string base = square_text();
  expect_mesh_error(replaced(base, "2 7 1 10", "2 8 1 10"), line_of(base, "10\n1 0.5 -2") + 1,
                    {"expected 8 nodes", "found 7"});
  expect_mesh_error(replaced(base, "8 14 1 30", "8 15 1 30"), line_of(base, "13 5 2 3 7"),
                    {"expected 15 elements", "found 14"});
  // One block fewer than the elements present: the leftover block is not $EndElements.
  expect_mesh_error(replaced(base, "8 14 1 30", "7 13 1 30"), line_of(base, "2 2 3 1"), {"$EndElements"});
  expect_mesh_error(replaced(base, "1 2 1 1\n3 2 3", "1 2 2 1\n3 2 3"), line_of(base, "1 2 1 1"),
                    {"dimension 1", "3-node triangle"});
  expect_mesh_error(replaced(base, "11 1 5 7", "11 1 5 x"), line_of(base, "11 1 5 7"), {"an integer", "'x'"});
}

TEST(Gmsh, TwoGroupsOfOneDimensionMayNotShareAName) {
  // A second surface group "canopy" (tag 6): before, only the last of the two was used.
  const std::string base = square_text();
  const std::string twice = replaced(replaced(base, "$PhysicalNames\n5\n", "$PhysicalNames\n6\n"),
                                     "2 5 \"right\"\n", "2 5 \"right\"\n2 6 \"canopy\"\n");
  expect_mesh_error(twice, line_of(twice, "2 6 \"canopy\""),
                    {"'canopy'", "dimension 2", "tag 6", "tag 1",
                     "line " + std::to_string(line_of(base, "2 1 \"canopy\""))});
  // The same name in two dimensions stays allowed (a scene picks the dimension it needs).
  const std::string two_dims = replaced(replaced(base, "$PhysicalNames\n5\n", "$PhysicalNames\n6\n"),
                                        "2 5 \"right\"\n", "2 5 \"right\"\n1 6 \"canopy\"\n");
  const GmshMesh m = GmshMesh::parse(two_dims, "two_dims.msh");
  ASSERT_NE(m.find_group("canopy", 1), nullptr);
  ASSERT_NE(m.find_group("canopy", 2), nullptr);
  EXPECT_EQ(m.find_group("canopy", 2)->tag, 1);
  EXPECT_EQ(m.find_group("canopy")->dim, 1);
}

TEST(Gmsh, NulInAPhysicalNameIsAnError) {
  // A run file stores names as C strings: "can\0opy" would be cut to "can".
  const std::string base = square_text();
  const std::string nul = replaced(base, "\"canopy\"", std::string("\"can\0opy\"", 9));
  expect_mesh_error(nul, line_of(base, "2 1 \"canopy\""), {"NUL", "physical name"});
}

/// Seconds to parse the square mesh with `n` extra physical names (on no entity); the best of two.
double parse_seconds_with_names(int n) {
  std::string names = "$PhysicalNames\n" + std::to_string(n + 5) + "\n";
  for (int i = 0; i < n; ++i) names += "2 " + std::to_string(100 + i) + " \"g" + std::to_string(i) + "\"\n";
  const std::string text = replaced(square_text(), "$PhysicalNames\n5\n", names);
  double best = 1e300;
  for (int k = 0; k < 2; ++k) {
    const auto start = std::chrono::steady_clock::now();
    const GmshMesh m = GmshMesh::parse(text, "many.msh");
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    EXPECT_EQ(m.groups().size(), static_cast<std::size_t>(n + 5));
    const auto* last = m.find_group("g" + std::to_string(n - 1), 2);
    EXPECT_NE(last, nullptr);
    if (last) {
      EXPECT_EQ(last->tag, 100 + n - 1);
    }
    EXPECT_EQ(m.find_group("canopy", 2)->elements.size(), 3u);
  }
  return best;
}

TEST(Gmsh, ManyPhysicalNamesAreReadInLinearTime) {
  // 200 000 named groups (all but five on no entity): the duplicate check and the grouping must not
  // compare every name with every other (that took 12.6 s). A complexity check, not a speed limit:
  // ten times the names must cost about ten times as much (a quadratic reader: a hundred times),
  // measured as a ratio so that the machine's speed and load cancel.
  const double small = parse_seconds_with_names(20000), large = parse_seconds_with_names(200000);
  EXPECT_LT(large, 40 * std::max(small, 1e-3))
      << "20 000 names: " << small << " s, 200 000: " << large << " s";
}

TEST(Gmsh, MessagesCutLongTokens) {
  // A 10 MB token where a section header belongs: the message names the line, not the megabytes.
  const std::string big(10'000'000, 'x');
  const std::string text = replaced(square_text(), "$PhysicalNames\n", big + "\n$PhysicalNames\n");
  try {
    GmshMesh::parse(text, "big.msh");
    ADD_FAILURE() << "accepted a 10 MB token";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_LT(msg.size(), 600u) << msg.substr(0, 600);
    EXPECT_EQ(msg.rfind("big.msh:4: expected a section header", 0), 0u) << msg.substr(0, 600);
    EXPECT_NE(msg.find("10000000 bytes"), std::string::npos) << msg.substr(0, 600);
  }
}

}  // namespace
}  // namespace para
