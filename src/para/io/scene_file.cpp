#include "para/io/scene_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>

#include "para/excerpt.hpp"
#include "para/fe/scene_error.hpp"
#include "para/fe/structural_model.hpp"
#include "para/io/gmsh.hpp"
#include "para/io/json.hpp"
#include "para/io/json_reader.hpp"
#include "para/io/scene_mesh.hpp"
#include "para/params.hpp"
#include "para/status.hpp"

namespace para {

namespace {

using json::Value;

using json::child;
using json::describe;
using json::Reader;
using json::reject_nul;
using json::suggestion;

std::string join(const std::vector<std::string>& names) {
  return join_names(names);
}

constexpr const char* kTimeFunctionWhat =
    "a number, a schedule name or {\"times\": [...], \"values\": [...]}";

class SceneBuilder {
 public:
  SceneBuilder(const Value& root, const std::string& path) : root_(root), path_(path), r_(path) {}

  SceneFile build() {
    r_.object(root_, "(top level)", "a JSON object at the top level");
    reject_nul(r_, root_, "");
    r_.keys(root_, "",
            {"units",
             "description",
             "nodes",
             "mesh",
             "node_sets",
             "materials",
             "membrane_properties",
             "cable_properties",
             "membranes",
             "cables",
             "cable_groups",
             "point_masses",
             "nodal_loads",
             "gravity",
             "pressure_groups",
             "schedules",
             "air",
             "damping",
             "mass_matrix",
             "fixed",
             "initial",
             "probes",
             "time"});
    out_.path = path_;
    if (const Value* v = root_.find("units"); v && r_.string(*v, "units", "\"SI\"") != "SI")
      r_.expected(*v, "units", "\"SI\" (the only unit system: m, kg, s, N, Pa)");
    if (const Value* v = root_.find("description"))
      out_.description = r_.string(*v, "description", "a string");

    read_nodes();
    read_node_sets();
    read_schedules();
    read_materials();
    read_membrane_properties();
    read_cable_properties();
    if (mesh_) read_mesh_elements();
    read_inline_membranes();
    read_inline_cables();
    read_cable_groups();
    read_point_masses();
    compact();
    read_nodal_loads();
    read_pressure_groups();
    read_gravity_air_damping();
    read_fixed();
    read_initial();
    read_probes();
    read_time();
    validate();
    return std::move(out_);
  }

 private:
  const Value& root_;
  std::string path_;
  Reader r_;
  SceneFile out_;
  Scene& s_ = out_.scene;

  std::optional<SceneMesh> mesh_;  ///< the Gmsh mesh and its groups' mapping (scene_mesh.hpp)
  const Value* mesh_value_ = nullptr;
  std::vector<Vec3> raw_nodes_;                        ///< inline nodes, or all mesh nodes
  std::vector<int> final_of_raw_;                      ///< Scene node index of each raw node, -1 if dropped
  std::map<std::string, std::vector<int>> node_sets_;  ///< raw node ids
  struct Named {
    TimeFunction f;
    int index = -1;  ///< in Scene::schedules once referenced by a cable or nodal load
  };
  std::map<std::string, Named> schedules_;
  struct Material {
    double E = 0, density = 0;
    std::optional<double> nu;
  };
  std::map<std::string, Material> materials_;
  std::vector<std::string> membrane_property_names_, cable_property_names_;
  std::map<std::vector<int>, int> membrane_of_nodes_, cable_of_nodes_;  ///< sorted raw nodes → element
  std::vector<std::string> membrane_origin_, cable_origin_;  ///< where each Scene element came from
  int n_mesh_membranes_ = 0;

  bool from_mesh() const { return mesh_.has_value(); }

  std::string node_what() const {
    return from_mesh()
               ? "a node: a Gmsh node tag of " + mesh_->mesh().source() + " or the name of a one-node group"
               : "a node: an index in [0, " + std::to_string(raw_nodes_.size()) +
                     ") into \"nodes\" or the name of a one-node set";
  }

  std::string node_name(int raw) const {
    return from_mesh() ? "node tag " + std::to_string(mesh_->mesh().node_tag(raw))
                       : "node " + std::to_string(raw);
  }

  // ---- nodes and groups -----------------------------------------------------------------

  void read_nodes() {
    const Value* nodes = root_.find("nodes");
    mesh_value_ = root_.find("mesh");
    if (nodes && mesh_value_)
      r_.fail(*mesh_value_, "mesh",
              "expected either \"nodes\" or \"mesh\", not both (mesh node tags and inline "
              "indices would be ambiguous)");
    if (!nodes && !mesh_value_)
      r_.fail(root_, "(top level)",
              "missing required key 'nodes' (inline [[x, y, z], ...]) or 'mesh' (a Gmsh file)");
    if (nodes) {
      r_.nonempty_array(*nodes, "nodes", "a non-empty array of [x, y, z] (m)");
      for (std::size_t i = 0; i < nodes->size(); ++i)
        raw_nodes_.push_back(r_.vec3(nodes->items()[i], child("nodes", i), "a node position (m)"));
      return;
    }
    const Value& m =
        r_.object(*mesh_value_, "mesh", "an object {\"file\": ..., \"membranes\": ..., \"cables\": ...}");
    r_.keys(m, "mesh", {"file", "membranes", "cables"});
    const Value& file =
        r_.required(m, "mesh", "file", "the Gmsh .msh file, relative to the scene file's folder");
    const std::string& name = r_.string(file, "mesh.file", "a file name (a string)");
    try {
      mesh_ = SceneMesh::read(name, path_);
    } catch (const InputError& e) {
      r_.fail(file, "mesh.file", e.what());
    }
    out_.mesh_file = mesh_->path();
    raw_nodes_ = mesh_->mesh().nodes();
  }

  /// Raw node id of a reference.
  int raw_node(const Value& v, const std::string& path) {
    if (v.is_string()) {
      const auto nodes = raw_group_nodes(v, path);
      if (nodes.size() != 1)
        r_.fail(v, path,
                "expected a group of exactly one node, got group \"" + excerpt(v.as_string()) + "\" with " +
                    std::to_string(nodes.size()) + " nodes");
      return nodes.front();
    }
    const long k = r_.integer(v, path, node_what());
    if (from_mesh()) {
      const int i = k >= 1 ? mesh_->mesh().node_index(k) : -1;
      if (i < 0)
        r_.fail(v, path,
                "expected a node tag of " + mesh_->mesh().source() + ", got " + std::to_string(k) +
                    " (no such node)");
      return i;
    }
    if (k < 0 || k >= static_cast<long>(raw_nodes_.size())) r_.expected(v, path, node_what());
    return static_cast<int>(k);
  }

  /// Scene node index of a reference (after compaction).
  int node(const Value& v, const std::string& path) {
    const int raw = raw_node(v, path);
    const int f = final_of_raw_[static_cast<std::size_t>(raw)];
    if (f < 0)
      r_.fail(v, path,
              "expected a node of the model, got " + node_name(raw) +
                  ", which is in no membrane, cable or point mass (such mesh nodes are left out)");
    return f;
  }

  std::vector<std::string> group_names() const {
    std::vector<std::string> names;
    for (const auto& [n, _] : node_sets_) names.push_back(n);
    if (from_mesh()) {
      std::set<std::string_view> seen;
      for (const auto& g : mesh_->mesh().groups())
        if (seen.insert(g.name).second) names.push_back(g.name);
    }
    return names;
  }

  /// Raw nodes of a named node set or mesh group (all dimensions of that name).
  std::vector<int> raw_group_nodes(const Value& v, const std::string& path) {
    const std::string& name = r_.string(v, path, "a group name");
    if (const auto it = node_sets_.find(name); it != node_sets_.end()) return it->second;
    std::set<int> nodes;
    bool found = false;
    if (from_mesh())
      for (const GmshGroup* g : mesh_->mesh().groups_named(name)) {
        found = true;
        usable(*g, v.location(), path);
        nodes.insert(g->nodes.begin(), g->nodes.end());
      }
    if (!found) r_.unknown_name(v, path, "group", group_names());
    if (nodes.empty())
      r_.fail(
          v, path,
          "expected a group with nodes, got group \"" + excerpt(name) + "\" with no elements in the mesh");
    return {nodes.begin(), nodes.end()};
  }

  void usable(const GmshGroup& g, json::Location at, const std::string& path) const {
    try {
      mesh_->mesh().check_usable(g);
    } catch (const InputError& e) {
      r_.fail(at, path, e.what());
    }
  }

  void read_node_sets() {
    const Value* sets = root_.find("node_sets");
    if (!sets) return;
    r_.object(*sets, "node_sets", "an object {name: [node, ...]}");
    for (std::size_t i = 0; i < sets->size(); ++i) {
      const std::string& name = sets->key(i);
      const std::string path = child("node_sets", name);
      const Value& list = r_.nonempty_array(sets->items()[i], path, "a non-empty array of nodes");
      if (from_mesh() && mesh_->mesh().find_group(name))
        r_.fail(sets->key_location(i), path,
                "expected a name not used by a mesh group, got \"" + excerpt(name) + "\"");
      std::vector<int> raw;
      std::map<int, std::size_t> first;  // raw node → its place in the list
      for (std::size_t k = 0; k < list.size(); ++k) {
        const Value& item = list.items()[k];
        if (item.is_string())
          r_.expected(item, child(path, k), "a node number (sets cannot name other sets)");
        raw.push_back(raw_node(item, child(path, k)));
        // A node listed twice would take a load applied through the set twice.
        if (const auto [it, fresh] = first.emplace(raw.back(), k); !fresh)
          r_.fail(item, child(path, k),
                  "expected distinct nodes, got " + node_name(raw.back()) + " twice (first at " +
                      child(path, it->second) + ")");
      }
      node_sets_[name] = std::move(raw);
    }
  }

  // ---- schedules and properties -----------------------------------------------------------

  TimeFunction points(const Value& obj, const std::string& path) {
    r_.keys(obj, path, {"times", "values"});
    const Value& t = r_.required(obj, path, "times", "strictly increasing times (s)");
    const Value& f = r_.required(obj, path, "values", "one value per time");
    r_.nonempty_array(t, child(path, "times"), "a non-empty array of times (s)");
    r_.array(f, child(path, "values"), "an array of values");
    if (f.size() != t.size())
      r_.fail(
          f, child(path, "values"),
          "expected " + std::to_string(t.size()) + " values (one per time), got " + std::to_string(f.size()));
    std::vector<double> times, values;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string p = child(child(path, "times"), i);
      times.push_back(r_.number(t.items()[i], p, "a time (s)"));
      if (i > 0 && !(times[i] > times[i - 1]))
        r_.fail(t.items()[i], p,
                "expected times that increase strictly, got " + format_time(times[i]) + " after " +
                    format_time(times[i - 1]));
      values.push_back(r_.number(f.items()[i], child(child(path, "values"), i), "a number"));
    }
    return TimeFunction(std::move(times), std::move(values), path);
  }

  void read_schedules() {
    const Value* v = root_.find("schedules");
    if (!v) return;
    r_.object(*v, "schedules", "an object {name: {\"times\": [...], \"values\": [...]}}");
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("schedules", v->key(i));
      r_.object(v->items()[i], path, "{\"times\": [...], \"values\": [...]}");
      schedules_.emplace(v->key(i), Named{points(v->items()[i], path), -1});
    }
  }

  std::vector<std::string> schedule_names() const {
    std::vector<std::string> n;
    for (const auto& [k, _] : schedules_) n.push_back(k);
    return n;
  }

  /// A time function: a constant, a named schedule or inline points.
  TimeFunction time_function(const Value& v, const std::string& path) {
    if (v.is_number()) return TimeFunction(v.as_number());
    if (v.is_string()) {
      const auto it = schedules_.find(v.as_string());
      if (it == schedules_.end()) r_.unknown_name(v, path, "schedule", schedule_names());
      return it->second.f;
    }
    if (v.is_object()) return points(v, path);
    r_.expected(v, path, kTimeFunctionWhat);
  }

  /// Index into Scene::schedules of a named or inline schedule (cables, nodal loads).
  int schedule_index(const Value& v, const std::string& path) {
    if (v.is_string()) {
      const auto it = schedules_.find(v.as_string());
      if (it == schedules_.end()) r_.unknown_name(v, path, "schedule", schedule_names());
      if (it->second.index < 0) {
        it->second.index = static_cast<int>(s_.schedules.size());
        s_.schedules.push_back(it->second.f);
      }
      return it->second.index;
    }
    if (v.is_object()) {
      s_.schedules.push_back(points(v, path));
      return static_cast<int>(s_.schedules.size()) - 1;
    }
    r_.expected(v, path, "a schedule name or {\"times\": [...], \"values\": [...]}");
  }

  double poisson(const Value& v, const std::string& path) const {
    const double nu = r_.number(v, path, "Poisson's ratio nu in (-1, 0.5)");
    if (!(nu > -1 && nu < 0.5)) r_.expected(v, path, "Poisson's ratio nu in (-1, 0.5)");
    return nu;
  }

  void read_materials() {
    const Value* v = root_.find("materials");
    if (!v) return;
    r_.object(*v, "materials", "an object {name: {\"E\": ..., \"nu\": ..., \"density\": ...}}");
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("materials", v->key(i));
      const Value& m =
          r_.object(v->items()[i], path, "an object {\"E\": ..., \"nu\": ..., \"density\": ...}");
      r_.keys(m, path, {"E", "nu", "density"});
      Material mat;
      mat.E = r_.positive(r_.required(m, path, "E", "Young's modulus, Pa"), child(path, "E"),
                          "Young's modulus E (Pa)");
      mat.density = r_.non_negative(r_.required(m, path, "density", "kg/m^3"), child(path, "density"),
                                    "a density (kg/m^3)");
      if (const Value* nu = m.find("nu")) mat.nu = poisson(*nu, child(path, "nu"));
      materials_.emplace(v->key(i), mat);
    }
  }

  const Material& material(const Value& v, const std::string& path) const {
    const std::string& name = r_.string(v, path, "a material name");
    const auto it = materials_.find(name);
    if (it == materials_.end()) {
      std::vector<std::string> names;
      for (const auto& [k, _] : materials_) names.push_back(k);
      r_.unknown_name(v, path, "material", names);
    }
    return it->second;
  }

  void read_membrane_properties() {
    const Value* v = root_.find("membrane_properties");
    if (!v) return;
    r_.object(*v, "membrane_properties", "an object {name: {\"E\", \"nu\", \"thickness\", \"density\"}}");
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("membrane_properties", v->key(i));
      const Value& p =
          r_.object(v->items()[i], path, "an object {\"E\", \"nu\", \"thickness\", \"density\"}");
      r_.keys(p, path,
              {"material", "E", "nu", "thickness", "density", "law", "residual_stiffness", "prestretch"});
      MembraneProperties mp;
      mp.name = v->key(i);
      if (const Value* m = p.find("material")) {
        for (const char* k : {"E", "nu", "density"})
          if (const int j = p.find_index(k); j >= 0)
            r_.fail(p.key_location(static_cast<std::size_t>(j)), child(path, k),
                    "expected either \"material\" or \"" + std::string(k) + "\", not both");
        const Material& mat = material(*m, child(path, "material"));
        if (!mat.nu)
          r_.fail(*m, child(path, "material"),
                  "expected a material with \"nu\" (a membrane needs Poisson's ratio)");
        mp.youngs_modulus = mat.E;
        mp.poisson_ratio = *mat.nu;
        mp.density = mat.density;
      } else {
        const std::string need = "or \"material\"";
        mp.youngs_modulus = r_.positive(r_.required(p, path, "E", "Young's modulus, Pa, " + need),
                                        child(path, "E"), "Young's modulus E (Pa)");
        mp.poisson_ratio = poisson(r_.required(p, path, "nu", "Poisson's ratio, " + need), child(path, "nu"));
        mp.density = r_.non_negative(r_.required(p, path, "density", "kg/m^3, " + need),
                                     child(path, "density"), "a density (kg/m^3)");
      }
      mp.thickness =
          r_.positive(r_.required(p, path, "thickness", "m"), child(path, "thickness"), "a thickness (m)");
      if (const Value* ps = p.find("prestretch"))
        mp.prestretch = r_.positive(*ps, child(path, "prestretch"),
                                    "an isotropic prestretch s > 0 of the mesh over the stress-free fabric");
      read_membrane_law(p, path, mp);
      membrane_property_names_.push_back(mp.name);
      s_.membrane_properties.push_back(std::move(mp));
    }
  }

  /// "law": "svk" (default) | "tension_field", and the tension field's "residual_stiffness" in [0, 1).
  void read_membrane_law(const Value& p, const std::string& path, MembraneProperties& mp) const {
    std::string law = "svk";
    if (const Value* l = p.find("law")) {
      law = r_.string(*l, child(path, "law"), "a membrane law name");
      std::vector<std::string> names;
      for (const auto n : membrane_law_names()) names.emplace_back(n);
      if (std::find(names.begin(), names.end(), law) == names.end())
        r_.unknown_name(*l, child(path, "law"), "membrane law", names);
    }
    double rho = 0;
    if (const Value* r = p.find("residual_stiffness")) {
      if (law != "tension_field")
        r_.fail(*r, child(path, "residual_stiffness"),
                "expected \"law\": \"tension_field\" with a residual stiffness");
      rho = r_.non_negative(*r, child(path, "residual_stiffness"), "a residual stiffness in [0, 1)");
      if (!(rho < 1)) r_.expected(*r, child(path, "residual_stiffness"), "a residual stiffness in [0, 1)");
    }
    if (law != "svk")
      mp.material = make_membrane_law(law, mp.youngs_modulus, mp.poisson_ratio, mp.thickness, rho,
                                      "membrane property '" + mp.name + "'");
  }

  void read_cable_properties() {
    const Value* v = root_.find("cable_properties");
    if (!v) return;
    r_.object(*v, "cable_properties", "an object {name: {...}}");
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("cable_properties", v->key(i));
      const Value& p = r_.object(v->items()[i], path, "an object {\"EA\" or \"E\" and \"area\", ...}");
      r_.keys(p, path,
              {"material", "E", "area", "EA", "density", "linear_density", "diameter", "drag_coefficient",
               "tension_only"});
      CableProperties cp;
      cp.name = v->key(i);
      auto given = [&](const char* k) { return p.find(k) != nullptr; };
      auto conflict = [&](const char* a, const char* b) {
        if (given(a) && given(b))
          r_.fail(p.key_location(static_cast<std::size_t>(p.find_index(b))), child(path, b),
                  "expected either \"" + std::string(a) + "\" or \"" + b + "\", not both");
      };
      const Material* mat = nullptr;
      if (const Value* m = p.find("material")) {
        for (const char* k : {"E", "density", "EA", "linear_density"}) conflict("material", k);
        mat = &material(*m, child(path, "material"));
      }
      conflict("EA", "E");
      conflict("linear_density", "density");
      std::optional<double> area;
      if (const Value* a = p.find("area"))
        area = r_.positive(*a, child(path, "area"), "a cross-section area (m^2)");
      auto need_area = [&](const std::string& why) {
        if (!area) r_.fail(p, path, "missing required key 'area' (m^2; " + why + ")");
        return *area;
      };
      if (const Value* ea = p.find("EA")) {
        cp.axial_stiffness = r_.positive(*ea, child(path, "EA"), "an axial stiffness EA (N)");
      } else {
        const double E =
            mat ? mat->E
                : r_.positive(r_.required(p, path, "E", "Young's modulus, Pa, with \"area\"; or \"EA\""),
                              child(path, "E"), "Young's modulus E (Pa)");
        cp.axial_stiffness = E * need_area("EA = E * area");
      }
      if (const Value* mu = p.find("linear_density")) {
        cp.linear_density = r_.non_negative(*mu, child(path, "linear_density"), "a linear density (kg/m)");
      } else {
        const double rho = mat ? mat->density
                               : r_.non_negative(r_.required(p, path, "density",
                                                             "kg/m^3, with \"area\"; or \"linear_density\""),
                                                 child(path, "density"), "a density (kg/m^3)");
        cp.linear_density = rho * need_area("linear density = density * area");
      }
      if (area && p.find("EA") && p.find("linear_density"))
        r_.fail(*p.find("area"), child(path, "area"),
                "expected \"area\" only with \"E\" or \"density\" (with \"EA\" and \"linear_density\" it is "
                "unused)");
      if (const Value* d = p.find("diameter"))
        cp.diameter = r_.non_negative(*d, child(path, "diameter"), "a diameter (m)");
      if (const Value* c = p.find("drag_coefficient")) {
        cp.drag_coefficient = r_.non_negative(*c, child(path, "drag_coefficient"), "a drag coefficient");
        if (cp.drag_coefficient > 0 && !(cp.diameter > 0))
          r_.fail(*c, child(path, "drag_coefficient"),
                  "expected a \"diameter\" > 0 with a drag coefficient (drag acts on the diameter)");
      }
      if (const Value* t = p.find("tension_only"))
        cp.tension_only =
            r_.boolean(*t, child(path, "tension_only"),
                       "true (a cable: no compression) or false (a bar: tension and compression)");
      cable_property_names_.push_back(cp.name);
      s_.cable_properties.push_back(std::move(cp));
    }
  }

  int property(const Value& v, const std::string& path, const std::vector<std::string>& names,
               const std::string& kind) const {
    const std::string& name = r_.string(v, path, "a " + kind + " name");
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) r_.unknown_name(v, path, kind, names);
    return static_cast<int>(it - names.begin());
  }

  // ---- elements ---------------------------------------------------------------------------

  /// Cut length of a cable between raw nodes a, b.
  double cut_length(const Value& v, const std::string& path, int a, int b, bool allow_number) const {
    const std::string what = allow_number ? "a cut length > 0 (m), \"distance\" or {\"factor\": f}"
                                          : "\"distance\" or {\"factor\": f} (a group has many lengths)";
    const double d =
        (raw_nodes_[static_cast<std::size_t>(b)] - raw_nodes_[static_cast<std::size_t>(a)]).norm();
    double L0 = 0;
    if (v.is_number() && allow_number) {
      L0 = r_.positive(v, path, "a cut length (m)");
    } else if (v.is_string() && v.as_string() == "distance") {
      L0 = d;
    } else if (v.is_object()) {
      r_.keys(v, path, {"factor"});
      const Value& f = r_.required(v, path, "factor", "L0 = factor * node distance");
      L0 = r_.positive(f, child(path, "factor"), "a factor") * d;
    } else {
      r_.expected(v, path, what);
    }
    if (!(L0 > 0))
      r_.fail(v, path,
              "expected a cut length > 0, got 0: " + node_name(a) + " and " + node_name(b) + " coincide");
    return L0;
  }

  int cable_schedule(const Value* v, const std::string& path) {
    if (!v) return -1;
    const int k = schedule_index(*v, path);
    if (!(s_.schedules[static_cast<std::size_t>(k)].min_value() > 0))
      r_.fail(*v, path,
              "expected a cut-length factor that stays > 0, got a minimum of " +
                  format_time(s_.schedules[static_cast<std::size_t>(k)].min_value()));
    return k;
  }

  /// The mesh group `name` of dimension `dim`, usable and not empty; errors reported at `at`.
  const GmshGroup& mesh_group(const std::string& name, json::Location at, const std::string& path, int dim,
                              const std::string& kind) const {
    try {
      return mesh_->group(name, dim, kind);
    } catch (const InputError& e) {
      r_.fail(at, path, e.what());
    }
  }

  void read_mesh_elements() {
    const Value& m = *mesh_value_;
    if (const Value* mem = m.find("membranes")) {
      r_.object(*mem, "mesh.membranes", "an object {group: property}");
      for (std::size_t i = 0; i < mem->size(); ++i) {
        const std::string path = child("mesh.membranes", mem->key(i));
        const Value& spec = mem->items()[i];
        const Value* prop = &spec;
        if (spec.is_object()) {
          r_.keys(spec, path, {"property"});
          prop = &r_.required(spec, path, "property", "a membrane property name");
        } else if (!spec.is_string()) {
          r_.expected(spec, path, "a membrane property name or {\"property\": ...}");
        }
        const int p = property(*prop, spec.is_object() ? child(path, "property") : path,
                               membrane_property_names_, "membrane property");
        const GmshGroup& g = mesh_group(mem->key(i), mem->key_location(i), path, 2, "surface");
        std::vector<SceneMesh::Element> elements;
        try {
          elements = mesh_->claim_membranes(g, static_cast<int>(s_.membranes.size()));
        } catch (const InputError& e) {
          r_.fail(mem->key_location(i), path, e.what());
        }
        for (const SceneMesh::Element& el : elements) {
          distinct_element(membrane_of_nodes_, el.nodes, static_cast<int>(s_.membranes.size()),
                           membrane_origin_, mem->key_location(i), path,
                           " in Gmsh element " + std::to_string(el.tag));
          s_.membranes.push_back({el.nodes, p});
          membrane_origin_.push_back(SceneMesh::origin(el, g));
        }
      }
    }
    n_mesh_membranes_ = static_cast<int>(s_.membranes.size());
    if (const Value* cab = m.find("cables")) {
      r_.object(*cab, "mesh.cables", "an object {group: property}");
      for (std::size_t i = 0; i < cab->size(); ++i) {
        const std::string path = child("mesh.cables", cab->key(i));
        const Value& spec = cab->items()[i];
        const Value* prop = &spec;
        const Value* length = nullptr;
        const Value* schedule = nullptr;
        if (spec.is_object()) {
          r_.keys(spec, path, {"property", "cut_length", "schedule"});
          prop = &r_.required(spec, path, "property", "a cable property name");
          length = spec.find("cut_length");
          schedule = spec.find("schedule");
        } else if (!spec.is_string()) {
          r_.expected(spec, path,
                      "a cable property name or {\"property\": ..., \"cut_length\": ..., \"schedule\": ...}");
        }
        const int p = property(*prop, spec.is_object() ? child(path, "property") : path,
                               cable_property_names_, "cable property");
        const int sched = cable_schedule(schedule, child(path, "schedule"));
        const GmshGroup& g = mesh_group(cab->key(i), cab->key_location(i), path, 1, "curve");
        std::vector<SceneMesh::Element> elements;
        try {
          elements = mesh_->claim_cables(g);
        } catch (const InputError& e) {
          r_.fail(cab->key_location(i), path, e.what());
        }
        for (const SceneMesh::Element& el : elements) {
          CableElement c;
          c.nodes = {el.nodes[0], el.nodes[1]};
          c.property = p;
          c.schedule = sched;
          const double d = (raw_nodes_[static_cast<std::size_t>(c.nodes[1])] -
                            raw_nodes_[static_cast<std::size_t>(c.nodes[0])])
                               .norm();
          c.cut_length =
              length ? cut_length(*length, child(path, "cut_length"), c.nodes[0], c.nodes[1], false) : d;
          if (!(c.cut_length > 0))
            r_.fail(cab->key_location(i), path,
                    "expected elements of non-zero length, got Gmsh element " + std::to_string(el.tag) +
                        " (line " + std::to_string(el.line) + " of " + mesh_->mesh().source() +
                        ") whose nodes coincide");
          distinct_element(cable_of_nodes_, {c.nodes[0], c.nodes[1]}, static_cast<int>(s_.cables.size()),
                           cable_origin_, cab->key_location(i), path,
                           " in Gmsh element " + std::to_string(el.tag));
          add_to_cable_group(g.name, cab->key_location(i), path);
          s_.cables.push_back(c);
          cable_origin_.push_back(SceneMesh::origin(el, g));
        }
      }
    }
  }

  void read_inline_membranes() {
    const Value* v = root_.find("membranes");
    if (!v) return;
    r_.array(*v, "membranes", "an array of {\"nodes\": [...], \"property\": ...}");
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("membranes", i);
      const Value& m = r_.object(v->items()[i], path, "an object {\"nodes\": [...], \"property\": ...}");
      r_.keys(m, path, {"nodes", "property"});
      const Value& nodes = r_.required(m, path, "nodes", "3 or 4 nodes, counter-clockwise about the normal");
      if (!nodes.is_array() || (nodes.size() != 3 && nodes.size() != 4))
        r_.expected(nodes, child(path, "nodes"), "3 (triangle) or 4 (quadrilateral) nodes");
      MembraneElement e;
      for (std::size_t k = 0; k < nodes.size(); ++k) {
        e.nodes.push_back(raw_node(nodes.items()[k], child(child(path, "nodes"), k)));
        for (std::size_t j = 0; j < k; ++j)
          if (e.nodes[j] == e.nodes[k])
            r_.fail(nodes.items()[k], child(child(path, "nodes"), k),
                    "expected distinct nodes, got " + node_name(e.nodes[k]) + " twice");
      }
      e.property = property(r_.required(m, path, "property", "a membrane property name"),
                            child(path, "property"), membrane_property_names_, "membrane property");
      distinct_element(membrane_of_nodes_, e.nodes, static_cast<int>(s_.membranes.size()), membrane_origin_,
                       nodes.location(), child(path, "nodes"));
      s_.membranes.push_back(std::move(e));
      membrane_origin_.push_back(path);
    }
  }

  void read_inline_cables() {
    const Value* v = root_.find("cables");
    if (!v) return;
    r_.array(*v, "cables", "an array of {\"nodes\": [a, b], \"property\": ..., \"cut_length\": ...}");
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("cables", i);
      const Value& c = r_.object(v->items()[i], path,
                                 "an object {\"nodes\": [a, b], \"property\": ..., \"cut_length\": ...}");
      r_.keys(c, path, {"nodes", "property", "cut_length", "schedule", "group"});
      const Value& nodes = r_.required(c, path, "nodes", "the two end nodes [a, b]");
      if (!nodes.is_array() || nodes.size() != 2)
        r_.expected(nodes, child(path, "nodes"), "two nodes [a, b]");
      CableElement e;
      for (std::size_t k = 0; k < 2; ++k)
        e.nodes[k] = raw_node(nodes.items()[k], child(child(path, "nodes"), k));
      if (e.nodes[0] == e.nodes[1])
        r_.fail(nodes.items()[1], child(child(path, "nodes"), 1),
                "expected two distinct nodes, got " + node_name(e.nodes[0]) + " twice");
      distinct_element(cable_of_nodes_, {e.nodes[0], e.nodes[1]}, static_cast<int>(s_.cables.size()),
                       cable_origin_, nodes.location(), child(path, "nodes"));
      e.property = property(r_.required(c, path, "property", "a cable property name"),
                            child(path, "property"), cable_property_names_, "cable property");
      e.cut_length = cut_length(r_.required(c, path, "cut_length", "m, \"distance\" or {\"factor\": f}"),
                                child(path, "cut_length"), e.nodes[0], e.nodes[1], true);
      e.schedule = cable_schedule(c.find("schedule"), child(path, "schedule"));
      if (const Value* g = c.find("group"))
        add_to_cable_group(r_.string(*g, child(path, "group"), "a cable group name"), g->location(),
                           child(path, "group"));
      s_.cables.push_back(e);
      cable_origin_.push_back(path);
    }
  }

  /// An element on the node set of an earlier one (in any order: the same triangle turned over,
  /// the same cable given b → a) would count its stiffness, mass and loads twice. `which` names
  /// the new element when the place does not (a mesh element).
  void distinct_element(std::map<std::vector<int>, int>& seen, std::vector<int> nodes, int index,
                        const std::vector<std::string>& origin, json::Location at, const std::string& path,
                        const std::string& which = "") {
    std::sort(nodes.begin(), nodes.end());
    const auto [it, fresh] = seen.emplace(std::move(nodes), index);
    if (!fresh)
      r_.fail(at, path,
              "expected distinct elements, got the nodes of " + origin[static_cast<std::size_t>(it->second)] +
                  " again" + which);
  }

  /// Puts the next cable element (index s_.cables.size()) into the named group, made on first use.
  void add_to_cable_group(const std::string& name, json::Location at, const std::string& path) {
    if (!valid_group_name(name))
      r_.fail(
          at, path,
          "expected a cable group name of letters, digits, '_', '-' and '.', got \"" + excerpt(name) + "\"");
    auto it = std::find_if(s_.cable_groups.begin(), s_.cable_groups.end(),
                           [&](const CableGroup& g) { return g.name == name; });
    if (it == s_.cable_groups.end()) it = s_.cable_groups.insert(it, CableGroup{name, {}, true});
    it->cables.push_back(static_cast<int>(s_.cables.size()));
  }

  /// "cable_groups": {name: {"line": bool}}, options of the groups that the cables name.
  void read_cable_groups() {
    const Value* v = root_.find("cable_groups");
    if (!v) return;
    r_.object(*v, "cable_groups", "an object {group name: {\"line\": true|false}}");
    std::vector<std::string> names;
    for (const auto& g : s_.cable_groups) names.push_back(g.name);
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("cable_groups", v->key(i));
      const auto it = std::find(names.begin(), names.end(), v->key(i));
      if (it == names.end())
        r_.fail(v->key_location(i), path,
                "unknown cable group \"" + excerpt(v->key(i)) + "\"" + suggestion(v->key(i), names) +
                    " (groups are named by the cables' \"group\" keys and the mesh.cables groups: " +
                    (names.empty() ? std::string("none") : join(names)) + ")");
      const Value& g = r_.object(v->items()[i], path, "an object {\"line\": true|false}");
      r_.keys(g, path, {"line"});
      if (const Value* line = g.find("line"))
        s_.cable_groups[static_cast<std::size_t>(it - names.begin())].is_line =
            r_.boolean(*line, child(path, "line"), "true or false");
    }
  }

  void read_point_masses() {
    const Value* v = root_.find("point_masses");
    if (!v) return;
    r_.array(*v, "point_masses", "an array of {\"node\": ..., \"mass\": ...}");
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("point_masses", i);
      const Value& p =
          r_.object(v->items()[i], path, "an object {\"node\": ..., \"mass\": ..., \"drag_area\": ...}");
      r_.keys(p, path, {"node", "mass", "drag_area"});
      PointMass pm;
      pm.node = raw_node(r_.required(p, path, "node", node_what()), child(path, "node"));
      pm.mass = r_.positive(r_.required(p, path, "mass", "kg"), child(path, "mass"), "a mass (kg)");
      if (const Value* a = p.find("drag_area"))
        pm.drag_area = r_.non_negative(*a, child(path, "drag_area"), "a drag area C_D S (m^2)");
      s_.point_masses.push_back(pm);
    }
  }

  /// Keeps, for a mesh, only the nodes of membranes, cables and point masses; renumbers.
  void compact() {
    const std::size_t n = raw_nodes_.size();
    final_of_raw_.assign(n, -1);
    std::vector<bool> used(n, !from_mesh());
    if (from_mesh()) {
      for (const auto& m : s_.membranes)
        for (int N : m.nodes) used[static_cast<std::size_t>(N)] = true;
      for (const auto& c : s_.cables)
        used[static_cast<std::size_t>(c.nodes[0])] = used[static_cast<std::size_t>(c.nodes[1])] = true;
      for (const auto& p : s_.point_masses) used[static_cast<std::size_t>(p.node)] = true;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!used[i]) continue;
      final_of_raw_[i] = static_cast<int>(s_.nodes.size());
      s_.nodes.push_back(raw_nodes_[i]);
      if (from_mesh()) out_.node_tags.push_back(mesh_->mesh().node_tag(static_cast<int>(i)));
    }
    if (s_.nodes.empty())
      r_.fail(*mesh_value_, "mesh",
              "expected membranes, cables or point masses on the mesh nodes, got none "
              "(map groups in mesh.membranes or mesh.cables)");
    auto f = [&](int raw) { return final_of_raw_[static_cast<std::size_t>(raw)]; };
    for (auto& m : s_.membranes)
      for (int& N : m.nodes) N = f(N);
    for (auto& c : s_.cables) c.nodes = {f(c.nodes[0]), f(c.nodes[1])};
    for (auto& p : s_.point_masses) p.node = f(p.node);
    const auto nn = static_cast<Eigen::Index>(s_.nodes.size());
    out_.initial_displacement = Eigen::Matrix3Xd::Zero(3, nn);
    out_.initial_velocity = Eigen::Matrix3Xd::Zero(3, nn);
  }

  // ---- loads, boundary conditions, initial state ------------------------------------------

  /// Scene nodes selected by exactly one of "node", "nodes", "group", "all".
  std::vector<int> select_nodes(const Value& entry, const std::string& path, bool allow_all) {
    std::vector<const char*> present;
    for (const char* k : {"node", "nodes", "group", "all"})
      if (entry.find(k)) present.push_back(k);
    const std::string choices =
        allow_all ? "'node', 'nodes', 'group' or 'all'" : "'node', 'nodes' or 'group'";
    if (present.size() != 1)
      r_.fail(entry, path,
              "expected exactly one of " + choices + ", got " +
                  (present.empty() ? std::string("none") : std::to_string(present.size())));
    const std::string key = present.front();
    const Value& v = *entry.find(key);
    const std::string p = child(path, key);
    std::vector<int> out;
    if (key == "node") {
      out.push_back(node(v, p));
    } else if (key == "nodes") {
      r_.nonempty_array(v, p, "a non-empty array of nodes");
      std::set<int> seen;
      for (std::size_t k = 0; k < v.size(); ++k) {
        const int N = node(v.items()[k], child(p, k));
        if (!seen.insert(N).second)
          r_.fail(v.items()[k], child(p, k),
                  "expected distinct nodes, got " + describe(v.items()[k]) + " twice");
        out.push_back(N);
      }
    } else if (key == "group") {
      for (int raw : raw_group_nodes(v, p))
        if (final_of_raw_[static_cast<std::size_t>(raw)] >= 0)
          out.push_back(final_of_raw_[static_cast<std::size_t>(raw)]);
      if (out.empty())
        r_.fail(v, p,
                "expected a group with nodes in the model, got \"" + excerpt(v.as_string()) +
                    "\", none of whose nodes is in a membrane, cable or point mass");
    } else {
      if (!allow_all) r_.fail(v, p, "expected " + choices);
      if (!r_.boolean(v, p, "true")) r_.expected(v, p, "true (or leave 'all' out)");
      for (int N = 0; N < static_cast<int>(s_.nodes.size()); ++N) out.push_back(N);
    }
    return out;
  }

  void read_nodal_loads() {
    const Value* v = root_.find("nodal_loads");
    if (!v) return;
    r_.array(*v, "nodal_loads", "an array of {\"node\": ..., \"force\": [fx, fy, fz]}");
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("nodal_loads", i);
      const Value& l = r_.object(v->items()[i], path, "an object {\"node\": ..., \"force\": [fx, fy, fz]}");
      r_.keys(l, path, {"node", "nodes", "group", "force", "schedule"});
      const auto nodes = select_nodes(l, path, false);
      const Vec3 f = r_.vec3(r_.required(l, path, "force", "[fx, fy, fz] in N, per node"),
                             child(path, "force"), "a force (N)");
      const int sched =
          l.find("schedule") ? schedule_index(*l.find("schedule"), child(path, "schedule")) : -1;
      for (int N : nodes) s_.nodal_loads.push_back({N, f, sched});
    }
  }

  void read_pressure_groups() {
    const Value* v = root_.find("pressure_groups");
    if (!v) return;
    r_.array(*v, "pressure_groups", "an array of {\"group\" or \"elements\", \"pressure\", \"factor\"}");
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("pressure_groups", i);
      const Value& g =
          r_.object(v->items()[i], path, "an object {\"group\" or \"elements\", \"pressure\", \"factor\"}");
      r_.keys(g, path, {"name", "group", "elements", "pressure", "factor"});
      PressureGroup pg;
      const Value* group = g.find("group");
      const Value* elements = g.find("elements");
      if ((group != nullptr) == (elements != nullptr))
        r_.fail(g, path,
                "expected exactly one of 'group' (a mesh surface group) or 'elements' (indices into "
                "\"membranes\")");
      if (group) {
        if (!from_mesh())
          r_.fail(*group, child(path, "group"),
                  "expected 'elements' (a scene without a mesh has no groups of elements)");
        const GmshGroup& mg = mesh_group(r_.string(*group, child(path, "group"), "a group name"),
                                         group->location(), child(path, "group"), 2, "surface");
        for (int e : mg.elements) {
          const int m = mesh_->membrane_of(e);
          if (m < 0)
            r_.fail(*group, child(path, "group"),
                    "expected a group of membrane elements, got Gmsh element " +
                        std::to_string(mesh_->mesh().elements()[static_cast<std::size_t>(e)].tag) +
                        ", which no group in mesh.membranes makes a membrane");
          pg.membranes.push_back(m);
        }
        pg.name = mg.name;
      } else {
        const std::string p = child(path, "elements");
        const int n_inline = static_cast<int>(s_.membranes.size()) - n_mesh_membranes_;
        const std::string what = "indices in [0, " + std::to_string(n_inline) + ") into \"membranes\"";
        r_.nonempty_array(*elements, p, "a non-empty array of " + what);
        std::set<int> seen;
        for (std::size_t k = 0; k < elements->size(); ++k) {
          const Value& e = elements->items()[k];
          const long m = r_.integer(e, child(p, k),
                                    "an index in [0, " + std::to_string(n_inline) + ") into \"membranes\"");
          if (m < 0 || m >= n_inline)
            r_.expected(e, child(p, k),
                        "an index in [0, " + std::to_string(n_inline) + ") into \"membranes\"");
          const int idx = n_mesh_membranes_ + static_cast<int>(m);
          if (!seen.insert(idx).second)
            r_.fail(e, child(p, k), "expected distinct elements, got " + std::to_string(m) + " twice");
          pg.membranes.push_back(idx);
        }
        pg.name = "pressure group " + std::to_string(i);
      }
      if (const Value* n = g.find("name")) pg.name = r_.string(*n, child(path, "name"), "a name");
      pg.pressure = r_.number(r_.required(g, path, "pressure", "net pressure in Pa along the element normal"),
                              child(path, "pressure"), "a pressure (Pa)");
      if (const Value* f = g.find("factor")) pg.factor = time_function(*f, child(path, "factor"));
      s_.pressure_groups.push_back(std::move(pg));
    }
  }

  void read_gravity_air_damping() {
    if (const Value* g = root_.find("gravity"))
      s_.gravity = r_.vec3(*g, "gravity", "an acceleration (m/s^2)");
    if (const Value* a = root_.find("air")) {
      r_.object(*a, "air", "an object {\"density\": ..., \"wind\": [...]}");
      r_.keys(*a, "air", {"density", "wind"});
      s_.air.density =
          r_.non_negative(r_.required(*a, "air", "density", "kg/m^3"), "air.density", "a density (kg/m^3)");
      if (const Value* w = a->find("wind")) s_.air.wind = r_.vec3(*w, "air.wind", "a wind velocity (m/s)");
    }
    if (const Value* d = root_.find("damping")) {
      r_.object(*d, "damping", "an object {\"eta\": ..., \"lambda\": ...}");
      r_.keys(*d, "damping", {"eta", "lambda"});
      if (const Value* eta = d->find("eta")) {
        s_.damping.eta = time_function(*eta, "damping.eta");
        if (!(s_.damping.eta.min_value() >= 0))
          r_.fail(*eta, "damping.eta",
                  "expected a mass-proportional damping eta(t) >= 0 (1/s), got a minimum of " +
                      format_time(s_.damping.eta.min_value()));
      }
      if (const Value* l = d->find("lambda"))
        s_.damping.lambda =
            r_.non_negative(*l, "damping.lambda", "a stiffness-proportional damping lambda (s)");
    }
    if (const Value* m = root_.find("mass_matrix")) {
      r_.object(*m, "mass_matrix", "an object {\"membranes\": ..., \"cables\": ...}");
      r_.keys(*m, "mass_matrix", {"membranes", "cables"});
      auto choice = [&](const char* key, bool& lumped) {
        const Value* v = m->find(key);
        if (!v) return;
        const std::string path = child("mass_matrix", key);
        const std::string& c = r_.string(*v, path, "\"consistent\" or \"lumped\"");
        if (c != "consistent" && c != "lumped") r_.expected(*v, path, "\"consistent\" or \"lumped\"");
        lumped = c == "lumped";
      };
      choice("membranes", s_.lumped_mass);
      choice("cables", s_.lumped_cable_mass);
    }
  }

  void read_fixed() {
    const Value* v = root_.find("fixed");
    if (!v) return;
    r_.array(*v, "fixed", "an array of {\"node\", \"nodes\", \"group\" or \"all\"; \"components\"}");
    if (v->size() == 0) return;
    s_.fixed.assign(s_.nodes.size(), {false, false, false});
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string path = child("fixed", i);
      const Value& f = r_.object(v->items()[i], path,
                                 "an object {\"node\", \"nodes\", \"group\" or \"all\"; \"components\"}");
      r_.keys(f, path, {"node", "nodes", "group", "all", "components", "displacement", "schedule"});
      std::array<bool, 3> comp{true, true, true};
      if (const Value* c = f.find("components")) comp = components(*c, child(path, "components"));
      Vec3 d = Vec3::Zero();
      if (const Value* dv = f.find("displacement"))
        d = r_.vec3(*dv, child(path, "displacement"), "a displacement [dx, dy, dz] (m)");
      const Value* sv = f.find("schedule");
      if (sv && !f.find("displacement"))
        r_.fail(*sv, child(path, "schedule"),
                "a schedule needs a \"displacement\" (u = displacement · ψ(t))");
      const int sched = sv ? schedule_index(*sv, child(path, "schedule")) : -1;
      for (int k = 0; k < 3; ++k)
        if (d[k] != 0 && !comp[static_cast<std::size_t>(k)])
          r_.fail(*f.find("displacement"), child(path, "displacement"),
                  std::string("component ") + "xyz"[k] + " is not among this entry's \"components\"");
      for (int N : select_nodes(f, path, true))
        for (int k = 0; k < 3; ++k) {
          if (!comp[static_cast<std::size_t>(k)]) continue;
          for (const auto& p : s_.prescribed)
            if (p.node == N && p.component == k)
              r_.fail(f, path,
                      "node " + std::to_string(N) + " " + "xyz"[k] +
                          " already has a prescribed displacement from an earlier entry (entries may overlap "
                          "only where both prescribe 0)");
          if (d[k] != 0 && s_.fixed[static_cast<std::size_t>(N)][static_cast<std::size_t>(k)])
            r_.fail(f, path,
                    "node " + std::to_string(N) + " " + "xyz"[k] +
                        " is fixed by an earlier entry; a prescribed displacement needs its own entry");
          s_.fixed[static_cast<std::size_t>(N)][static_cast<std::size_t>(k)] = true;
          if (d[k] != 0) s_.prescribed.push_back({N, k, d[k], sched});
        }
    }
  }

  std::array<bool, 3> components(const Value& v, const std::string& path) const {
    const std::string what = "a non-empty subset of \"xyz\" such as \"z\" or \"xy\"";
    const std::string& s = r_.string(v, path, what);
    std::array<bool, 3> c{false, false, false};
    if (s.empty()) r_.expected(v, path, what);
    for (const char ch : s) {
      const auto k = std::string_view("xyz").find(ch);
      if (k == std::string_view::npos || c[k]) r_.expected(v, path, what);
      c[k] = true;
    }
    return c;
  }

  void read_initial() {
    const Value* v = root_.find("initial");
    if (!v) return;
    r_.object(*v, "initial", "an object {\"displacement\": [...], \"velocity\": [...]}");
    r_.keys(*v, "initial", {"displacement", "velocity"});
    auto read = [&](const char* key, Eigen::Matrix3Xd& field, const char* unit) {
      const Value* list = v->find(key);
      if (!list) return;
      const std::string path = child("initial", key);
      r_.array(*list, path, "an array of {\"node\", \"nodes\", \"group\" or \"all\"; \"value\": [x, y, z]}");
      for (std::size_t i = 0; i < list->size(); ++i) {
        const std::string p = child(path, i);
        const Value& e =
            r_.object(list->items()[i], p,
                      "an object {\"node\", \"nodes\", \"group\" or \"all\"; \"value\": [x, y, z]}");
        r_.keys(e, p, {"node", "nodes", "group", "all", "value"});
        const Value& val = r_.required(e, p, "value", std::string("[x, y, z] in ") + unit);
        const Vec3 x = r_.vec3(val, child(p, "value"), std::string("a vector (") + unit + ")");
        for (int N : select_nodes(e, p, true)) {
          for (int k = 0; k < 3; ++k)
            if (!s_.fixed.empty() && s_.fixed[static_cast<std::size_t>(N)][static_cast<std::size_t>(k)] &&
                x[k] != 0)
              r_.fail(val, child(p, "value"),
                      "expected 0 in component " + std::string(1, "xyz"[k]) + " of " + model_node_name(N) +
                          ", which is fixed, got " + format_time(x[k]));
          field.col(N) = x;
        }
      }
    };
    read("displacement", out_.initial_displacement, "m");
    read("velocity", out_.initial_velocity, "m/s");
  }

  std::string model_node_name(int N) const {
    return from_mesh() ? "node tag " + std::to_string(out_.node_tags[static_cast<std::size_t>(N)])
                       : "node " + std::to_string(N);
  }

  void read_probes() {
    const Value* v = root_.find("probes");
    if (!v) return;
    r_.object(*v, "probes", "an object {name: node}");
    for (std::size_t i = 0; i < v->size(); ++i)
      out_.probes.push_back({v->key(i), node(v->items()[i], child("probes", v->key(i)))});
  }

  void read_time() {
    const Value& t = r_.object(
        r_.required(root_, "(top level)", "time", "{\"t_end\": ..., \"dt\": ..., \"output_every\": ...}"),
        "time",
        "an object {\"t_end\": ..., \"dt\": ..., \"output_every\": ..., \"snapshot_interval\" or "
        "\"snapshot_times\"}");
    if (const int k = t.find_index("snapshot_every");
        k >= 0)  // the name until 0.1: a period, unlike --snapshot-every
      r_.fail(t.key_location(static_cast<std::size_t>(k)), "time.snapshot_every",
              "renamed \"snapshot_interval\" (the simulated time between snapshots, s; --snapshot-every K on "
              "the command line counts outputs)");
    r_.keys(t, "time", {"t_end", "dt", "output_every", "snapshot_interval", "snapshot_times"});
    out_.t_end =
        r_.positive(r_.required(t, "time", "t_end", "end time in s"), "time.t_end", "an end time (s)");
    if (const Value* dt = t.find("dt")) out_.dt = r_.positive(*dt, "time.dt", "a time step (s)");
    if (const Value* o = t.find("output_every"))
      out_.output_every = r_.non_negative(*o, "time.output_every", "an output interval (s; 0 = every step)");
    const Value* every = t.find("snapshot_interval");
    const Value* times = t.find("snapshot_times");
    if (every && times)
      r_.fail(*times, "time.snapshot_times",
              "expected either \"snapshot_interval\" or \"snapshot_times\", not both");
    if (every)
      out_.snapshot_interval = r_.positive(*every, "time.snapshot_interval", "a snapshot interval (s)");
    if (times) {
      r_.nonempty_array(*times, "time.snapshot_times", "a non-empty array of times (s)");
      for (std::size_t i = 0; i < times->size(); ++i) {
        const std::string p = child("time.snapshot_times", i);
        const Value& x = times->items()[i];
        const double s = r_.number(x, p, "a time in [0, t_end] (s)");
        if (!(s >= 0 && s <= out_.t_end))
          r_.expected(x, p, "a time in [0, t_end = " + format_time(out_.t_end) + "] (s)");
        if (i > 0 && !(s > out_.snapshot_times.back()))
          r_.fail(x, p,
                  "expected times that increase strictly, got " + format_time(s) + " after " +
                      format_time(out_.snapshot_times.back()));
        out_.snapshot_times.push_back(s);
      }
    }
  }

  /// Builds the StructuralModel so that its own checks run; its errors are prefixed with the file,
  /// and a SceneError's subject with where it came from.
  void validate() {
    try {
      StructuralModel model(s_);
    } catch (const SceneError& e) {
      throw InputError(path_ + ": " + e.what() + origin_hint(e.subject()));
    } catch (const InputError& e) {
      throw InputError(path_ + ": " + e.what());
    }
  }

  /// Where the model's membrane element, cable element and node an error is about come from.
  std::string origin_hint(const SceneError::Subject& subject) const {
    std::string hint;
    auto in = [](int k, std::size_t n) { return k >= 0 && static_cast<std::size_t>(k) < n; };
    if (in(subject.membrane, membrane_origin_.size()))
      hint += "; membrane element " + std::to_string(subject.membrane) + " is " +
              membrane_origin_[static_cast<std::size_t>(subject.membrane)];
    if (in(subject.cable, cable_origin_.size()))
      hint += "; cable element " + std::to_string(subject.cable) + " is " +
              cable_origin_[static_cast<std::size_t>(subject.cable)];
    if (from_mesh() && in(subject.node, out_.node_tags.size()))
      hint += "; model node " + std::to_string(subject.node) + " is Gmsh node tag " +
              std::to_string(out_.node_tags[static_cast<std::size_t>(subject.node)]);
    return hint.empty() ? "" : " (" + hint.substr(2) + ")";
  }
};

}  // namespace

SceneFile parse_scene_file(std::string_view text, const std::string& path) {
  const Value root = json::parse(text, path);
  return SceneBuilder(root, path).build();
}

std::optional<ProblemFile> read_problem_file(const std::string& path) {
  const Value root = json::parse_file(path);
  if (!root.is_object() || !root.find("problem")) return std::nullopt;
  const Reader r(path);
  reject_nul(r, root, "");
  r.keys(root, "", {"problem", "description", "parameters"});
  ProblemFile f;
  f.path = path;
  f.problem = r.string(*root.find("problem"), "problem", "a registered problem name");
  if (f.problem.empty()) r.expected(*root.find("problem"), "problem", "a registered problem name");
  if (const Value* d = root.find("description")) f.description = r.string(*d, "description", "a string");
  if (const Value* ps = root.find("parameters")) {
    r.object(*ps, "parameters", "an object of parameter values");
    for (std::size_t i = 0; i < ps->size(); ++i) {
      const Value& v = ps->items()[i];
      const std::string& key = ps->key(i);
      std::string text;
      if (v.is_number()) {
        std::ostringstream o;  // full precision: the problem's spec parses the text again
        o.precision(17);
        o << v.as_number();
        text = o.str();
      } else if (v.is_bool()) {
        text = v.as_bool() ? "true" : "false";
      } else if (v.is_string()) {
        text = v.as_string();
      } else {
        r.expected(v, "parameters." + key, "a number, a boolean or a string");
      }
      f.parameters[key] = text;
      f.where[key] =
          path + ":" + std::to_string(v.location().line) + ":" + std::to_string(v.location().column);
    }
  }
  return f;
}

SceneFile load_scene_file(const std::string& path) {
  return parse_scene_file(json::read_text_file(path), path);
}

State initial_state(const SceneFile& file, const DofMap& dofs) {
  if (dofs.n_nodes() != file.initial_displacement.cols() || dofs.n_nodes() != file.initial_velocity.cols())
    throw InputError(file.path + ": initial state has " + std::to_string(file.initial_displacement.cols()) +
                     " nodes, the DOF map " + std::to_string(dofs.n_nodes()));
  State s;
  s.t = 0;
  s.u = Vec::Zero(dofs.n_dofs());
  s.v = Vec::Zero(dofs.n_dofs());
  s.a = Vec::Zero(dofs.n_dofs());
  for (int d = 0; d < dofs.n_dofs(); ++d) {
    const auto [node, comp] = dofs.owner(d);
    s.u[d] = file.initial_displacement(comp, node);
    s.v[d] = file.initial_velocity(comp, node);
  }
  return s;
}

}  // namespace para
