#include "para/fe/node_pair_mass.hpp"

#include <cstring>
#include <map>

namespace para {

std::optional<NodePairMass> NodePairMass::from(const PatternMatrix& M, const DofMap& dofs) {
  const SparsityPattern& p = M.pattern();
  if (p.n() != dofs.n_dofs()) return std::nullopt;
  const auto cp = p.col_ptr();
  const auto ri = p.row_idx();
  const auto values = M.values();
  NodePairMass nm;
  nm.dofs_ = &dofs;
  std::vector<std::vector<std::pair<int, double>>> rows(static_cast<std::size_t>(dofs.n_nodes()));
  for (int I = 0; I < dofs.n_nodes(); ++I) {
    // The union over I's free components of its coupled nodes, each with its one m_IJ.
    std::map<int, double> row;
    for (int c = 0; c < 3; ++c) {
      const int d = dofs.dof(I, c);
      if (d < 0) continue;
      int previous = -1;
      for (int k = cp[d]; k < cp[d + 1]; ++k) {
        const auto [J, cj] = dofs.owner(ri[k]);
        if (cj != c || J <= previous) return std::nullopt;  // another component, or out of node order
        previous = J;
        const auto [it, inserted] = row.emplace(J, values[static_cast<std::size_t>(k)]);
        if (!inserted && it->second != values[static_cast<std::size_t>(k)]) return std::nullopt;
      }
    }
    // Every free component of I coupled to every free component of each J in the union.
    for (int c = 0; c < 3; ++c) {
      const int d = dofs.dof(I, c);
      if (d < 0) continue;
      int expected = 0;
      for (const auto& [J, m] : row) expected += dofs.dof(J, c) >= 0 ? 1 : 0;
      if (expected != cp[d + 1] - cp[d]) return std::nullopt;
    }
    rows[static_cast<std::size_t>(I)].assign(row.begin(), row.end());
  }
  nm.ptr_.push_back(0);
  for (const auto& row : rows) {
    for (const auto& [J, m] : row) {
      nm.node_.push_back(J);
      nm.m_.push_back(m);
    }
    nm.ptr_.push_back(static_cast<int>(nm.node_.size()));
  }
  // A diagonal M (lumped, or cables with lumped mass and point masses): per DOF, no gather.
  bool diagonal = true;
  for (int d = 0; d < p.n() && diagonal; ++d) diagonal = cp[d + 1] - cp[d] == 1 && ri[cp[d]] == d;
  if (diagonal) {
    nm.diagonal_.resize(p.n());
    for (int d = 0; d < p.n(); ++d) nm.diagonal_[d] = values[static_cast<std::size_t>(cp[d])];
  }
  nm.nodal_.resize(3, dofs.n_nodes());
  return nm;
}

void NodePairMass::multiply(const Vec& x, Vec& y) const {
  if (diagonal_.size() > 0) {  // 0 + m x: the sum of one product from +0, as per DOF
    y = 0.0 + (diagonal_.array() * x.array());
    return;
  }
  const DofMap& dofs = *dofs_;
  dofs.scatter(x, nodal_);
  y.resize(dofs.n_dofs());
  const double* const w = nodal_.data();
  double* const out = y.data();
  // x and y of one node's sums in one SSE2 register: two lanes, each the scalar's IEEE operations.
  using Pair = double __attribute__((vector_size(16)));
  for (int I = 0; I < dofs.n_nodes(); ++I) {
    Pair s01 = {0.0, 0.0};
    double s2 = 0.0;
    for (int k = ptr_[static_cast<std::size_t>(I)]; k < ptr_[static_cast<std::size_t>(I) + 1]; ++k) {
      const double m = m_[static_cast<std::size_t>(k)];
      const double* const wJ = w + 3 * static_cast<std::ptrdiff_t>(node_[static_cast<std::size_t>(k)]);
      Pair w01;
      std::memcpy(&w01, wJ, sizeof w01);
      s01 += m * w01;
      s2 += m * wJ[2];
    }
    if (const int d = dofs.dof(I, 0); d >= 0) out[d] = s01[0];
    if (const int d = dofs.dof(I, 1); d >= 0) out[d] = s01[1];
    if (const int d = dofs.dof(I, 2); d >= 0) out[d] = s2;
  }
}

}  // namespace para
