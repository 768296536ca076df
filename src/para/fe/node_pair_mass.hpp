#pragma once
/// A mass matrix of the form M = m ⊗ I₃ — each pair of nodes coupled by one m_IJ times the 3 × 3
/// identity, as the consistent membrane and cable masses and the point masses are
/// (docs/formulation.md §2, §4, §5) — stored per pair of nodes: a third of the per-DOF entries and
/// of their index reads (docs/performance.md §5).
#include <optional>
#include <vector>

#include "para/fe/dof_map.hpp"
#include "para/sparse/sparsity.hpp"
#include "para/types.hpp"

namespace para {

class NodePairMass {
 public:
  /// The node-pair form of M (on a pattern over `dofs`' unknowns, its columns read as rows as
  /// PatternMatrix::multiply_symmetric reads them), or nothing if M is not exactly m ⊗ I₃ on the
  /// free components: a coupling of two components, an m_IJ that differs between components, or
  /// a pair coupled in one component and not in another where both are free. Keeps a pointer to
  /// `dofs`, which must outlive the result.
  static std::optional<NodePairMass> from(const PatternMatrix& M, const DofMap& dofs);
  static std::optional<NodePairMass> from(const PatternMatrix& M, DofMap&& dofs) = delete;

  /// y = M x, bit for bit PatternMatrix::multiply_symmetric of the per-DOF M for finite x in the
  /// portable build (PARA_NATIVE's FMA contraction may fuse the two loops differently; a NaN
  /// reaches the same entries): per free component the same products m_IJ x_J in the same order
  /// (ascending J: the unknowns are numbered node by node), each sum from +0. A constrained
  /// component of J enters as the product m_IJ · (+0) = ±0, which leaves such a sum unchanged
  /// (it is never −0). A diagonal M: 0 + m x, the one-product sum. Uses a scratch vector: not for
  /// concurrent calls.
  void multiply(const Vec& x, Vec& y) const;

  int pairs() const { return static_cast<int>(node_.size()); }

 private:
  NodePairMass() = default;
  const DofMap* dofs_ = nullptr;
  std::vector<int> ptr_;            ///< node I's pairs: [ptr_[I], ptr_[I + 1])
  std::vector<int> node_;           ///< J, ascending within I
  std::vector<double> m_;           ///< m_IJ (kg)
  Vec diagonal_;                    ///< M's diagonal per DOF if M is diagonal (else empty)
  mutable Eigen::Matrix3Xd nodal_;  ///< x per node, +0 on constrained components (sized at set-up)
};

}  // namespace para
