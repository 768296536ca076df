#include "para/fe/dof_map.hpp"

#include <algorithm>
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
  for (int k = 0; k < 3 * n_nodes; ++k) {
    const int d = dof_[k];
    if (d < 0)
      constrained_.push_back(k);
    else if (!runs_.empty() && runs_.back().end == k && dof_[k - 1] == d - 1)
      ++runs_.back().end;
    else
      runs_.push_back({k, k + 1, d});
  }
}

void DofMap::scatter(const Vec& free, Eigen::Matrix3Xd& nodal, const Eigen::Matrix3Xd* prescribed) const {
  nodal.resize(3, n_nodes_);
  double* out = nodal.data();
  for (const FreeRun& run : runs_)
    std::copy(free.data() + run.first_dof, free.data() + run.first_dof + (run.end - run.begin),
              out + run.begin);
  for (const int k : constrained_) out[k] = prescribed ? prescribed->data()[k] : 0.0;
}

void DofMap::scatter_onto(const Eigen::Matrix3Xd& base, const Vec& free, Eigen::Matrix3Xd& nodal,
                          const Eigen::Matrix3Xd* prescribed) const {
  nodal.resize(3, n_nodes_);
  double* out = nodal.data();
  const double* X = base.data();
  for (const FreeRun& run : runs_) {
    const double* u = free.data() + run.first_dof;
    const int length = run.end - run.begin;
    for (int i = 0; i < length; ++i) out[run.begin + i] = X[run.begin + i] + u[i];
  }
  for (const int k : constrained_) out[k] = X[k] + (prescribed ? prescribed->data()[k] : 0.0);
}

void DofMap::gather(const Eigen::Matrix3Xd& nodal, Vec& free) const {
  free.resize(n_dofs_);
  for (int d = 0; d < n_dofs_; ++d) free[d] = nodal.data()[owner_[d]];
}

}  // namespace para
