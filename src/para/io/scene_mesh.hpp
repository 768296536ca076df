#pragma once
/// The Gmsh side of a scene file (docs/scene-format.md, "mesh"): the mesh the scene names, read
/// relative to the scene's folder, and the mapping of its physical groups to Scene elements —
/// surface groups to membranes, curve groups to cables, each mesh element in one membrane group
/// and one cable group at most — with where each element came from ("Gmsh element 17 of group
/// 'canopy'"). scene_file.cpp reads the JSON around it and reports these errors at the key that
/// named the group.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "para/io/gmsh.hpp"

namespace para {

class SceneMesh {
 public:
  /// Reads `file`, relative to the folder of `scene_path`. InputError from the Gmsh reader, or
  /// for a mesh without nodes.
  static SceneMesh read(const std::string& file, const std::string& scene_path);

  const GmshMesh& mesh() const { return mesh_; }
  /// The file as resolved (scene folder / file, normalized).
  const std::string& path() const { return path_; }

  /// The physical group `name` of dimension `dim` (`kind`: "surface", "curve"), usable and with
  /// elements; an InputError otherwise (another dimension, an unknown name with the nearest
  /// known one, not usable, empty).
  const GmshGroup& group(const std::string& name, int dim, const std::string& kind) const;

  /// One element of a group, as a Scene element takes it.
  struct Element {
    int index = 0;           ///< in mesh().elements()
    std::int64_t tag = 0;    ///< Gmsh element tag
    int line = 0;            ///< where it is in the file
    std::vector<int> nodes;  ///< mesh node indices (raw)
  };
  /// The elements of surface group `g` as membranes `first`, `first + 1`, ...; an InputError
  /// names an element that an earlier membrane group already made a membrane.
  std::vector<Element> claim_membranes(const GmshGroup& g, int first);
  /// The elements of curve group `g` as cables; an InputError names an element already in an
  /// earlier cable group.
  std::vector<Element> claim_cables(const GmshGroup& g);
  /// The Scene membrane mesh element `e` became, or -1.
  int membrane_of(int e) const { return membrane_of_element_[static_cast<std::size_t>(e)]; }
  /// "Gmsh element 17 of group 'canopy'".
  static std::string origin(const Element& e, const GmshGroup& g);

 private:
  SceneMesh(GmshMesh mesh, std::string path);
  std::vector<Element> elements_of(const GmshGroup& g) const;
  GmshMesh mesh_;
  std::string path_;
  std::vector<int> membrane_of_element_;                     ///< mesh element → Scene membrane, -1
  std::map<int, std::string> membrane_group_, cable_group_;  ///< mesh element → the group that claimed it
};

}  // namespace para
