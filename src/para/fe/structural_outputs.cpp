#include "para/fe/structural_outputs.hpp"

#include <algorithm>
#include <cmath>

namespace para {

std::vector<std::array<int, 2>> cable_line_ends(const Scene& scene, const CableGroup& group) {
  const std::size_t n_nodes = scene.nodes.size();
  // A node breaks a chain unless exactly two cable elements of the scene meet there and it
  // carries no membrane or point mass.
  std::vector<int> cable_degree(n_nodes, 0);
  std::vector<char> attached(n_nodes, 0);
  for (const auto& c : scene.cables) ++cable_degree[c.nodes[0]], ++cable_degree[c.nodes[1]];
  for (const auto& m : scene.membranes)
    for (const int N : m.nodes) attached[N] = 1;
  for (const auto& pm : scene.point_masses) attached[pm.node] = 1;
  auto interior = [&](int node) { return cable_degree[node] == 2 && !attached[node]; };
  // The group's elements at each node.
  std::vector<std::vector<int>> at(n_nodes);
  for (const int k : group.cables)
    for (const int N : scene.cables[k].nodes) at[N].push_back(k);
  std::vector<char> member(scene.cables.size(), 0), done(scene.cables.size(), 0);
  for (const int k : group.cables) member[k] = 1;
  // The next element of the chain across `node` from element k, or -1 at a break.
  auto across = [&](int k, int node) {
    if (!interior(node) || at[node].size() != 2) return -1;
    return at[node][0] == k ? at[node][1] : at[node][0];
  };
  std::vector<std::array<int, 2>> lines;
  std::vector<int> sorted = group.cables;
  std::sort(sorted.begin(), sorted.end());
  for (const int k : sorted) {
    if (done[k]) continue;
    // Walk both ways from k to the chain's ends.
    std::array<int, 2> end{k, k};
    bool closed = false;
    done[k] = 1;
    for (int side = 0; side < 2 && !closed; ++side) {
      int cur = k, node = scene.cables[k].nodes[side];
      for (int next = across(cur, node); next >= 0; next = across(cur, node)) {
        if (next == k) {
          closed = true;
          break;
        }
        done[next] = 1;
        node =
            scene.cables[next].nodes[0] == node ? scene.cables[next].nodes[1] : scene.cables[next].nodes[0];
        cur = next;
      }
      end[side] = cur;
    }
    if (closed) continue;
    lines.push_back({std::min(end[0], end[1]), std::max(end[0], end[1])});
  }
  std::sort(lines.begin(), lines.end());
  return lines;
}

MembraneState membrane_state(double sigma1, double sigma2) {
  const double zero = 1e-9 * (std::abs(sigma1) + std::abs(sigma2));
  if (sigma1 <= zero) return MembraneState::slack;
  if (sigma2 <= zero) return MembraneState::wrinkled;
  return MembraneState::taut;
}

StructuralOutputs::StructuralOutputs(const StructuralModel& model) : model_(model) {
  const Scene& s = model.scene();
  tension_.setZero(static_cast<Eigen::Index>(s.cables.size()));
  for (const auto& g : s.cable_groups) {
    Group out;
    out.name = g.name;
    out.cables = g.cables;
    out.is_line = g.is_line;
    if (g.is_line) out.line_ends = cable_line_ends(s, g);
    out.end_tension.assign(2 * out.line_ends.size(), 0.0);
    groups_.push_back(std::move(out));
  }
  membranes_.resize(s.membranes.size());
  states_.assign(s.membranes.size(), static_cast<int>(MembraneState::slack));
  for (int N = 0; N < model.n_nodes(); ++N)
    for (int i = 0; i < 3; ++i)
      if (model.dofs().dof(N, i) < 0) {
        support_nodes_.push_back(N);
        break;
      }
  all_reactions_.setZero(3, model.n_nodes());
  reactions_.setZero(3, static_cast<Eigen::Index>(support_nodes_.size()));
}

void StructuralOutputs::evaluate_cables(const State& s) {
  model_.cable_axial_forces(s.t, s.u, tension_);
  for (auto& g : groups_) {
    g.max_tension = 0;
    for (const int k : g.cables) g.max_tension = std::max(g.max_tension, tension_[k]);
    for (std::size_t l = 0; l < g.line_ends.size(); ++l)
      for (int j = 0; j < 2; ++j) g.end_tension[2 * l + j] = tension_[g.line_ends[l][j]];
    if (g.max_tension > g.peak_tension) g.peak_tension = g.max_tension, g.peak_time = s.t;
  }
}

void StructuralOutputs::evaluate_membranes(const State& s) {
  model_.membrane_stress_states(s.t, s.u, membranes_);
  const auto& area = model_.membrane_reference_areas();
  double by_state[3] = {0, 0, 0}, total = 0;
  for (std::size_t e = 0; e < membranes_.size(); ++e) {
    // The law's own state where it has one (the tension field), else from the stresses.
    const int st = membranes_[e].law_state >= 0
                       ? membranes_[e].law_state
                       : static_cast<int>(membrane_state(membranes_[e].stress[0], membranes_[e].stress[1]));
    states_[e] = st;
    by_state[st] += area[e];
    total += area[e];
  }
  for (int k = 0; k < 3; ++k) fractions_[k] = total > 0 ? by_state[k] / total : 0.0;
}

void StructuralOutputs::evaluate_reactions(const State& s) {
  model_.support_reactions(s.t, s.u, s.v, s.a, all_reactions_);
  reaction_sum_.setZero();
  for (std::size_t k = 0; k < support_nodes_.size(); ++k) {
    reactions_.col(static_cast<Eigen::Index>(k)) = all_reactions_.col(support_nodes_[k]);
    reaction_sum_ += reactions_.col(static_cast<Eigen::Index>(k));
  }
}

}  // namespace para
