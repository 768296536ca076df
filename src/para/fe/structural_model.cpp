#include "para/fe/structural_model.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "para/fe/cable.hpp"
#include "para/fe/scene_error.hpp"
#include "para/params.hpp"

namespace para {

namespace {

bool finite3(const Vec3& x) {
  return x.allFinite();
}

template <int NN>
std::array<Vec3, NN> gather_nodes(const Eigen::Matrix3Xd& x, const std::array<int, NN>& nodes) {
  std::array<Vec3, NN> out;
  for (int N = 0; N < NN; ++N) out[N] = x.col(nodes[N]);
  return out;
}

/// r[dofs[k]] += scale · f[k] for the unconstrained local DOFs, through r's data pointer read
/// once: with Vec's operator[] the compiled loop loaded it again in each `dofs[k] >= 0` branch
/// (−3 % on a cable net's residual; docs/performance.md §5).
template <std::size_t K, class Derived>
void add_local(Vec& r, const std::array<int, K>& dofs, const Eigen::MatrixBase<Derived>& f,
               double scale = 1.0) {
  double* const out = r.data();
  for (std::size_t k = 0; k < K; ++k)
    if (dofs[k] >= 0) out[dofs[k]] += scale * f[static_cast<Eigen::Index>(k)];
}

/// Runs `f`; an InputError from it becomes a SceneError about `subject`, keeping what a SceneError
/// from inside already names.
template <class F>
void about(SceneError::Subject subject, F&& f) {
  try {
    f();
  } catch (const SceneError& e) {
    SceneError::Subject inner = e.subject();
    if (inner.membrane < 0) inner.membrane = subject.membrane;
    if (inner.cable < 0) inner.cable = subject.cable;
    if (inner.node < 0) inner.node = subject.node;
    throw SceneError(e.what(), inner);
  } catch (const InputError& e) {
    throw SceneError(e.what(), subject);
  }
}

}  // namespace

bool valid_group_name(const std::string& name) {
  if (name.empty() || name == "." || name == "..") return false;
  return std::all_of(name.begin(), name.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
  });
}

StructuralModel::StructuralModel(Scene scene) : scene_(std::move(scene)) {
  validate_and_build();
}

void StructuralModel::validate_and_build() {
  const Scene& s = scene_;
  const int n_nodes = static_cast<int>(s.nodes.size());
  if (n_nodes == 0) throw InputError("scene: no nodes");
  for (int N = 0; N < n_nodes; ++N)
    if (!finite3(s.nodes[N]))
      throw SceneError("node " + std::to_string(N) + ": coordinate is not finite", {.node = N});
  if (!s.fixed.empty() && static_cast<int>(s.fixed.size()) != n_nodes)
    throw InputError("scene: fixed flags given for " + std::to_string(s.fixed.size()) + " nodes, expected " +
                     std::to_string(n_nodes));
  dofs_ = DofMap(n_nodes, s.fixed);
  for (std::size_t k = 0; k < s.prescribed.size(); ++k) {
    const PrescribedMotion& p = s.prescribed[k];
    const std::string what = "prescribed motion " + std::to_string(k);
    if (p.node < 0 || p.node >= n_nodes)
      throw InputError(what + ": node " + std::to_string(p.node) + " out of range [0, " +
                       std::to_string(n_nodes) + ")");
    if (p.component < 0 || p.component > 2)
      throw InputError(what + ": component " + std::to_string(p.component) + " out of range (0 x, 1 y, 2 z)");
    const std::string dof = "node " + std::to_string(p.node) + " " + "xyz"[p.component];
    if (dofs_.dof(p.node, p.component) >= 0)
      throw SceneError(what + ": " + dof + " is free (a prescribed displacement needs a fixed component)",
                       {.node = p.node});
    if (!std::isfinite(p.amplitude))
      throw SceneError(what + ": " + dof + ": amplitude is not finite", {.node = p.node});
    if (p.schedule < -1 || p.schedule >= static_cast<int>(s.schedules.size()))
      throw InputError(what + ": schedule " + std::to_string(p.schedule) + " out of range");
    for (std::size_t j = 0; j < k; ++j)
      if (s.prescribed[j].node == p.node && s.prescribed[j].component == p.component)
        throw SceneError(
            what + ": " + dof + " is already prescribed by prescribed motion " + std::to_string(j),
            {.node = p.node});
  }

  auto check_node = [&](const std::string& what, int node) {
    if (node < 0 || node >= n_nodes)
      throw InputError(what + ": node " + std::to_string(node) + " out of range [0, " +
                       std::to_string(n_nodes) + ")");
  };
  auto check_schedule = [&](const std::string& what, int k) {
    if (k < -1 || k >= static_cast<int>(s.schedules.size()))
      throw InputError(what + ": schedule " + std::to_string(k) + " out of range (" +
                       std::to_string(s.schedules.size()) + " schedules)");
  };
  auto require = [](bool ok, const std::string& what, const std::string& rule, double value) {
    if (!ok) throw InputError(what + ": " + rule + " (got " + format_time(value) + ")");
  };

  // Properties.
  own_materials_.clear();
  own_materials_.reserve(s.membrane_properties.size());
  property_material_.clear();
  for (std::size_t i = 0; i < s.membrane_properties.size(); ++i) {
    const auto& p = s.membrane_properties[i];
    const std::string what = "membrane property " + std::to_string(i) + " ('" + p.name + "')";
    require(std::isfinite(p.thickness) && p.thickness > 0, what, "thickness h must be > 0", p.thickness);
    require(std::isfinite(p.density) && p.density >= 0, what, "density must be >= 0", p.density);
    if (p.material) {
      property_material_.push_back(p.material.get());
    } else {
      own_materials_.emplace_back(p.youngs_modulus, p.poisson_ratio, p.thickness, what);
      property_material_.push_back(&own_materials_.back());
    }
  }
  for (std::size_t i = 0; i < s.cable_properties.size(); ++i) {
    const auto& p = s.cable_properties[i];
    const std::string what = "cable property " + std::to_string(i) + " ('" + p.name + "')";
    require(std::isfinite(p.axial_stiffness) && p.axial_stiffness > 0, what, "axial stiffness EA must be > 0",
            p.axial_stiffness);
    require(std::isfinite(p.linear_density) && p.linear_density >= 0, what, "linear density must be >= 0",
            p.linear_density);
    require(std::isfinite(p.diameter) && p.diameter >= 0, what, "diameter must be >= 0", p.diameter);
    require(std::isfinite(p.drag_coefficient) && p.drag_coefficient >= 0, what,
            "drag coefficient must be >= 0", p.drag_coefficient);
    if (p.drag_coefficient > 0 && !(p.diameter > 0))
      throw InputError(what + ": drag coefficient " + format_time(p.drag_coefficient) +
                       " given but diameter is 0 (drag needs both)");
  }

  // Membranes.
  tri_ = {};
  quad_ = {};
  std::vector<int> membrane_slot(s.membranes.size());  // index within its set
  for (std::size_t e = 0; e < s.membranes.size(); ++e) {
    about({.membrane = static_cast<int>(e)}, [&] {
      const auto& m = s.membranes[e];
      const int nn = static_cast<int>(m.nodes.size());
      const std::string what = "membrane element " + std::to_string(e);
      if (nn != 3 && nn != 4)
        throw InputError(what + ": needs 3 or 4 nodes (got " + std::to_string(nn) + ")");
      for (int N = 0; N < nn; ++N) {
        check_node(what, m.nodes[N]);
        for (int M = 0; M < N; ++M)
          if (m.nodes[M] == m.nodes[N])
            throw SceneError(what + ": repeated node " + std::to_string(m.nodes[N]) + " (degenerate element)",
                             {.node = m.nodes[N]});
      }
      if (m.property < 0 || m.property >= static_cast<int>(s.membrane_properties.size()))
        throw InputError(what + ": membrane property " + std::to_string(m.property) + " out of range (" +
                         std::to_string(s.membrane_properties.size()) + " properties)");
      auto add = [&](auto& set, auto tag) {
        constexpr int NN = decltype(tag)::value;
        std::array<int, NN> nodes;
        std::array<Vec3, NN> Y;
        std::array<int, 3 * NN> dofs;
        for (int N = 0; N < NN; ++N) {
          nodes[N] = m.nodes[N];
          Y[N] = s.nodes[nodes[N]];
          for (int i = 0; i < 3; ++i) dofs[3 * N + i] = dofs_.dof(nodes[N], i);
        }
        membrane_slot[e] = static_cast<int>(set.geometry.size());
        set.geometry.push_back(
            MembraneGeometry<NN>::make(Y, what, s.membrane_properties[m.property].prestretch));
        set.nodes.push_back(nodes);
        set.dofs.push_back(dofs);
        set.material.push_back(property_material_[m.property]);
        set.scene_index.push_back(static_cast<int>(e));
      };
      if (nn == 3)
        add(tri_, std::integral_constant<int, 3>{});
      else
        add(quad_, std::integral_constant<int, 4>{});
    });
  }

  // Cables.
  cable_dofs_.clear();
  for (std::size_t k = 0; k < s.cables.size(); ++k) {
    about({.cable = static_cast<int>(k)}, [&] {
      const auto& c = s.cables[k];
      const std::string what = "cable element " + std::to_string(k);
      check_node(what, c.nodes[0]);
      check_node(what, c.nodes[1]);
      if (c.nodes[0] == c.nodes[1])
        throw SceneError(what + ": repeated node " + std::to_string(c.nodes[0]) + " (zero length)",
                         {.node = c.nodes[0]});
      if (c.property < 0 || c.property >= static_cast<int>(s.cable_properties.size()))
        throw InputError(what + ": cable property " + std::to_string(c.property) + " out of range (" +
                         std::to_string(s.cable_properties.size()) + " properties)");
      require(std::isfinite(c.cut_length) && c.cut_length > 0, what, "cut length L0 must be > 0",
              c.cut_length);
      const double l_ref = (s.nodes[c.nodes[1]] - s.nodes[c.nodes[0]]).norm();
      if (!(l_ref > 1e-12 * c.cut_length))
        throw InputError(what + ": zero length in the reference configuration (nodes " +
                         std::to_string(c.nodes[0]) + ", " + std::to_string(c.nodes[1]) + " coincide)");
      check_schedule(what, c.schedule);
      if (c.schedule >= 0 && !(s.schedules[c.schedule].min_value() > 0))
        throw InputError(what + ": cut-length schedule " + std::to_string(c.schedule) +
                         " must stay > 0 (minimum " + format_time(s.schedules[c.schedule].min_value()) + ")");
      std::array<int, 6> d;
      for (int i = 0; i < 3; ++i) {
        d[i] = dofs_.dof(c.nodes[0], i);
        d[3 + i] = dofs_.dof(c.nodes[1], i);
      }
      cable_dofs_.push_back(d);
    });
  }

  // Cable groups: names usable as HDF5 group names, unique; elements in range, each once.
  for (std::size_t g = 0; g < s.cable_groups.size(); ++g) {
    const auto& cg = s.cable_groups[g];
    const std::string what = "cable group " + std::to_string(g) + " ('" + cg.name + "')";
    if (!valid_group_name(cg.name))
      throw InputError(what +
                       ": name must be non-empty, of letters, digits, '_', '-' and '.', and not '.' or '..'");
    for (std::size_t h = 0; h < g; ++h)
      if (s.cable_groups[h].name == cg.name)
        throw InputError(what + ": name already used by cable group " + std::to_string(h));
    if (cg.cables.empty()) throw InputError(what + ": no cable elements");
    std::vector<char> seen(s.cables.size(), 0);
    for (int k : cg.cables) {
      if (k < 0 || k >= static_cast<int>(s.cables.size()))
        throw InputError(what + ": cable element " + std::to_string(k) + " out of range (" +
                         std::to_string(s.cables.size()) + " cables)");
      if (seen[k]++) throw InputError(what + ": cable element " + std::to_string(k) + " listed twice");
    }
  }

  // Point masses, nodal loads, pressure groups, air, damping, gravity.
  mass_dofs_.clear();
  for (std::size_t k = 0; k < s.point_masses.size(); ++k) {
    const auto& pm = s.point_masses[k];
    const std::string what = "point mass " + std::to_string(k);
    check_node(what, pm.node);
    require(std::isfinite(pm.mass) && pm.mass > 0, what, "mass must be > 0", pm.mass);
    require(std::isfinite(pm.drag_area) && pm.drag_area >= 0, what, "drag area C_D S must be >= 0",
            pm.drag_area);
    mass_dofs_.push_back(dofs_.node_dofs(pm.node));
  }
  for (std::size_t k = 0; k < s.nodal_loads.size(); ++k) {
    const auto& f = s.nodal_loads[k];
    const std::string what = "nodal load " + std::to_string(k);
    check_node(what, f.node);
    if (!finite3(f.force)) throw InputError(what + ": force is not finite");
    check_schedule(what, f.schedule);
  }
  pressure_faces_.clear();
  for (std::size_t g = 0; g < s.pressure_groups.size(); ++g) {
    const auto& pg = s.pressure_groups[g];
    const std::string what = "pressure group " + std::to_string(g) + " ('" + pg.name + "')";
    require(std::isfinite(pg.pressure), what, "pressure must be finite", pg.pressure);
    std::vector<char> seen(s.membranes.size(), 0);
    for (int m : pg.membranes) {
      if (m < 0 || m >= static_cast<int>(s.membranes.size()))
        throw InputError(what + ": membrane element " + std::to_string(m) + " out of range (" +
                         std::to_string(s.membranes.size()) + " membranes)");
      if (seen[m]++)
        throw InputError(what + ": membrane element " + std::to_string(m) + " listed twice (double load)");
      pressure_faces_.push_back(
          {static_cast<int>(s.membranes[m].nodes.size()), membrane_slot[m], static_cast<int>(g)});
    }
  }
  // Each face's load in its element's pass, but for a second or later group of one element.
  tri_.pressure_group.assign(tri_.geometry.size(), -1);
  quad_.pressure_group.assign(quad_.geometry.size(), -1);
  separate_faces_.clear();
  for (const PressureFace& f : pressure_faces_) {
    int& group =
        (f.corners == 3 ? tri_.pressure_group : quad_.pressure_group)[static_cast<std::size_t>(f.local)];
    if (group < 0)
      group = f.group;
    else
      separate_faces_.push_back(f);
  }
  pair_lanes(tri_);
  pair_lanes(quad_);
  require(std::isfinite(s.air.density) && s.air.density >= 0, "air", "density must be >= 0", s.air.density);
  if (!finite3(s.air.wind)) throw InputError("air: wind is not finite");
  if (!finite3(s.gravity)) throw InputError("gravity: not finite");
  require(s.damping.eta.min_value() >= 0, "damping", "eta(t) must be >= 0", s.damping.eta.min_value());
  require(std::isfinite(s.damping.lambda) && s.damping.lambda >= 0, "damping", "lambda must be >= 0",
          s.damping.lambda);

  // Sparsity: one pattern from every element block, fixed from here on.
  std::vector<ElementDofs> tri_d, quad_d, cable_d, mass_d;
  for (const auto& d : tri_.dofs) tri_d.emplace_back(d.begin(), d.end());
  for (const auto& d : quad_.dofs) quad_d.emplace_back(d.begin(), d.end());
  for (const auto& d : cable_dofs_) cable_d.emplace_back(d.begin(), d.end());
  for (const auto& d : mass_dofs_) mass_d.emplace_back(d.begin(), d.end());
  std::vector<ElementDofs> all;
  for (auto* list : {&tri_d, &quad_d, &cable_d, &mass_d}) all.insert(all.end(), list->begin(), list->end());
  const int n = dofs_.n_dofs();
  pattern_ = SparsityPattern::from_elements(n, all);
  tri_.scatter = ScatterMap(pattern_, tri_d);
  quad_.scatter = ScatterMap(pattern_, quad_d);
  cable_scatter_ = ScatterMap(pattern_, cable_d);
  mass_scatter_ = ScatterMap(pattern_, mass_d);
  diagonal_slots_.resize(n);
  for (int i = 0; i < n; ++i) diagonal_slots_[i] = pattern_.slot(i, i);

  // Mass (docs/formulation.md §2, §4): consistent matrix and nodal (row-sum) masses.
  PatternMatrix full_mass(pattern_);  // assembled on the full pattern, then compacted
  std::vector<double> nodal_mass(n_nodes, 0.0);
  total_mass_ = 0;
  auto membrane_mass_of = [&](auto& set) {
    constexpr int NN = std::tuple_size_v<typename std::decay_t<decltype(set.nodes)>::value_type>;
    for (std::size_t e = 0; e < set.geometry.size(); ++e) {
      const auto& prop = s.membrane_properties[s.membranes[set.scene_index[e]].property];
      const auto m = membrane_mass<NN>(set.geometry[e], prop.density * prop.thickness);
      MembraneMat<NN> m3 = MembraneMat<NN>::Zero();
      for (int N = 0; N < NN; ++N) {
        for (int M = 0; M < NN; ++M) m3.template block<3, 3>(3 * N, 3 * M).diagonal().setConstant(m(N, M));
        nodal_mass[set.nodes[e][N]] += m.row(N).sum();
      }
      full_mass.scatter(set.scatter.slots(static_cast<int>(e)), m3);
      total_mass_ += m.sum();
    }
  };
  membrane_mass_of(tri_);
  membrane_mass_of(quad_);
  for (std::size_t k = 0; k < s.cables.size(); ++k) {
    const auto& c = s.cables[k];
    const double L0 = c.cut_length * (c.schedule >= 0 ? s.schedules[c.schedule](0.0) : 1.0);
    const double m = s.cable_properties[c.property].linear_density * L0;  // from the cut length at t = 0
    const double diag = s.lumped_cable_mass ? 0.5 * m : m / 3, off = s.lumped_cable_mass ? 0.0 : m / 6;
    CableMat m6 = CableMat::Zero();
    for (int i = 0; i < 3; ++i) {
      m6(i, i) = m6(3 + i, 3 + i) = diag;
      m6(i, 3 + i) = m6(3 + i, i) = off;
    }
    full_mass.scatter(cable_scatter_.slots(static_cast<int>(k)), m6);
    nodal_mass[c.nodes[0]] += 0.5 * m;
    nodal_mass[c.nodes[1]] += 0.5 * m;
    total_mass_ += m;
  }
  for (std::size_t k = 0; k < s.point_masses.size(); ++k) {
    const auto& pm = s.point_masses[k];
    full_mass.scatter(mass_scatter_.slots(static_cast<int>(k)), pm.mass * Mat3::Identity());
    nodal_mass[pm.node] += pm.mass;
    total_mass_ += pm.mass;
  }
  lumped_.resize(n);
  gravity_force_.resize(n);
  for (int d = 0; d < n; ++d) {
    const auto [node, comp] = dofs_.owner(d);
    lumped_[d] = nodal_mass[node];
    gravity_force_[d] = nodal_mass[node] * s.gravity[comp];
    if (!(lumped_[d] > 0))
      throw SceneError("node " + std::to_string(node) + ": free component " + "xyz"[comp] +
                           " carries no mass (the mass matrix would be singular)",
                       {.node = node});
  }
  if (s.lumped_mass) {
    full_mass.set_zero();
    for (int d = 0; d < n; ++d) full_mass.values()[diagonal_slots_[d]] = lumped_[d];
  }
  mass_pattern_ = SparsityPattern::nonzeros_of(full_mass, &mass_slots_);
  mass_ = PatternMatrix(mass_pattern_);
  for (std::size_t k = 0; k < mass_slots_.size(); ++k) mass_.values()[k] = full_mass.values()[mass_slots_[k]];
  pair_mass_ = NodePairMass::from(mass_, dofs_);

  terms_ = {};
  terms_.pressure = !pressure_faces_.empty();
  bool any_drag = false;
  if (s.air.density > 0) {
    for (const auto& pm : s.point_masses) any_drag |= pm.drag_area > 0;
    for (const auto& c : s.cables) {
      const auto& p = s.cable_properties[c.property];
      any_drag |= p.drag_coefficient > 0 && p.diameter > 0;
    }
  }
  terms_.drag = any_drag;
  terms_.mass_damping = s.damping.eta.max_value() > 0;
  terms_.stiffness_damping = s.damping.lambda > 0;
  for (const auto& c : s.cables) terms_.cut_length_schedule |= c.schedule >= 0;

  prescribed_ = Eigen::Matrix3Xd::Zero(3, n_nodes);
  prescribed_velocity_ = Eigen::Matrix3Xd::Zero(3, n_nodes);
  // Moving supports: the elements on them (their work) and the consistent-mass entries M_fp that
  // couple free DOFs to them (the damping η M_fp v_p; a lumped mass has none).
  std::vector<int> moving_of(3 * static_cast<std::size_t>(n_nodes), -1);
  std::vector<char> moving_node(static_cast<std::size_t>(n_nodes), 0);
  for (std::size_t k = 0; k < s.prescribed.size(); ++k) {
    moving_of[3 * static_cast<std::size_t>(s.prescribed[k].node) +
              static_cast<std::size_t>(s.prescribed[k].component)] = static_cast<int>(k);
    moving_node[static_cast<std::size_t>(s.prescribed[k].node)] = 1;
  }
  support_mass_.clear(), moving_tri_.clear(), moving_quad_.clear(), moving_cables_.clear();
  auto on_moving = [&](const auto& nodes) {
    return std::any_of(nodes.begin(), nodes.end(), [&](int N) { return moving_node[N] != 0; });
  };
  auto couple = [&](int row_node, int col_node, double m) {
    for (int i = 0; i < 3; ++i) {
      const int row = dofs_.dof(row_node, i);
      const int mv = moving_of[3 * static_cast<std::size_t>(col_node) + static_cast<std::size_t>(i)];
      if (row >= 0 && mv >= 0 && m != 0) support_mass_.push_back({row, mv, m});
    }
  };
  auto moving_membranes = [&](const auto& set, std::vector<int>& list) {
    constexpr int NN = std::tuple_size_v<typename std::decay_t<decltype(set.nodes)>::value_type>;
    for (std::size_t e = 0; e < set.nodes.size(); ++e) {
      if (!on_moving(set.nodes[e])) continue;
      list.push_back(static_cast<int>(e));
      if (s.lumped_mass) continue;
      const auto& prop = s.membrane_properties[s.membranes[set.scene_index[e]].property];
      const auto m = membrane_mass<NN>(set.geometry[e], prop.density * prop.thickness);
      for (int N = 0; N < NN; ++N)
        for (int M = 0; M < NN; ++M)
          if (M != N) couple(set.nodes[e][N], set.nodes[e][M], m(N, M));
    }
  };
  moving_membranes(tri_, moving_tri_);
  moving_membranes(quad_, moving_quad_);
  for (std::size_t k = 0; k < s.cables.size(); ++k) {
    const auto& c = s.cables[k];
    if (!on_moving(c.nodes)) continue;
    moving_cables_.push_back(static_cast<int>(k));
    if (s.lumped_mass || s.lumped_cable_mass) continue;
    const double L0 = c.cut_length * (c.schedule >= 0 ? s.schedules[c.schedule](0.0) : 1.0);
    const double m = s.cable_properties[c.property].linear_density * L0;
    couple(c.nodes[0], c.nodes[1], m / 6);
    couple(c.nodes[1], c.nodes[0], m / 6);
  }
  membrane_area_.assign(s.membranes.size(), 0.0);
  for (std::size_t e = 0; e < tri_.geometry.size(); ++e)
    membrane_area_[tri_.scene_index[e]] = tri_.geometry[e].area;
  for (std::size_t e = 0; e < quad_.geometry.size(); ++e)
    membrane_area_[quad_.scene_index[e]] = quad_.geometry[e].area;
  // What touches a support, for support_reactions().
  constrained_node_.assign(static_cast<std::size_t>(n_nodes), 0);
  for (int N = 0; N < n_nodes; ++N)
    for (int i = 0; i < 3; ++i) constrained_node_[N] |= dofs_.dof(N, i) < 0;
  auto touches = [&](const auto& nodes) {
    return std::any_of(nodes.begin(), nodes.end(), [&](int N) { return constrained_node_[N] != 0; });
  };
  reaction_tri_.clear(), reaction_quad_.clear(), reaction_cables_.clear(), reaction_masses_.clear(),
      reaction_loads_.clear(), reaction_faces_.clear();
  for (std::size_t e = 0; e < tri_.nodes.size(); ++e)
    if (touches(tri_.nodes[e])) reaction_tri_.push_back(static_cast<int>(e));
  for (std::size_t e = 0; e < quad_.nodes.size(); ++e)
    if (touches(quad_.nodes[e])) reaction_quad_.push_back(static_cast<int>(e));
  for (std::size_t k = 0; k < s.cables.size(); ++k)
    if (touches(s.cables[k].nodes)) reaction_cables_.push_back(static_cast<int>(k));
  for (std::size_t k = 0; k < s.point_masses.size(); ++k)
    if (constrained_node_[s.point_masses[k].node]) reaction_masses_.push_back(static_cast<int>(k));
  for (std::size_t k = 0; k < s.nodal_loads.size(); ++k)
    if (constrained_node_[s.nodal_loads[k].node]) reaction_loads_.push_back(static_cast<int>(k));
  for (std::size_t k = 0; k < pressure_faces_.size(); ++k) {
    const auto& f = pressure_faces_[k];
    if (f.corners == 3 ? touches(tri_.nodes[f.local]) : touches(quad_.nodes[f.local]))
      reaction_faces_.push_back(static_cast<int>(k));
  }
  acc_.resize(3, n_nodes);
  x_.resize(3, n_nodes);
  reference_.resize(3, n_nodes);
  for (int N = 0; N < n_nodes; ++N) reference_.col(N) = s.nodes[N];
  vel_ = Eigen::Matrix3Xd::Zero(3, n_nodes);
  work_.resize(n);
  schedule_values_.resize(static_cast<Eigen::Index>(s.schedules.size()));
  pressure_values_.resize(static_cast<Eigen::Index>(s.pressure_groups.size()));
}

void StructuralModel::mass(PatternMatrix& M) const {
  M.set_zero();
  for (std::size_t k = 0; k < mass_slots_.size(); ++k) M.values()[mass_slots_[k]] = mass_.values()[k];
}

void StructuralModel::update_prescribed(double t) const {
  for (const PrescribedMotion& p : scene_.prescribed) {
    const TimeFunction* f =
        p.schedule >= 0 ? &scene_.schedules[static_cast<std::size_t>(p.schedule)] : nullptr;
    prescribed_(p.component, p.node) = p.amplitude * (f ? (*f)(t) : 1.0);
    prescribed_velocity_(p.component, p.node) = f ? p.amplitude * f->derivative_before(t) : 0.0;
  }
}

void StructuralModel::positions(double t, const Vec& u, Eigen::Matrix3Xd& x) const {
  if (!scene_.prescribed.empty()) update_prescribed(t);
  dofs_.scatter_onto(reference_, u, x, &prescribed_);
}

void StructuralModel::nodal_motion(double t, const Vec& u, const Vec& v, Eigen::Matrix3Xd* U,
                                   Eigen::Matrix3Xd* V) const {
  if (!scene_.prescribed.empty()) update_prescribed(t);
  if (U) dofs_.scatter(u, *U, &prescribed_);
  if (V) dofs_.scatter(v, *V, &prescribed_velocity_);
}

void StructuralModel::support_elastic_forces(const Vec& cut_length, Vec& force) const {
  const Scene& s = scene_;
  force.setZero(static_cast<Eigen::Index>(s.prescribed.size()));
  auto add = [&](int node, const Vec3& f) {
    for (std::size_t k = 0; k < s.prescribed.size(); ++k)
      if (s.prescribed[k].node == node) force[static_cast<Eigen::Index>(k)] += f[s.prescribed[k].component];
  };
  auto membranes = [&](const auto& set, const std::vector<int>& list) {
    constexpr int NN = std::tuple_size_v<typename std::decay_t<decltype(set.nodes)>::value_type>;
    MembraneVec<NN> R;
    for (const int e : list) {
      membrane_internal<NN>(set.geometry[e], *set.material[e], gather_nodes<NN>(x_, set.nodes[e]), R,
                            nullptr);
      for (int N = 0; N < NN; ++N) add(set.nodes[e][N], R.template segment<3>(3 * N));
    }
  };
  membranes(tri_, moving_tri_);
  membranes(quad_, moving_quad_);
  CableVec R;
  for (const int k : moving_cables_) {
    const auto& c = s.cables[k];
    const auto& prop = s.cable_properties[c.property];
    cable_internal(x_.col(c.nodes[0]), x_.col(c.nodes[1]), prop.axial_stiffness, cut_length[k], R, nullptr,
                   prop.tension_only);
    add(c.nodes[0], R.segment<3>(0));
    add(c.nodes[1], R.segment<3>(3));
  }
}

void StructuralModel::cut_lengths(double t, Vec& L0) const {
  L0.resize(static_cast<Eigen::Index>(scene_.cables.size()));
  for (std::size_t k = 0; k < scene_.cables.size(); ++k) {
    const auto& c = scene_.cables[k];
    L0[k] = c.cut_length * (c.schedule >= 0 ? scene_.schedules[c.schedule](t) : 1.0);
  }
}

void StructuralModel::cable_axial_forces(double t, const Vec& u, Vec& force) const {
  const Scene& s = scene_;
  positions(t, u, x_);
  for (std::size_t k = 0; k < s.schedules.size(); ++k) schedule_values_[k] = s.schedules[k](t);
  force.resize(static_cast<Eigen::Index>(s.cables.size()));
  for (std::size_t k = 0; k < s.cables.size(); ++k) {
    const auto& c = s.cables[k];
    const double L0 = cut_length_now(c);
    const double l = (x_.col(c.nodes[1]) - x_.col(c.nodes[0])).norm();
    const double strain = 0.5 * (l * l - L0 * L0) / (L0 * L0);
    const auto& prop = s.cable_properties[c.property];
    force[static_cast<Eigen::Index>(k)] =
        strain > 0 || !prop.tension_only ? prop.axial_stiffness * strain * l / L0 : 0.0;
  }
}

void StructuralModel::membrane_stress_states(double t, const Vec& u,
                                             std::vector<MembraneStressState>& out) const {
  positions(t, u, x_);
  out.resize(scene_.membranes.size());
  for (std::size_t e = 0; e < tri_.geometry.size(); ++e)
    out[tri_.scene_index[e]] =
        membrane_stress_state<3>(tri_.geometry[e], *tri_.material[e], gather_nodes<3>(x_, tri_.nodes[e]));
  for (std::size_t e = 0; e < quad_.geometry.size(); ++e)
    out[quad_.scene_index[e]] =
        membrane_stress_state<4>(quad_.geometry[e], *quad_.material[e], gather_nodes<4>(x_, quad_.nodes[e]));
}

template <int NN>
void StructuralModel::add_membrane_reactions(const MembraneSet<NN>& set, const std::vector<int>& elements,
                                             double eta, Eigen::Matrix3Xd& f) const {
  const double lambda = scene_.damping.lambda;
  MembraneVec<NN> R, damp, ve;
  for (const int e : elements) {
    const auto& nodes = set.nodes[e];
    const auto x = gather_nodes<NN>(x_, nodes);
    if (lambda > 0) {
      for (int N = 0; N < NN; ++N) ve.template segment<3>(3 * N) = vel_.col(nodes[N]);
      membrane_internal_damped<NN>(set.geometry[e], *set.material[e], x, ve, lambda, R, damp, nullptr,
                                   nullptr);
    } else {
      membrane_internal<NN>(set.geometry[e], *set.material[e], x, R, nullptr);
    }
    // Inertia, mass damping and weight: Σ_M m_NM (a_M + η v_M) − (Σ_M m_NM) g (lumped: row sums).
    const auto& prop = scene_.membrane_properties[scene_.membranes[set.scene_index[e]].property];
    const auto m = membrane_mass<NN>(set.geometry[e], prop.density * prop.thickness);
    for (int N = 0; N < NN; ++N) {
      Vec3 inertia = Vec3::Zero();
      for (int M = 0; M < NN; ++M) {
        const int node = scene_.lumped_mass ? nodes[N] : nodes[M];
        inertia += m(N, M) * (acc_.col(node) + eta * vel_.col(node));
      }
      f.col(nodes[N]) += R.template segment<3>(3 * N) + inertia - m.row(N).sum() * scene_.gravity;
    }
  }
}

void StructuralModel::support_reactions(double t, const Vec& u, const Vec& v, const Vec& a,
                                        Eigen::Matrix3Xd& f) const {
  const Scene& s = scene_;
  positions(t, u, x_);
  dofs_.scatter(v, vel_, &prescribed_velocity_);
  dofs_.scatter(a, acc_);  // a prescribed component's acceleration is 0 between breakpoints
  f.setZero(3, n_nodes());
  for (std::size_t k = 0; k < s.schedules.size(); ++k) schedule_values_[k] = s.schedules[k](t);
  const double eta = s.damping.eta(t), lambda = s.damping.lambda;
  add_membrane_reactions(tri_, reaction_tri_, eta, f);
  add_membrane_reactions(quad_, reaction_quad_, eta, f);
  CableVec R, damp;
  for (const int k : reaction_cables_) {
    const auto& c = s.cables[k];
    const auto& prop = s.cable_properties[c.property];
    const double L0 = cut_length_now(c);
    const Vec3 x1 = x_.col(c.nodes[0]), x2 = x_.col(c.nodes[1]);
    if (lambda > 0)
      cable_internal_damped(x1, x2, vel_.col(c.nodes[0]), vel_.col(c.nodes[1]), prop.axial_stiffness, L0,
                            lambda, R, damp, nullptr, nullptr, true, prop.tension_only);
    else
      cable_internal(x1, x2, prop.axial_stiffness, L0, R, nullptr, prop.tension_only);
    // Mass from the cut length at t = 0, as in the mass matrix (lumped: half to each node).
    const double L00 = c.cut_length * (c.schedule >= 0 ? s.schedules[c.schedule](0.0) : 1.0);
    const double m = prop.linear_density * L00;
    const bool lumped = s.lumped_mass || s.lumped_cable_mass;
    const double diag = lumped ? 0.5 * m : m / 3, off = lumped ? 0.0 : m / 6;
    for (int j = 0; j < 2; ++j) {
      const int me = c.nodes[j], other = c.nodes[1 - j];
      Vec3 fj = R.segment<3>(3 * j) + diag * (acc_.col(me) + eta * vel_.col(me)) +
                off * (acc_.col(other) + eta * vel_.col(other)) - 0.5 * m * s.gravity;
      f.col(me) += fj;
    }
    if (terms_.drag && prop.drag_coefficient > 0 && prop.diameter > 0) {
      const Vec3 d = x2 - x1;
      if (!(d.norm() > 1e-12 * L0)) continue;
      const double cd = 0.5 * s.air.density * prop.drag_coefficient * prop.diameter;
      const Vec3 w = 0.5 * (vel_.col(c.nodes[0]) + vel_.col(c.nodes[1])) - s.air.wind;
      const Vec3 F = cable_drag(cd, d, w, nullptr, nullptr);
      f.col(c.nodes[0]) -= 0.5 * F;
      f.col(c.nodes[1]) -= 0.5 * F;
    }
  }
  for (const int k : reaction_masses_) {
    const auto& pm = s.point_masses[k];
    f.col(pm.node) += pm.mass * (acc_.col(pm.node) + eta * vel_.col(pm.node) - s.gravity);
    if (terms_.drag && pm.drag_area > 0)
      f.col(pm.node) -=
          point_drag(0.5 * s.air.density * pm.drag_area, vel_.col(pm.node) - s.air.wind, nullptr);
  }
  for (const int k : reaction_loads_) {
    const auto& load = s.nodal_loads[k];
    f.col(load.node) -= (load.schedule >= 0 ? schedule_values_[load.schedule] : 1.0) * load.force;
  }
  for (const int k : reaction_faces_) {
    const auto& face = pressure_faces_[k];
    const double p = s.pressure_groups[face.group].pressure * s.pressure_groups[face.group].factor(t);
    if (p == 0) continue;
    auto add = [&](const auto& set, auto tag) {
      constexpr int NN = decltype(tag)::value;
      const auto& nodes = set.nodes[face.local];
      MembraneVec<NN> F;
      membrane_pressure<NN>(set.geometry[face.local], p, gather_nodes<NN>(x_, nodes), F, nullptr);
      for (int N = 0; N < NN; ++N) f.col(nodes[N]) -= F.template segment<3>(3 * N);
    };
    if (face.corners == 3)
      add(tri_, std::integral_constant<int, 3>{});
    else
      add(quad_, std::integral_constant<int, 4>{});
  }
  // Keep the constrained components only: a free component's residual is the integrator's.
  for (int N = 0; N < n_nodes(); ++N)
    for (int i = 0; i < 3; ++i)
      if (dofs_.dof(N, i) >= 0) f(i, N) = 0;
}

double StructuralModel::max_green_strain(double t, const Vec& u) const {
  positions(t, u, x_);
  double emax = -std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < tri_.geometry.size(); ++e)
    emax = std::max(emax, membrane_max_green_strain<3>(tri_.geometry[e], gather_nodes<3>(x_, tri_.nodes[e])));
  for (std::size_t e = 0; e < quad_.geometry.size(); ++e)
    emax =
        std::max(emax, membrane_max_green_strain<4>(quad_.geometry[e], gather_nodes<4>(x_, quad_.nodes[e])));
  Vec L0;
  cut_lengths(t, L0);
  for (std::size_t k = 0; k < scene_.cables.size(); ++k) {
    const auto& c = scene_.cables[k];
    const double l2 = (x_.col(c.nodes[1]) - x_.col(c.nodes[0])).squaredNorm();
    emax = std::max(emax, 0.5 * (l2 - L0[k] * L0[k]) / (L0[k] * L0[k]));
  }
  return emax;
}

std::vector<double> StructuralModel::schedule_breakpoints() const {
  std::set<double> t;
  auto add = [&](const TimeFunction& f) {
    if (!f.is_constant()) t.insert(f.breakpoints().begin(), f.breakpoints().end());
  };
  add(scene_.damping.eta);
  for (const auto& g : scene_.pressure_groups) add(g.factor);
  for (const auto& f : scene_.schedules) add(f);
  return {t.begin(), t.end()};
}

Status StructuralModel::residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const {
  Outputs out;
  out.r = &r;
  return assemble(t, u, v, a, out);
}

Status StructuralModel::jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c,
                                 PatternMatrix& J) const {
  Outputs out;
  out.c = &c;
  out.J = &J;
  return assemble(t, u, v, a, out);
}

Status StructuralModel::residual_and_jacobian(double t, const Vec& u, const Vec& v, const Vec& a,
                                              JacobianCoeffs c, Vec& r, PatternMatrix& J) const {
  Outputs out;
  out.r = &r;
  out.c = &c;
  out.J = &J;
  return assemble(t, u, v, a, out);
}

std::string StructuralModel::dof_name(int dof) const {
  if (dof < 0 || dof >= n_dofs()) return "DOF " + std::to_string(dof);
  const auto [node, component] = dofs_.owner(dof);
  return "node " + std::to_string(node) + " " + "xyz"[component];
}

Status StructuralModel::static_residual(double t, double load_factor, const Vec& u, JacobianCoeffs c, Vec& g,
                                        PatternMatrix* J) const {
  if (!std::isfinite(load_factor)) return Status::Fatal;
  if (at_rest_.size() != n_dofs()) at_rest_ = Vec::Zero(n_dofs());
  c.c_v = 0;
  Outputs out;
  out.r = &g;
  out.c = &c;
  out.J = J;
  out.load_factor = load_factor;
  return assemble(t, u, at_rest_, at_rest_, out);
}

void StructuralModel::energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const {
  Outputs out;
  out.e = &e;
  (void)assemble(t, u, v, v, out);
}

Status StructuralModel::residual_with_energy(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r,
                                             EnergyParts& e) const {
  if (!residual_fills_energy()) return residual(t, u, v, a, r);
  Outputs out;
  out.r = &r;
  out.e = &e;  // its velocity parts (at v) are replaced by velocity_energy_parts
  return assemble(t, u, v, a, out);
}

void StructuralModel::velocity_energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const {
  const Scene& s = scene_;
  if (s.damping.lambda > 0) {
    energy_parts(t, u, v, e);
    return;
  }
  // The same sums in the same order as assemble()'s energy pass: M v, then the cables' drag in
  // cable order, then the point masses'.
  positions(t, u, x_);
  if (terms_.drag) dofs_.scatter(v, vel_, &prescribed_velocity_);
  for (std::size_t k = 0; k < s.schedules.size(); ++k) schedule_values_[k] = s.schedules[k](t);
  mass_energy_parts(v, s.damping.eta(t), e);
  e.f_drag.setZero(n_dofs());
  if (!terms_.drag) return;
  CableVec drag;
  for (std::size_t k = 0; k < s.cables.size(); ++k) {
    const auto& c = s.cables[k];
    const auto& prop = s.cable_properties[c.property];
    if (!(prop.drag_coefficient > 0 && prop.diameter > 0)) continue;
    const double L0 = cut_length_now(c);
    Vec3 F;
    if (!cable_drag_force(k, L0, F, nullptr, nullptr)) continue;
    drag << 0.5 * F, 0.5 * F;
    add_local(e.f_drag, cable_dofs_[k], drag);
  }
  for (std::size_t k = 0; k < s.point_masses.size(); ++k)
    if (s.point_masses[k].drag_area > 0)
      add_local(e.f_drag, mass_dofs_[k], point_mass_drag_force(k, nullptr));
}

void StructuralModel::mass_product(const Vec& x, Vec& y) const {
  if (pair_mass_)
    pair_mass_->multiply(x, y);
  else
    mass_.multiply_symmetric(x, y);
}

void StructuralModel::mass_energy_parts(const Vec& v, double eta, EnergyParts& e) const {
  mass_product(v, e.f_damp);
  e.kinetic = 0.5 * v.dot(e.f_damp);
  e.f_damp *= eta;
  if (eta != 0)
    for (const SupportMass& sm : support_mass_) {
      const PrescribedMotion& p = scene_.prescribed[static_cast<std::size_t>(sm.moving)];
      e.f_damp[sm.row] += eta * sm.m * prescribed_velocity_(p.component, p.node);
    }
}

bool StructuralModel::cable_drag_force(std::size_t k, double L0, Vec3& F, Mat3* dF_dw, Mat3* dF_dd) const {
  const Scene& s = scene_;
  const auto& c = s.cables[k];
  const auto& prop = s.cable_properties[c.property];
  const Vec3 d = x_.col(c.nodes[1]) - x_.col(c.nodes[0]);
  if (!(d.norm() > 1e-12 * L0)) return false;
  const double cd = 0.5 * s.air.density * prop.drag_coefficient * prop.diameter;
  const Vec3 w = 0.5 * (vel_.col(c.nodes[0]) + vel_.col(c.nodes[1])) - s.air.wind;
  F = cable_drag(cd, d, w, dF_dw, dF_dd);
  return true;
}

Vec3 StructuralModel::point_mass_drag_force(std::size_t k, Mat3* dF_dv) const {
  const Scene& s = scene_;
  const auto& pm = s.point_masses[k];
  return point_drag(0.5 * s.air.density * pm.drag_area, vel_.col(pm.node) - s.air.wind, dF_dv);
}

Status StructuralModel::discrete_step(const DiscreteStep& step, const Vec& u_b, const Vec& v, const Vec& a,
                                      JacobianCoeffs c, Vec* r, PatternMatrix* J, StepWorks* works) const {
  const double t_b = step.t_a + step.h, t_m = step.t_a + 0.5 * step.h;
  positions(step.t_a, *step.u_a, dg_xa_);
  dg_support_a_ = prescribed_;
  positions(t_b, u_b, dg_xb_);
  dg_support_velocity_ = (prescribed_ - dg_support_a_) / step.h;
  dg_um_ = 0.5 * (*step.u_a + u_b);
  DiscreteGradient dg;
  dg.c_b = c.c_u;
  dg.dissipation = step.dissipation;
  dg.works = works != nullptr;
  dg.t_a = step.t_a;
  dg.t_b = t_b;
  c.c_u *= 0.5;  // the midpoint terms: ∂u_m/∂u_b = ½
  Outputs out;
  out.dg = &dg;
  out.r = r;
  out.c = &c;
  out.J = J;
  out.e = works ? &dg_parts_ : nullptr;
  const Status status = assemble(t_m, dg_um_, v, a, out);
  if (works) {
    const Vec du = u_b - *step.u_a;
    works->ext = dg_parts_.f_ext.dot(du);
    works->drag = dg_parts_.f_drag.dot(du);
    works->damp = dg_parts_.f_damp.dot(du);
    works->act = dg.w_act;
  }
  return status;
}

Status StructuralModel::assemble(double t, const Vec& u, const Vec& v, const Vec& a,
                                 const Outputs& out) const {
  const Scene& s = scene_;
  const int n = n_dofs();
  positions(t, u, x_);
  if (out.dg) {  // the chord's midpoint, and the supports' mean velocity over the step
    x_ = 0.5 * (dg_xa_ + dg_xb_);
    if (!s.prescribed.empty()) prescribed_velocity_ = dg_support_velocity_;
  }
  // static_residual passes the model's own zero vector: the state is at rest, the moving supports
  // included (no drag or damping from their velocity); the next positions() refills it.
  if (&v == &at_rest_ && !s.prescribed.empty()) prescribed_velocity_.setZero();
  const double eta = s.damping.eta(t);
  const double lambda = s.damping.lambda;
  if (terms_.drag || lambda > 0) dofs_.scatter(v, vel_, &prescribed_velocity_);
  for (std::size_t k = 0; k < s.schedules.size(); ++k) schedule_values_[k] = s.schedules[k](t);
  const double lf = out.load_factor;
  for (std::size_t g = 0; g < s.pressure_groups.size(); ++g)
    pressure_values_[g] = lf * s.pressure_groups[g].pressure * s.pressure_groups[g].factor(t);

  // Mass, mass damping, gravity and nodal loads (no element loop: M is stored).
  if (out.r) {
    Vec& r = *out.r;
    if (eta != 0) {
      work_ = a + eta * v;
      mass_product(work_, r);
    } else if ((a.array() == 0.0).all()) {
      r.setZero(n);  // M 0, exactly (the central difference's a = 0: no pass over M)
    } else {
      mass_product(a, r);  // a + 0 v is a (and no pass over v)
    }
    if (eta != 0)  // η M_fp v_p of moving supports (their acceleration is 0)
      for (const SupportMass& sm : support_mass_) {
        const PrescribedMotion& p = s.prescribed[static_cast<std::size_t>(sm.moving)];
        r[sm.row] += eta * sm.m * prescribed_velocity_(p.component, p.node);
      }
    r -= lf * gravity_force_;
    for (const auto& f : s.nodal_loads) {
      const double scale = lf * (f.schedule >= 0 ? schedule_values_[f.schedule] : 1.0);
      for (int i = 0; i < 3; ++i)
        if (const int d = dofs_.dof(f.node, i); d >= 0) r[d] -= scale * f.force[i];
    }
  }
  if (out.J) {
    const double cm = out.c->c_a + out.c->c_v * eta;
    out.J->set_zero();
    auto Jv = out.J->values();
    const auto Mv = mass_.values();
    for (std::size_t k = 0; k < mass_slots_.size(); ++k) Jv[mass_slots_[k]] = cm * Mv[k];
  }
  if (out.e) {
    EnergyParts& e = *out.e;
    mass_energy_parts(v, eta, e);
    e.f_ext = lf * gravity_force_;
    for (const auto& f : s.nodal_loads) {
      const double scale = lf * (f.schedule >= 0 ? schedule_values_[f.schedule] : 1.0);
      for (int i = 0; i < 3; ++i)
        if (const int d = dofs_.dof(f.node, i); d >= 0) e.f_ext[d] += scale * f.force[i];
    }
    e.f_drag.setZero(n);
    e.strain_membrane = e.strain_cable = 0;
    e.cut_length.resize(static_cast<Eigen::Index>(s.cables.size()));
    e.dPi_dL0.resize(static_cast<Eigen::Index>(s.cables.size()));
  }

  Status status = Status::Ok;
  status = worst(status, assemble_membranes(tri_, v, out));
  status = worst(status, assemble_membranes(quad_, v, out));

  // Cables: tension-only force (Kelvin–Voigt damped for λ > 0, docs/formulation.md §6), drag.
  const bool cable_K = out.J && (out.c->c_u != 0 || (lambda > 0 && out.c->c_v != 0));
  CableVec R, damp, drag;
  CableMat K, Kv, Jd;
  // The forces alone of undamped, drag-free cables (a cable scene without air: its explicit
  // steps and Newton's residuals) in a loop of their own: the general loop's bookkeeping costs a
  // third more on a cable net (bench/bm_assembly.cpp, BM_CableNet*). The same sums in the same order.
  const bool forces_only = out.r && !out.J && !out.e && !out.dg && !(lambda > 0) && !terms_.drag;
  if (forces_only) {
    Vec& r = *out.r;
    for (std::size_t k = 0; k < s.cables.size(); ++k) {
      const auto& c = s.cables[k];
      const auto& prop = s.cable_properties[c.property];
      const double L0 = cut_length_now(c);
      cable_internal(x_.col(c.nodes[0]), x_.col(c.nodes[1]), prop.axial_stiffness, L0, R, nullptr,
                     prop.tension_only);
      add_local(r, cable_dofs_[k], R);
    }
  } else {
    for (std::size_t k = 0; k < s.cables.size(); ++k) {
      const auto& c = s.cables[k];
      const auto& prop = s.cable_properties[c.property];
      const auto& dofs = cable_dofs_[k];
      const double L0 = cut_length_now(c);
      const Vec3 x1 = x_.col(c.nodes[0]), x2 = x_.col(c.nodes[1]);
      CableResponse resp;
      bool carries_force = false;
      if (out.dg) {  // discrete gradient at L0(t_m), Kelvin–Voigt force at (x_m, v)
        const Vec3 x1a = dg_xa_.col(c.nodes[0]), x2a = dg_xa_.col(c.nodes[1]);
        const Vec3 x1b = dg_xb_.col(c.nodes[0]), x2b = dg_xb_.col(c.nodes[1]);
        cable_discrete_gradient(x1a, x2a, x1b, x2b, prop.axial_stiffness, L0, R, cable_K ? &K : nullptr,
                                prop.tension_only, out.dg->dissipation);
        carries_force = true;
        if (cable_K) K *= out.dg->c_b;
        if (out.dg->works) {
          if (c.schedule >= 0) {  // what the cut-length change puts in: Π(L0_b) − Π(L0_m) at x_b, …
            const TimeFunction& f = s.schedules[static_cast<std::size_t>(c.schedule)];
            const double L0a = c.cut_length * f(out.dg->t_a), L0b = c.cut_length * f(out.dg->t_b);
            CableVec Rw;
            auto Pi = [&](const Vec3& p, const Vec3& q, double L) {
              return cable_internal(p, q, prop.axial_stiffness, L, Rw, nullptr, prop.tension_only).energy;
            };
            out.dg->w_act += Pi(x1b, x2b, L0b) - Pi(x1b, x2b, L0) + Pi(x1a, x2a, L0) - Pi(x1a, x2a, L0a);
          }
          for (int k = 0; k < 6;
               ++k)  // R̄ at prescribed components times their motion (elastic: before damping)
            if (dofs[k] < 0) {
              const int node = c.nodes[k / 3], i = k % 3;
              out.dg->w_act += R[k] * (dg_xb_(i, node) - dg_xa_(i, node));
            }
        }
        if (lambda > 0) {
          CableVec R_total, R_el;
          CableMat Ku, Kel;
          cable_internal_damped(x1, x2, vel_.col(c.nodes[0]), vel_.col(c.nodes[1]), prop.axial_stiffness, L0,
                                lambda, R_total, damp, cable_K ? &Ku : nullptr, cable_K ? &Kv : nullptr,
                                out.J && out.c->load_stiffness, prop.tension_only);
          R += damp;
          if (cable_K) {
            cable_internal(x1, x2, prop.axial_stiffness, L0, R_el, &Kel, prop.tension_only);
            K.noalias() += out.c->c_u * (Ku - Kel) + out.c->c_v * Kv;
          }
          if (out.e) add_local(out.e->f_damp, dofs, damp);
        }
      } else if (lambda > 0) {
        const DampedCableResponse d =
            cable_internal_damped(x1, x2, vel_.col(c.nodes[0]), vel_.col(c.nodes[1]), prop.axial_stiffness,
                                  L0, lambda, R, damp, cable_K ? &K : nullptr, cable_K ? &Kv : nullptr,
                                  out.J && out.c->load_stiffness, prop.tension_only);
        resp = d.elastic;
        carries_force = d.carries_force;
        if (cable_K && carries_force) {
          K *= out.c->c_u;
          K.noalias() += out.c->c_v * Kv;
        }
      } else {
        resp = cable_internal(x1, x2, prop.axial_stiffness, L0, R, cable_K ? &K : nullptr, prop.tension_only);
        carries_force = resp.carries_force;
        if (cable_K) K *= out.c->c_u;
      }
      if (out.r) add_local(*out.r, dofs, R);
      if (cable_K && carries_force) out.J->scatter(cable_scatter_.slots(static_cast<int>(k)), K);
      if (out.e && !out.dg) {
        out.e->strain_cable += resp.energy;
        out.e->cut_length[k] = L0;
        out.e->dPi_dL0[k] = resp.dPi_dL0;
        if (lambda > 0) add_local(out.e->f_damp, dofs, damp);
      }
      if (terms_.drag && prop.drag_coefficient > 0 && prop.diameter > 0) {
        Mat3 dF_dw, dF_dd;
        Vec3 F;
        if (!cable_drag_force(k, L0, F, out.J ? &dF_dw : nullptr, out.J ? &dF_dd : nullptr)) {
          status = worst(status, Status::Recoverable);
          continue;
        }
        drag << 0.5 * F, 0.5 * F;
        if (out.r) add_local(*out.r, dofs, drag, -1.0);
        if (out.e) add_local(out.e->f_drag, dofs, drag);
        if (out.J) {
          // −∂(F/2)/∂v_j = −¼ ∂F/∂w for both nodes; −∂(F/2)/∂x_j = ∓½ ∂F/∂d (x₁: −, x₂: +).
          const Mat3 jv = -0.25 * out.c->c_v * dF_dw, ju = -0.5 * out.c->c_u * dF_dd;
          Jd << jv - ju, jv + ju, jv - ju, jv + ju;
          out.J->scatter(cable_scatter_.slots(static_cast<int>(k)), Jd);
        }
      }
    }
  }
  if (out.e && !out.dg) {  // the work of moving supports: ∂Π/∂u_p and u_p (EnergyLedger's W_act)
    EnergyParts& e = *out.e;
    e.support_displacement.resize(static_cast<Eigen::Index>(s.prescribed.size()));
    for (std::size_t k = 0; k < s.prescribed.size(); ++k)
      e.support_displacement[static_cast<Eigen::Index>(k)] =
          prescribed_(s.prescribed[k].component, s.prescribed[k].node);
    if (s.prescribed.empty())
      e.support_force.resize(0);
    else
      support_elastic_forces(e.cut_length, e.support_force);
  }

  // Follower pressure (docs/formulation.md §3) of the faces not taken in their element's pass.
  for (const auto& f : separate_faces_) {
    const double p = pressure_values_[f.group];
    if (p == 0) continue;
    if (f.corners == 3)
      assemble_pressure_face(tri_, f.local, p, out);
    else
      assemble_pressure_face(quad_, f.local, p, out);
  }

  // Point-mass drag.
  if (terms_.drag) {
    for (std::size_t k = 0; k < s.point_masses.size(); ++k) {
      const auto& pm = s.point_masses[k];
      if (pm.drag_area <= 0) continue;
      Mat3 dF_dv;
      const Vec3 F = point_mass_drag_force(k, out.J ? &dF_dv : nullptr);
      const auto& dofs = mass_dofs_[k];
      if (out.r) add_local(*out.r, dofs, F, -1.0);
      if (out.e) add_local(out.e->f_drag, dofs, F);
      if (out.J && out.c->c_v != 0)
        out.J->scatter(mass_scatter_.slots(static_cast<int>(k)), (-out.c->c_v) * dF_dv);
    }
  }

  if (out.r && !all_finite(out.r->data(), out.r->size())) status = worst(status, Status::Recoverable);
  if (out.J && !all_finite(out.J->values().data(), static_cast<Eigen::Index>(out.J->values().size())))
    status = worst(status, Status::Recoverable);
  return status;
}

namespace {

/// The nodal values (positions or velocities) of elements e (lane 0) and e + 1 (lane 1) of `set`.
template <int NN, class Set>
std::array<std::array<Lanes, 3>, NN> pack_pair(const Set& set, std::size_t e, const Eigen::Matrix3Xd& nodal) {
  std::array<std::array<Lanes, 3>, NN> lanes;
  for (int N = 0; N < NN; ++N) {
    const double *a = nodal.col(set.nodes[e][N]).data(), *b = nodal.col(set.nodes[e + 1][N]).data();
    for (int i = 0; i < 3; ++i) lanes[N][i] = Lanes{a[i], b[i]};
  }
  return lanes;
}

/// Each lane's face pressure p, and whether it is loaded: in a pressure group, at p ≠ 0 (the test of
/// the scalar pass's add_pressure).
template <class Set>
void pair_pressure(const Set& set, std::size_t e, const Vec& pressure_values, Lanes& p, LaneMask& loaded) {
  p = Lanes{0.0, 0.0};
  loaded = LaneMask{0, 0};
  for (int k = 0; k < 2; ++k)
    if (const int g = set.pressure_group[e + k]; g >= 0 && pressure_values[g] != 0)
      p[k] = pressure_values[g], loaded[k] = -1;
}

/// out[dofs[j]] += lane k of `lanes` for the unconstrained local DOFs (add_local for one lane).
template <std::size_t M, class Dofs>
void add_lane(Vec& out, const Dofs& dofs, const std::array<Lanes, M>& lanes, int k) {
  double* const o = out.data();
  for (std::size_t j = 0; j < M; ++j)
    if (dofs[j] >= 0) o[dofs[j]] += lanes[j][k];
}

/// One pair of a MembraneSet's two-lane residual (membrane_lanes.hpp), elements e and e + 1: positions
/// (and velocities with kDamped) packed, the kernel, then each element's R − F added into r, e before
/// e + 1, as the scalar pass adds them, and with kEnergy its pressure force into f_ext, its strain
/// energy and its Kelvin–Voigt force into f_damp.
template <int NN, bool kEnergy, bool kTensionField, bool kDamped, class Set>
void lane_pair_pass(const Set& set, std::size_t e, const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& vel,
                    const Vec& pressure_values, double lambda, Vec& r_vec, EnergyParts* parts) {
  const auto xl = pack_pair<NN>(set, e, x);
  Lanes p;
  LaneMask loaded;
  pair_pressure(set, e, pressure_values, p, loaded);
  std::array<Lanes, 3 * NN> R, F, R_damp;
  Lanes W;
  LaneDamping<NN> damping;
  std::array<std::array<Lanes, 3>, NN> vl;
  if constexpr (kDamped) {
    vl = pack_pair<NN>(set, e, vel);
    damping = {&vl, lambda, &R_damp};
  }
  membrane_lanes_residual<NN, kEnergy, kTensionField, kDamped>(
      set.lane_rule, set.lane_pairs[static_cast<std::size_t>(set.lane_pair[e])], xl, p, loaded, R, F, &W,
      damping);
  for (int k = 0; k < 2; ++k) {
    const auto& dofs = set.dofs[e + k];
    add_lane(r_vec, dofs, R, k);
    if constexpr (kEnergy) {
      if (loaded[k]) add_lane(parts->f_ext, dofs, F, k);
      parts->strain_membrane += W[k];
      if constexpr (kDamped) add_lane(parts->f_damp, dofs, R_damp, k);
    }
  }
}

/// Elements e and e + 1 of `set` (a lane pair) with their tangent, without Kelvin–Voigt damping:
/// membrane_lanes_tangent's R − F added to r (if asked) and c_u (K_int − K_p) scattered into J,
/// element by element in the scalar pass's order.
template <int NN, typename Set>
void lane_pair_tangent_pass(const Set& set, std::size_t e, const Eigen::Matrix3Xd& x,
                            const Vec& pressure_values, double c_u, bool load_stiffness, Vec* r_vec,
                            PatternMatrix& J) {
  const auto xl = pack_pair<NN>(set, e, x);
  Lanes p;
  LaneMask loaded;
  pair_pressure(set, e, pressure_values, p, loaded);
  std::array<Lanes, 3 * NN> R, F;
  std::array<Lanes, 9 * NN * NN> K;
  membrane_lanes_tangent<NN>(set.lane_rule, set.lane_pairs[static_cast<std::size_t>(set.lane_pair[e])],
                             {set.material[e], set.material[e + 1]}, xl, p, loaded, c_u, load_stiffness, R, F,
                             K);
  constexpr int n = 3 * NN;
  double* const values = J.values().data();
  for (int k = 0; k < 2; ++k) {
    const auto& dofs = set.dofs[e + k];
    if (r_vec) add_lane(*r_vec, dofs, R, k);
    // PatternMatrix::scatter of lane k (its slots row by row; 1.0 · K_ij = K_ij).
    const auto slots = set.scatter.slots(static_cast<int>(e + k));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (const int s = slots[static_cast<std::size_t>(i * n + j)]; s >= 0)
          values[s] += K[static_cast<std::size_t>(i + n * j)][k];
  }
}

}  // namespace

template <int NN>
void StructuralModel::pair_lanes(MembraneSet<NN>& set) {
  set.lane_pairs.clear();
  set.lane_pair.assign(set.geometry.size(), -1);
  if (set.geometry.empty()) return;
  set.lane_rule = MembraneLaneRule<NN>::of(set.geometry[0]);
  for (std::size_t e = 0; e + 1 < set.geometry.size(); ++e) {
    if (!set.lane_rule.matches(set.geometry[e]) || !set.lane_rule.matches(set.geometry[e + 1])) continue;
    auto pair = MembraneLanePair<NN>::of(set.geometry[e], *set.material[e], set.geometry[e + 1],
                                         *set.material[e + 1]);
    if (!pair) continue;
    set.lane_pair[e] = static_cast<int>(set.lane_pairs.size());
    set.lane_pairs.push_back(*pair);
    ++e;
  }
}

template <int NN>
Status StructuralModel::assemble_membranes(const MembraneSet<NN>& set, const Vec& v,
                                           const Outputs& out) const {
  if (set.geometry.empty()) return Status::Ok;
  (void)v;
  const double lambda = scene_.damping.lambda;
  const bool need_K = out.J && (out.c->c_u != 0 || (lambda > 0 && out.c->c_v != 0));
  const bool pressure_K = out.J && out.c->c_u != 0 && out.c->load_stiffness;  // implies need_K
  MembraneVec<NN> R, damp, ve, F;
  MembraneMat<NN> K, Kv, Kp;
  // The follower pressure on the element's face (docs/formulation.md §3), at the same positions:
  // R − F and K − c_u K_p, added and scattered once with the element's own force and tangent.
  auto add_pressure = [&](std::size_t e, const std::array<Vec3, NN>& x) {
    const int g = set.pressure_group[e];
    if (g < 0) return;
    const double p = pressure_values_[g];
    if (p == 0) return;
    membrane_pressure<NN>(set.geometry[e], p, x, F, pressure_K ? &Kp : nullptr);
    R -= F;
    if (pressure_K) K.noalias() -= out.c->c_u * Kp;
    if (out.e) add_local(out.e->f_ext, set.dofs[e], F);
  };
  // The residual (and its energy parts) without a tangent, with or without Kelvin–Voigt damping:
  // pairs of St Venant–Kirchhoff or tension-field elements in two lanes, each lane the scalar
  // kernels' result bit for bit (membrane_lanes.hpp).
  const bool lanes = membrane_lanes_ && out.r && !out.J && !out.dg && !set.lane_pairs.empty();
  // The eight kernels (energy parts or not, law kind, Kelvin–Voigt or not), chosen per pair.
  using PairPass = void (*)(const MembraneSet<NN>&, std::size_t, const Eigen::Matrix3Xd&,
                            const Eigen::Matrix3Xd&, const Vec&, double, Vec&, EnergyParts*);
  const bool damped = lambda > 0;
  using Set = MembraneSet<NN>;
  const PairPass svk_pass = out.e ? (damped ? lane_pair_pass<NN, true, false, true, Set>
                                            : lane_pair_pass<NN, true, false, false, Set>)
                                  : (damped ? lane_pair_pass<NN, false, false, true, Set>
                                            : lane_pair_pass<NN, false, false, false, Set>);
  const PairPass tf_pass =
      out.e
          ? (damped ? lane_pair_pass<NN, true, true, true, Set> : lane_pair_pass<NN, true, true, false, Set>)
          : (damped ? lane_pair_pass<NN, false, true, true, Set>
                    : lane_pair_pass<NN, false, true, false, Set>);
  // With the tangent (no Kelvin–Voigt damping, no discrete gradient, no energy parts): the same
  // pairs, each lane the scalar pass's R − F and c_u (K − K_p) bit for bit (membrane_lanes_tangent).
  const bool tangent_lanes =
      membrane_lanes_ && need_K && !out.dg && !out.e && lambda == 0 && !set.lane_pairs.empty();
  for (std::size_t e = 0; e < set.geometry.size(); ++e) {
    if (tangent_lanes && set.lane_pair[e] >= 0) {
      lane_pair_tangent_pass<NN>(set, e, x_, pressure_values_, out.c->c_u, pressure_K, out.r, *out.J);
      ++lane_pair_passes_[1];
      ++e;
      continue;
    }
    if (lanes && set.lane_pair[e] >= 0) {
      const bool tf = set.lane_pairs[static_cast<std::size_t>(set.lane_pair[e])].tension_field;
      (tf ? tf_pass : svk_pass)(set, e, x_, vel_, pressure_values_, lambda, *out.r, out.e);
      ++lane_pair_passes_[0];
      ++e;
      continue;
    }
    const auto x = gather_nodes<NN>(x_, set.nodes[e]);
    double energy = 0;
    if (out.dg) {  // discrete gradient between the step's ends, Kelvin–Voigt force at (x_m, v)
      const auto xa = gather_nodes<NN>(dg_xa_, set.nodes[e]), xb = gather_nodes<NN>(dg_xb_, set.nodes[e]);
      membrane_discrete_gradient<NN>(set.geometry[e], *set.material[e], xa, xb, R, need_K ? &K : nullptr,
                                     out.dg->dissipation);
      if (need_K) K *= out.dg->c_b;
      if (out.dg->works)  // R̄ at prescribed components times their motion (elastic: before damping)
        for (int k = 0; k < 3 * NN; ++k)
          if (set.dofs[e][k] < 0) out.dg->w_act += R[k] * (xb[k / 3][k % 3] - xa[k / 3][k % 3]);
      if (lambda > 0) {
        for (int N = 0; N < NN; ++N) ve.template segment<3>(3 * N) = vel_.col(set.nodes[e][N]);
        MembraneVec<NN> R_total, R_el;
        MembraneMat<NN> Ku, Kel;
        membrane_internal_damped<NN>(set.geometry[e], *set.material[e], x, ve, lambda, R_total, damp,
                                     need_K ? &Ku : nullptr, need_K ? &Kv : nullptr,
                                     out.J && out.c->load_stiffness);
        R += damp;
        if (need_K) {
          membrane_internal<NN>(set.geometry[e], *set.material[e], x, R_el, &Kel);
          K.noalias() += out.c->c_u * (Ku - Kel) + out.c->c_v * Kv;
        }
        if (out.e) add_local(out.e->f_damp, set.dofs[e], damp);
      }
      add_pressure(e, x);
      if (out.r) add_local(*out.r, set.dofs[e], R);
      if (need_K) out.J->scatter(set.scatter.slots(static_cast<int>(e)), K);
      continue;
    }
    if (lambda > 0) {  // Kelvin–Voigt (docs/formulation.md §6)
      for (int N = 0; N < NN; ++N) ve.template segment<3>(3 * N) = vel_.col(set.nodes[e][N]);
      energy = membrane_internal_damped<NN>(set.geometry[e], *set.material[e], x, ve, lambda, R, damp,
                                            need_K ? &K : nullptr, need_K ? &Kv : nullptr,
                                            out.J && out.c->load_stiffness);
      if (need_K) {
        K *= out.c->c_u;
        K.noalias() += out.c->c_v * Kv;
      }
    } else {
      energy = membrane_internal<NN>(set.geometry[e], *set.material[e], x, R, need_K ? &K : nullptr);
      if (need_K) K *= out.c->c_u;
    }
    add_pressure(e, x);
    if (out.r) add_local(*out.r, set.dofs[e], R);
    if (need_K) out.J->scatter(set.scatter.slots(static_cast<int>(e)), K);
    if (out.e) {
      out.e->strain_membrane += energy;
      if (lambda > 0) add_local(out.e->f_damp, set.dofs[e], damp);
    }
  }
  return Status::Ok;
}

template <int NN>
void StructuralModel::assemble_pressure_face(const MembraneSet<NN>& set, int local, double p,
                                             const Outputs& out) const {
  const auto x = gather_nodes<NN>(x_, set.nodes[local]);
  MembraneVec<NN> F;
  MembraneMat<NN> Kp;
  const bool want_K = out.J && out.c->c_u != 0 && out.c->load_stiffness;
  membrane_pressure<NN>(set.geometry[local], p, x, F, want_K ? &Kp : nullptr);
  if (out.r) add_local(*out.r, set.dofs[local], F, -1.0);
  if (out.e) add_local(out.e->f_ext, set.dofs[local], F);
  if (want_K) out.J->scatter(set.scatter.slots(local), Kp, -out.c->c_u);
}

}  // namespace para
