#pragma once
/// Maps nodal displacement components to unknowns (docs/formulation.md §1): fixed nodes and
/// symmetry-plane components are removed from u; a removed component keeps a prescribed
/// displacement (zero unless given).
#include <array>
#include <vector>

#include "para/types.hpp"

namespace para {

class DofMap {
 public:
  DofMap() = default;
  /// fixed[N][i] removes component i of node N. `fixed` may be empty (everything free).
  DofMap(int n_nodes, const std::vector<std::array<bool, 3>>& fixed);

  int n_nodes() const { return n_nodes_; }
  int n_dofs() const { return n_dofs_; }
  /// Unknown index of component i of node N, or -1 if constrained.
  int dof(int node, int component) const { return dof_[3 * node + component]; }
  /// The 3 entries (x, y, z) of node N.
  std::array<int, 3> node_dofs(int node) const { return {dof(node, 0), dof(node, 1), dof(node, 2)}; }
  /// Node and component of a free DOF.
  std::array<int, 2> owner(int dof_index) const { return {owner_[dof_index] / 3, owner_[dof_index] % 3}; }

  /// nodal (3 × n_nodes, column per node) ← free vector, constrained entries from `prescribed`
  /// (same shape; zero if empty).
  void scatter(const Vec& free, Eigen::Matrix3Xd& nodal, const Eigen::Matrix3Xd* prescribed = nullptr) const;
  /// nodal = base + the scatter above, in one pass (positions x = X + u from the reference X).
  void scatter_onto(const Eigen::Matrix3Xd& base, const Vec& free, Eigen::Matrix3Xd& nodal,
                    const Eigen::Matrix3Xd* prescribed = nullptr) const;
  /// free ← nodal values of the free components.
  void gather(const Eigen::Matrix3Xd& nodal, Vec& free) const;

 private:
  int n_nodes_ = 0, n_dofs_ = 0;
  /// Free components k = begin … end−1 (3N+i) hold the unknowns first_dof … in order: scatter and
  /// scatter_onto copy and add them as contiguous blocks (no branch per entry), then the constrained.
  struct FreeRun {
    int begin, end, first_dof;
  };
  std::vector<int> dof_;          ///< 3 per node
  std::vector<int> owner_;        ///< 3N+i per free DOF
  std::vector<FreeRun> runs_;     ///< the free components, maximal runs of consecutive unknowns
  std::vector<int> constrained_;  ///< 3N+i per constrained component
};

}  // namespace para
