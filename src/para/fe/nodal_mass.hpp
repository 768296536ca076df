#pragma once
/// A mass matrix of the form M = m ⊗ I₃ — each pair of nodes coupled by one m_IJ times the 3 × 3
/// identity, as the consistent membrane and cable masses and the point masses are
/// (docs/formulation.md §2, §4) — stored per pair of nodes: a third of the DOF-level entries and
/// of their index reads (docs/performance.md §5).
#include <optional>
#include <vector>

#include "para/fe/dof_map.hpp"
#include "para/sparse/sparsity.hpp"
#include "para/types.hpp"

namespace para {

class NodalMass {
 public:
  /// The node-pair form of M (symmetric, on a pattern over `dofs`' unknowns), or nothing if M is
  /// not exactly m ⊗ I₃ on the free components: a coupling of two components, an m_IJ that
  /// differs between components, or a pair coupled in one component and not in another where
  /// both are free.
  static std::optional<NodalMass> from(const PatternMatrix& M, const DofMap& dofs);

  /// y = M x, bit for bit PatternMatrix::multiply_symmetric of the DOF-level M: per free
  /// component the same products m_IJ x_J in the same order (ascending J: the unknowns are
  /// numbered node by node), each sum from +0. A constrained component of J enters as the
  /// product m_IJ · (+0) = ±0, which leaves such a sum unchanged (it is never −0).
  void multiply(const Vec& x, Vec& y) const;

  int pairs() const { return static_cast<int>(node_.size()); }

 private:
  const DofMap* dofs_ = nullptr;
  std::vector<int> ptr_;            ///< node I's pairs: [ptr_[I], ptr_[I + 1])
  std::vector<int> node_;           ///< J, ascending within I
  std::vector<double> m_;           ///< m_IJ (kg)
  Vec diagonal_;                    ///< M's diagonal per DOF if M is diagonal (else empty)
  mutable Eigen::Matrix3Xd nodal_;  ///< x per node, +0 on constrained components
};

}  // namespace para
