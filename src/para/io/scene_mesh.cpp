#include "para/io/scene_mesh.hpp"

#include <filesystem>

#include "para/excerpt.hpp"
#include "para/io/json_reader.hpp"  // suggestion
#include "para/status.hpp"

namespace para {

SceneMesh::SceneMesh(GmshMesh mesh, std::string path) : mesh_(std::move(mesh)), path_(std::move(path)) {
  membrane_of_element_.assign(mesh_.elements().size(), -1);
}

SceneMesh SceneMesh::read(const std::string& file, const std::string& scene_path) {
  const std::filesystem::path base = std::filesystem::path(scene_path).parent_path();
  std::string resolved = (base / file).lexically_normal().string();
  GmshMesh mesh = GmshMesh::read(resolved);
  if (mesh.nodes().empty()) throw InputError(resolved + ": expected at least one node, found none");
  return SceneMesh(std::move(mesh), std::move(resolved));
}

const GmshGroup& SceneMesh::group(const std::string& name, int dim, const std::string& kind) const {
  const GmshGroup* g = mesh_.find_group(name, dim);
  if (!g) {
    if (const GmshGroup* other = mesh_.find_group(name))
      throw InputError("expected a " + kind + " group (dimension " + std::to_string(dim) + "), got group \"" +
                       excerpt(name) + "\" of dimension " + std::to_string(other->dim));
    std::vector<std::string> names;
    for (const auto& gg : mesh_.groups())
      if (gg.dim == dim) names.push_back(gg.name);
    throw InputError("unknown " + kind + " group \"" + excerpt(name) + "\" in " + mesh_.source() +
                     json::suggestion(name, names) + " (groups of dimension " + std::to_string(dim) + ": " +
                     join_names(names) + ")");
  }
  mesh_.check_usable(*g);
  if (g->elements.empty())
    throw InputError("expected a group with elements, got group \"" + excerpt(name) +
                     "\" with none in the mesh");
  return *g;
}

std::vector<SceneMesh::Element> SceneMesh::elements_of(const GmshGroup& g) const {
  std::vector<Element> out;
  for (const int e : g.elements) {
    const GmshElement& el = mesh_.elements()[static_cast<std::size_t>(e)];
    out.push_back({e, el.tag, el.line, el.nodes});
  }
  return out;
}

std::string SceneMesh::origin(const Element& e, const GmshGroup& g) {
  return "Gmsh element " + std::to_string(e.tag) + " of group '" + excerpt(g.name) + "'";
}

std::vector<SceneMesh::Element> SceneMesh::claim_membranes(const GmshGroup& g, int first) {
  std::vector<Element> out = elements_of(g);
  for (const Element& el : out)
    if (const auto it = membrane_group_.find(el.index); it != membrane_group_.end())
      throw InputError("expected each mesh element in one membrane group, got element " +
                       std::to_string(el.tag) + " again (Gmsh element " + std::to_string(el.tag) +
                       " of group '" + excerpt(it->second) + "')");
  for (std::size_t k = 0; k < out.size(); ++k) {
    membrane_group_.emplace(out[k].index, g.name);
    membrane_of_element_[static_cast<std::size_t>(out[k].index)] = first + static_cast<int>(k);
  }
  return out;
}

std::vector<SceneMesh::Element> SceneMesh::claim_cables(const GmshGroup& g) {
  std::vector<Element> out = elements_of(g);
  for (const Element& el : out)
    if (const auto it = cable_group_.find(el.index); it != cable_group_.end())
      throw InputError("expected each mesh element in one cable group, got element " +
                       std::to_string(el.tag) + " again (also in group '" + excerpt(it->second) + "')");
  for (const Element& el : out) cable_group_.emplace(el.index, g.name);
  return out;
}

}  // namespace para
