#include "para/fe/dof_map.hpp"

#include <stdexcept>

namespace para {

DofMap::DofMap(int n_nodes, const std::vector<std::array<bool, 3>>& fixed)
    : n_nodes_(n_nodes), dof_(3 * static_cast<std::size_t>(n_nodes), -1) {
  if (!fixed.empty() && static_cast<int>(fixed.size()) != n_nodes)
    throw std::invalid_argument("DofMap: fixed flags must be given for every node or none");
  for (int N = 0; N < n_nodes; ++N)
    for (int i = 0; i < 3; ++i)
      if (fixed.empty() || !fixed[N][i]) {
        dof_[3 * N + i] = n_dofs_++;
        owner_.push_back(3 * N + i);
      }
}

void DofMap::scatter(const Vec& free, Eigen::Matrix3Xd& nodal, const Eigen::Matrix3Xd* prescribed) const {
  nodal.resize(3, n_nodes_);
  for (int k = 0; k < 3 * n_nodes_; ++k) {
    const int d = dof_[k];
    nodal.data()[k] = d >= 0 ? free[d] : (prescribed ? prescribed->data()[k] : 0.0);
  }
}

void DofMap::scatter_onto(const Eigen::Matrix3Xd& base, const Vec& free, Eigen::Matrix3Xd& nodal,
                          const Eigen::Matrix3Xd* prescribed) const {
  nodal.resize(3, n_nodes_);
  for (int k = 0; k < 3 * n_nodes_; ++k) {
    const int d = dof_[k];
    nodal.data()[k] = base.data()[k] + (d >= 0 ? free[d] : (prescribed ? prescribed->data()[k] : 0.0));
  }
}

void DofMap::gather(const Eigen::Matrix3Xd& nodal, Vec& free) const {
  free.resize(n_dofs_);
  for (int d = 0; d < n_dofs_; ++d) free[d] = nodal.data()[owner_[d]];
}

}  // namespace para
