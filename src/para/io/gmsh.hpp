#pragma once
/// Reader of Gmsh MSH files, format 4.1 ASCII (gmsh.info/doc/texinfo, "MSH file format"):
/// sections $MeshFormat, $PhysicalNames, $Entities, $Nodes and $Elements; any other section
/// ($Periodic, $NodeData, ...) is skipped, as the format prescribes.
///
/// Elements kept: type 1 (2-node line), 2 (3-node triangle), 3 (4-node quadrangle) and
/// 15 (1-node point). Blocks of any other type are skipped; they are remembered per physical
/// group, so that using a group that holds them is an error (GmshMesh::check_usable) while an
/// unused group costs nothing.
///
/// Physical groups: an element belongs to physical group (d, p) when its entity of dimension d
/// lists the physical tag p in $Entities; $PhysicalNames gives the groups their names. Only
/// named groups are exposed. A group's nodes are the nodes of its elements. Two groups of one
/// dimension may not share a name (a scene names a group by name and dimension), and a name may
/// not hold a NUL character (a run file stores names as C strings).
///
/// Node tags may be any positive integers, in any order, with gaps: nodes are numbered 0, 1, ...
/// in the order they appear in $Nodes, and node_index() maps a tag back. Element node lists use
/// these 0-based indices.
///
/// Every error is an InputError "FILE:LINE: ..." naming what was expected: a truncated file, a
/// version other than 4.1 or a binary file (only 4.1 ASCII is read), a node tag that an element
/// uses but $Nodes does not define, counts that disagree with a section header.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "para/types.hpp"

namespace para {

/// One element of a supported type.
struct GmshElement {
  int type = 0;            ///< Gmsh element type: 1, 2, 3 or 15
  std::int64_t tag = 0;    ///< Gmsh element tag
  std::vector<int> nodes;  ///< 0-based node indices, in Gmsh order
  int entity_dim = 0;      ///< dimension of the entity it is classified on
  int entity_tag = 0;      ///< tag of that entity
  int line = 0;            ///< line of the file where it is defined
};

/// A block of elements of a type this reader does not keep.
struct GmshSkippedBlock {
  int type = 0;   ///< Gmsh element type
  int count = 0;  ///< elements in the block
  int line = 0;   ///< line of the block header
};

/// A named physical group.
struct GmshGroup {
  std::string name;
  int dim = 0;                            ///< 0 points, 1 curves, 2 surfaces, 3 volumes
  int tag = 0;                            ///< physical tag
  std::vector<int> elements;              ///< indices into GmshMesh::elements(), in file order
  std::vector<int> nodes;                 ///< 0-based node indices of those elements, ascending
  std::vector<GmshSkippedBlock> skipped;  ///< blocks of unsupported types in the group's entities
};

class GmshMesh {
 public:
  /// Reads the file at `path`.
  static GmshMesh read(const std::string& path);
  /// Parses MSH text; `source` names it in error messages.
  static GmshMesh parse(std::string_view text, const std::string& source);

  /// The file (or source name) it was read from.
  const std::string& source() const { return source_; }
  /// Number of nodes.
  int n_nodes() const { return static_cast<int>(coords_.size()); }
  /// Coordinates of node i (0-based).
  const Vec3& node(int i) const { return coords_[static_cast<std::size_t>(i)]; }
  /// All coordinates, in $Nodes order.
  const std::vector<Vec3>& nodes() const { return coords_; }
  /// Gmsh tag of node i.
  std::int64_t node_tag(int i) const { return tags_[static_cast<std::size_t>(i)]; }
  /// 0-based index of the node with Gmsh tag `tag`, or -1 if there is none.
  int node_index(std::int64_t tag) const;
  /// Elements of the supported types, in file order.
  const std::vector<GmshElement>& elements() const { return elements_; }
  /// Named physical groups, in $PhysicalNames order.
  const std::vector<GmshGroup>& groups() const { return groups_; }
  /// The group named `name` of dimension `dim` (any dimension if dim < 0: the lowest one), or
  /// nullptr.
  const GmshGroup* find_group(std::string_view name, int dim = -1) const;
  /// Every group named `name` (at most one per dimension), in $PhysicalNames order.
  std::vector<const GmshGroup*> groups_named(std::string_view name) const;
  /// Throws InputError "FILE:LINE: ..." if the group holds elements of an unsupported type.
  void check_usable(const GmshGroup& g) const;
  /// "name (dimension d)" of every group, comma separated, for messages.
  std::string group_list() const;

 private:
  std::string source_;
  std::vector<Vec3> coords_;
  std::vector<std::int64_t> tags_;
  std::unordered_map<std::int64_t, int> index_of_tag_;
  std::vector<GmshElement> elements_;
  std::vector<GmshGroup> groups_;
  std::map<std::string, std::vector<int>, std::less<>> groups_by_name_;  ///< name → indices into groups_
  friend class GmshParser;
};

/// Name of a Gmsh element type for messages ("3-node triangle", "6-node second-order
/// triangle", ...; "type N" when not known).
std::string gmsh_element_name(int type);

}  // namespace para
