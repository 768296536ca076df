#include "para/io/gmsh.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "para/excerpt.hpp"
#include "para/io/json.hpp"  // read_text_file
#include "para/status.hpp"

namespace para {

namespace {

struct TypeInfo {
  int type;
  int nodes;
  int dim;
  const char* name;
};

// Gmsh element types (MSH format documentation, "element types").
constexpr TypeInfo kTypes[] = {
    {1, 2, 1, "2-node line"},
    {2, 3, 2, "3-node triangle"},
    {3, 4, 2, "4-node quadrangle"},
    {4, 4, 3, "4-node tetrahedron"},
    {5, 8, 3, "8-node hexahedron"},
    {6, 6, 3, "6-node prism"},
    {7, 5, 3, "5-node pyramid"},
    {8, 3, 1, "3-node second-order line"},
    {9, 6, 2, "6-node second-order triangle"},
    {10, 9, 2, "9-node second-order quadrangle"},
    {11, 10, 3, "10-node second-order tetrahedron"},
    {12, 27, 3, "27-node second-order hexahedron"},
    {13, 18, 3, "18-node second-order prism"},
    {14, 14, 3, "14-node second-order pyramid"},
    {15, 1, 0, "point"},
    {16, 8, 2, "8-node second-order quadrangle"},
    {17, 20, 3, "20-node second-order hexahedron"},
    {18, 15, 3, "15-node second-order prism"},
    {19, 13, 3, "13-node second-order pyramid"},
    {20, 9, 2, "9-node third-order incomplete triangle"},
    {21, 10, 2, "10-node third-order triangle"},
    {22, 12, 2, "12-node fourth-order incomplete triangle"},
    {23, 15, 2, "15-node fourth-order triangle"},
    {24, 15, 2, "15-node fifth-order incomplete triangle"},
    {25, 21, 2, "21-node fifth-order triangle"},
    {26, 4, 1, "4-node third-order line"},
    {27, 5, 1, "5-node fourth-order line"},
    {28, 6, 1, "6-node fifth-order line"},
    {29, 20, 3, "20-node third-order tetrahedron"},
    {30, 35, 3, "35-node fourth-order tetrahedron"},
    {31, 56, 3, "56-node fifth-order tetrahedron"},
};

const TypeInfo* type_info(int type) {
  for (const auto& t : kTypes)
    if (t.type == type) return &t;
  return nullptr;
}

bool supported(int type) {
  return type == 1 || type == 2 || type == 3 || type == 15;
}

constexpr const char* kSupportedList =
    "1 = 2-node line, 2 = 3-node triangle, 3 = 4-node quadrangle, 15 = point";

struct Token {
  std::string_view text;
  int line = 0;
};

}  // namespace

std::string gmsh_element_name(int type) {
  const TypeInfo* t = type_info(type);
  return t ? t->name : "type " + std::to_string(type);
}

/// Token reader over MSH text with the line of every token; one method per section.
class GmshParser {
 public:
  GmshParser(std::string_view text, const std::string& source, GmshMesh& mesh)
      : s_(text), source_(source), mesh_(mesh) {}

  void run() {
    Token t;
    if (!next(t)) fail(1, "expected $MeshFormat at the start of a Gmsh MSH file, found an empty file");
    if (t.text != "$MeshFormat")
      fail(t.line, "expected $MeshFormat at the start of a Gmsh MSH file, found '" + excerpt(t.text) + "'");
    mesh_format();
    bool have_nodes = false, have_elements = false;
    while (next(t)) {
      if (t.text == "$PhysicalNames") {
        physical_names();
      } else if (t.text == "$Entities") {
        entities();
      } else if (t.text == "$Nodes") {
        if (have_nodes) fail(t.line, "expected one $Nodes section, found a second");
        nodes();
        have_nodes = true;
      } else if (t.text == "$Elements") {
        if (!have_nodes) fail(t.line, "expected $Nodes before $Elements");
        if (have_elements) fail(t.line, "expected one $Elements section, found a second");
        elements();
        have_elements = true;
      } else if (t.text.size() > 1 && t.text[0] == '$' && t.text.substr(0, 4) != "$End") {
        skip_section(t);
      } else {
        fail(t.line, "expected a section header such as $Nodes, found '" + excerpt(t.text) + "'");
      }
    }
    if (!have_nodes) fail(last_line_, "expected a $Nodes section, found the end of the file");
    if (!have_elements) fail(last_line_, "expected an $Elements section, found the end of the file");
    build_groups();
  }

 private:
  std::string_view s_;
  const std::string& source_;
  GmshMesh& mesh_;
  std::size_t pos_ = 0;
  int line_ = 1, last_line_ = 1;
  std::string section_;

  // (dim, physical tag) → name, in file order.
  std::vector<std::pair<std::pair<int, int>, std::string>> names_;
  // For the duplicate checks: (dim, physical tag) → line, (dim, name) → (tag, line).
  std::map<std::pair<int, int>, int> line_of_tag_;
  std::map<std::pair<int, std::string>, std::pair<int, int>, std::less<>> name_of_dim_;
  // (dim, entity tag) → physical tags.
  std::map<std::pair<int, int>, std::vector<int>> entity_physicals_;
  // Skipped element blocks, with their entity.
  struct Skipped {
    int dim, entity;
    GmshSkippedBlock block;
  };
  std::vector<Skipped> skipped_;

  [[noreturn]] void fail(int line, const std::string& msg) const {
    throw InputError(source_ + ":" + std::to_string(line) + ": " + msg);
  }

  bool next(Token& t) {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
        break;
      }
      ++pos_;
    }
    if (pos_ >= s_.size()) return false;
    const std::size_t begin = pos_;
    t.line = line_;
    if (s_[pos_] == '"') {
      ++pos_;
      while (pos_ < s_.size() && s_[pos_] != '"' && s_[pos_] != '\n') ++pos_;
      if (pos_ >= s_.size() || s_[pos_] != '"') fail(line_, "expected a closing '\"' after the quoted name");
      ++pos_;
    } else {
      while (pos_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    }
    t.text = s_.substr(begin, pos_ - begin);
    last_line_ = t.line;
    return true;
  }

  Token expect(const std::string& what) {
    Token t;
    if (!next(t))
      fail(last_line_, "unexpected end of file" +
                           (section_.empty() ? std::string() : " in " + excerpt(section_)) + ": expected " +
                           what + " (the file is truncated)");
    return t;
  }

  /// The next token if it starts on `line`.
  bool next_on_line(int line, Token& t) {
    const std::size_t pos = pos_;
    const int l = line_, last = last_line_;
    if (next(t) && t.line == line) return true;
    pos_ = pos;
    line_ = l;
    last_line_ = last;
    return false;
  }

  std::int64_t integer(const std::string& what) {
    const Token t = expect(what);
    std::int64_t v = 0;
    const char* end = t.text.data() + t.text.size();
    const auto [p, ec] = std::from_chars(t.text.data(), end, v);
    if (ec != std::errc() || p != end)
      fail(t.line, "expected " + what + " (an integer), found '" + excerpt(t.text) + "'");
    return v;
  }

  int small_integer(const std::string& what, std::int64_t lo, std::int64_t hi) {
    const std::int64_t v = integer(what);
    if (v < lo || v > hi)
      fail(last_line_, "expected " + what + " in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                           "], found " + std::to_string(v));
    return static_cast<int>(v);
  }

  double real(const std::string& what) {
    const Token t = expect(what);
    double v = 0;
    const char* end = t.text.data() + t.text.size();
    const auto [p, ec] = std::from_chars(t.text.data(), end, v);
    if (ec != std::errc() || p != end || !std::isfinite(v))
      fail(t.line, "expected " + what + " (a finite number), found '" + excerpt(t.text) + "'");
    return v;
  }

  void end_of(const std::string& name, const std::string& hint) {
    const std::string closing = "$End" + name.substr(1);
    const Token t = expect(closing);
    if (t.text != closing)
      fail(t.line, "expected " + closing + " " + hint + ", found '" + excerpt(t.text) + "'");
    section_.clear();
  }

  void mesh_format() {
    section_ = "$MeshFormat";
    const Token version = expect("the format version");
    const std::int64_t file_type = integer("the file type (0 = ASCII, 1 = binary)");
    if (version.text != "4.1")
      fail(version.line, "expected MSH format version 4.1, found version " + excerpt(version.text) +
                             ": only MSH 4.1 ASCII is read (in Gmsh: Mesh.MshFileVersion = 4.1, "
                             "or 'gmsh -format msh41')");
    if (file_type != 0)
      fail(version.line, file_type == 1
                             ? "expected an ASCII file, found a binary MSH file: only MSH 4.1 ASCII is "
                               "read (in Gmsh: Mesh.Binary = 0, or 'gmsh -format msh41' without -bin)"
                             : "expected file type 0 (ASCII), found " + std::to_string(file_type));
    integer("the data size");
    end_of("$MeshFormat", "after 'version file-type data-size'");
  }

  void skip_section(const Token& header) {
    section_ = std::string(header.text);
    const std::string closing = "$End" + section_.substr(1);
    Token t;
    while (next(t))
      if (t.text == closing) {
        section_.clear();
        return;
      }
    fail(header.line,
         "expected " + excerpt(closing) + " to close the section " + excerpt(section_) + " opened here");
  }

  void physical_names() {
    section_ = "$PhysicalNames";
    const int n = small_integer("the number of physical names", 0, 1 << 30);
    for (int i = 0; i < n; ++i) {
      const int dim = small_integer("the dimension of a physical name", 0, 3);
      const int tag = small_integer("a physical tag", -(1 << 30), 1 << 30);
      const Token name = expect("a quoted physical name");
      if (name.text.size() < 2 || name.text.front() != '"')
        fail(name.line, "expected a quoted physical name, found '" + excerpt(name.text) + "'");
      std::string text(name.text.substr(1, name.text.size() - 2));
      if (text.find('\0') != std::string::npos)
        fail(name.line, "expected a physical name without NUL characters, found '" + excerpt(text) +
                            "' (a run file stores names as C strings)");
      if (const auto [it, fresh] = line_of_tag_.emplace(std::pair{dim, tag}, name.line); !fresh)
        fail(name.line, "expected one name per physical group, found a second name for dimension " +
                            std::to_string(dim) + " tag " + std::to_string(tag) + " (first at line " +
                            std::to_string(it->second) + ")");
      if (const auto [it, fresh] = name_of_dim_.emplace(std::pair{dim, text}, std::pair{tag, name.line});
          !fresh)
        fail(name.line, "expected distinct names for the physical groups of one dimension, found '" +
                            excerpt(text) + "' for dimension " + std::to_string(dim) + " tag " +
                            std::to_string(tag) + " and tag " + std::to_string(it->second.first) + " (line " +
                            std::to_string(it->second.second) +
                            "): a scene names a group by its name and dimension");
      names_.push_back({{dim, tag}, std::move(text)});
    }
    end_of("$PhysicalNames", "after " + std::to_string(n) + " names (the count in the section header)");
  }

  void entities() {
    section_ = "$Entities";
    int count[4];
    count[0] = small_integer("the number of points", 0, 1 << 30);
    count[1] = small_integer("the number of curves", 0, 1 << 30);
    count[2] = small_integer("the number of surfaces", 0, 1 << 30);
    count[3] = small_integer("the number of volumes", 0, 1 << 30);
    static const char* kind[4] = {"point", "curve", "surface", "volume"};
    for (int dim = 0; dim < 4; ++dim)
      for (int i = 0; i < count[dim]; ++i) {
        const std::string k = kind[dim];
        const int tag = small_integer("a " + k + " tag", -(1 << 30), 1 << 30);
        for (int c = 0; c < (dim == 0 ? 3 : 6); ++c)
          real(dim == 0 ? "a point coordinate" : "a bounding-box coordinate");
        const int n_phys =
            small_integer("the number of physical tags of " + k + " " + std::to_string(tag), 0, 1 << 20);
        auto& phys = entity_physicals_[{dim, tag}];
        for (int p = 0; p < n_phys; ++p) phys.push_back(small_integer("a physical tag", -(1 << 30), 1 << 30));
        if (dim > 0) {
          const int n_bound = small_integer(
              "the number of bounding entities of " + k + " " + std::to_string(tag), 0, 1 << 30);
          for (int b = 0; b < n_bound; ++b) integer("a bounding entity tag");
        }
      }
    end_of("$Entities", "after the entities counted in the section header");
  }

  void nodes() {
    section_ = "$Nodes";
    const int n_blocks = small_integer("the number of node blocks", 0, 1 << 30);
    const std::int64_t n_nodes = integer("the number of nodes");
    integer("the smallest node tag");
    integer("the largest node tag");
    std::unordered_map<std::int64_t, int> line_of;
    std::vector<int> lines;
    for (int b = 0; b < n_blocks; ++b) {
      const int dim = small_integer("the entity dimension of a node block", 0, 3);
      small_integer("the entity tag of a node block", -(1 << 30), 1 << 30);
      const int parametric = small_integer("the parametric flag of a node block (0 or 1)", 0, 1);
      const int n = small_integer("the number of nodes in a node block", 0, 1 << 30);
      const std::size_t first = mesh_.tags_.size();
      for (int i = 0; i < n; ++i) {
        const std::int64_t tag = integer("a node tag");
        if (tag < 1) fail(last_line_, "expected a node tag >= 1, found " + std::to_string(tag));
        if (const auto it = mesh_.index_of_tag_.find(tag); it != mesh_.index_of_tag_.end())
          fail(last_line_, "expected each node tag once, found node tag " + std::to_string(tag) +
                               " again (first at line " +
                               std::to_string(lines[static_cast<std::size_t>(it->second)]) + ")");
        mesh_.index_of_tag_.emplace(tag, static_cast<int>(mesh_.tags_.size()));
        mesh_.tags_.push_back(tag);
        lines.push_back(last_line_);
      }
      for (int i = 0; i < n; ++i) {
        const std::string of = " of node " + std::to_string(mesh_.tags_[first + static_cast<std::size_t>(i)]);
        Vec3 x;
        x.x() = real("the x coordinate" + of);
        x.y() = real("the y coordinate" + of);
        x.z() = real("the z coordinate" + of);
        for (int p = 0; p < (parametric ? dim : 0); ++p) real("a parametric coordinate" + of);
        mesh_.coords_.push_back(x);
      }
    }
    if (static_cast<std::int64_t>(mesh_.tags_.size()) != n_nodes)
      fail(last_line_, "expected " + std::to_string(n_nodes) +
                           " nodes (the count in the $Nodes header), found " +
                           std::to_string(mesh_.tags_.size()) + " in the blocks");
    end_of("$Nodes", "after " + std::to_string(n_blocks) + " node blocks (the count in the section header)");
  }

  void elements() {
    section_ = "$Elements";
    const int n_blocks = small_integer("the number of element blocks", 0, 1 << 30);
    const std::int64_t n_elements = integer("the number of elements");
    integer("the smallest element tag");
    integer("the largest element tag");
    std::int64_t total = 0;
    for (int b = 0; b < n_blocks; ++b) {
      const int dim = small_integer("the entity dimension of an element block", 0, 3);
      const int header_line = last_line_;
      const int entity = small_integer("the entity tag of an element block", -(1 << 30), 1 << 30);
      const int type = small_integer("the element type of an element block", 1, 1 << 20);
      const int n = small_integer("the number of elements in an element block", 0, 1 << 30);
      total += n;
      const TypeInfo* info = type_info(type);
      if (!supported(type)) {
        // Skipped: by its node count if known, else one element per line (as Gmsh writes them).
        for (int i = 0; i < n; ++i) {
          const Token first = expect("an element tag");
          if (info) {
            for (int k = 0; k < info->nodes; ++k) integer("a node tag of a " + std::string(info->name));
          } else {
            Token t;
            while (next_on_line(first.line, t)) {
            }
          }
        }
        skipped_.push_back({dim, entity, {type, n, header_line}});
        continue;
      }
      if (info->dim != dim)
        fail(header_line, "expected elements of dimension " + std::to_string(dim) +
                              " (the entity dimension of the block), found type " + std::to_string(type) +
                              " (" + info->name + ", dimension " + std::to_string(info->dim) + ")");
      for (int i = 0; i < n; ++i) {
        GmshElement e;
        e.type = type;
        e.entity_dim = dim;
        e.entity_tag = entity;
        e.tag = integer("an element tag");
        e.line = last_line_;
        for (int k = 0; k < info->nodes; ++k) {
          const std::int64_t tag =
              integer("node " + std::to_string(k + 1) + " of " + std::to_string(info->nodes) +
                      " of element " + std::to_string(e.tag) + " (" + info->name + ")");
          const int idx = mesh_.node_index(tag);
          if (idx < 0)
            fail(last_line_, "expected a node tag defined in $Nodes, found node tag " + std::to_string(tag) +
                                 " in element " + std::to_string(e.tag) + " (" + info->name + ")");
          e.nodes.push_back(idx);
        }
        mesh_.elements_.push_back(std::move(e));
      }
    }
    if (total != n_elements)
      fail(last_line_, "expected " + std::to_string(n_elements) +
                           " elements (the count in the $Elements header), found " + std::to_string(total) +
                           " in the blocks");
    end_of("$Elements",
           "after " + std::to_string(n_blocks) + " element blocks (the count in the section header)");
  }

  /// Groups in one pass over the elements: each element joins the named groups its entity lists
  /// (linear in elements × physical tags per entity, not groups × elements).
  void build_groups() {
    std::map<std::pair<int, int>, int> group_of;  // (dim, physical tag) → index into groups_
    for (const auto& [key, name] : names_) {
      GmshGroup g;
      g.name = name;
      g.dim = key.first;
      g.tag = key.second;
      group_of.emplace(key, static_cast<int>(mesh_.groups_.size()));
      mesh_.groups_by_name_[name].push_back(static_cast<int>(mesh_.groups_.size()));
      mesh_.groups_.push_back(std::move(g));
    }
    // The named groups an entity belongs to (a physical tag listed twice counts once).
    auto groups_of_entity = [&](int dim, int entity) {
      std::vector<int> out;
      const auto it = entity_physicals_.find({dim, entity});
      if (it == entity_physicals_.end()) return out;
      for (const int ptag : it->second)
        if (const auto g = group_of.find({dim, ptag}); g != group_of.end()) out.push_back(g->second);
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
      return out;
    };
    std::map<std::pair<int, int>, std::vector<int>> cache;  // (dim, entity) → groups
    auto groups_for = [&](int dim, int entity) -> const std::vector<int>& {
      auto it = cache.find({dim, entity});
      if (it == cache.end()) it = cache.emplace(std::pair{dim, entity}, groups_of_entity(dim, entity)).first;
      return it->second;
    };
    std::vector<std::vector<int>> nodes(mesh_.groups_.size());
    for (std::size_t e = 0; e < mesh_.elements_.size(); ++e) {
      const auto& el = mesh_.elements_[e];
      for (const int g : groups_for(el.entity_dim, el.entity_tag)) {
        mesh_.groups_[static_cast<std::size_t>(g)].elements.push_back(static_cast<int>(e));
        nodes[static_cast<std::size_t>(g)].insert(nodes[static_cast<std::size_t>(g)].end(), el.nodes.begin(),
                                                  el.nodes.end());
      }
    }
    for (std::size_t g = 0; g < nodes.size(); ++g) {
      auto& n = nodes[g];
      std::sort(n.begin(), n.end());
      n.erase(std::unique(n.begin(), n.end()), n.end());
      mesh_.groups_[g].nodes = std::move(n);
    }
    for (const auto& s : skipped_)
      for (const int g : groups_for(s.dim, s.entity))
        mesh_.groups_[static_cast<std::size_t>(g)].skipped.push_back(s.block);
  }
};

GmshMesh GmshMesh::parse(std::string_view text, const std::string& source) {
  GmshMesh m;
  m.source_ = source;
  GmshParser(text, source, m).run();
  return m;
}

GmshMesh GmshMesh::read(const std::string& path) {
  return parse(json::read_text_file(path), path);
}

int GmshMesh::node_index(std::int64_t tag) const {
  const auto it = index_of_tag_.find(tag);
  return it == index_of_tag_.end() ? -1 : it->second;
}

const GmshGroup* GmshMesh::find_group(std::string_view name, int dim) const {
  const GmshGroup* best = nullptr;
  for (const GmshGroup* g : groups_named(name))
    if (dim < 0 ? (!best || g->dim < best->dim) : g->dim == dim) best = g;
  return best;
}

std::vector<const GmshGroup*> GmshMesh::groups_named(std::string_view name) const {
  std::vector<const GmshGroup*> out;
  if (const auto it = groups_by_name_.find(name); it != groups_by_name_.end())
    for (const int g : it->second) out.push_back(&groups_[static_cast<std::size_t>(g)]);
  return out;
}

void GmshMesh::check_usable(const GmshGroup& g) const {
  if (g.skipped.empty()) return;
  const auto& b = g.skipped.front();
  throw InputError(source_ + ":" + std::to_string(b.line) + ": physical group '" + excerpt(g.name) +
                   "' holds elements of type " + std::to_string(b.type) + " (" + gmsh_element_name(b.type) +
                   ", " + std::to_string(b.count) + " in the block here), which is not supported: expected " +
                   kSupportedList + " (first-order elements: Mesh.ElementOrder = 1)");
}

std::string GmshMesh::group_list() const {
  std::vector<std::string> names;
  for (const auto& g : groups_)
    names.push_back("'" + excerpt(g.name) + "' (dimension " + std::to_string(g.dim) + ")");
  return names.empty() ? "none" : join_names(names);
}

}  // namespace para
