#include "para/sparse/sparsity.hpp"

#include <algorithm>
#include <atomic>
#include <stdexcept>

namespace para {

/// The next SparsityPattern::identity(): 1, 2, … (0 is the default-constructed empty pattern).
std::uint64_t SparsityPattern::new_identity() noexcept {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

SparsityPattern SparsityPattern::from_elements(int n_dofs, const std::vector<ElementDofs>& element_dofs) {
  // Collect the (row) lists per column, then sort and unique: done once at set-up.
  std::vector<std::vector<int>> cols(n_dofs);
  for (int i = 0; i < n_dofs; ++i) cols[i].push_back(i);
  for (const auto& dofs : element_dofs)
    for (int c : dofs) {
      if (c < 0) continue;
      if (c >= n_dofs) throw std::out_of_range("SparsityPattern: DOF index out of range");
      for (int r : dofs)
        if (r >= 0) cols[c].push_back(r);
    }
  SparsityPattern p;
  p.n_ = n_dofs;
  p.col_ptr_.assign(n_dofs + 1, 0);
  for (int c = 0; c < n_dofs; ++c) {
    auto& col = cols[c];
    std::sort(col.begin(), col.end());
    col.erase(std::unique(col.begin(), col.end()), col.end());
    p.col_ptr_[c + 1] = p.col_ptr_[c] + static_cast<int>(col.size());
  }
  p.row_idx_.reserve(p.col_ptr_[n_dofs]);
  for (const auto& col : cols) p.row_idx_.insert(p.row_idx_.end(), col.begin(), col.end());
  p.identity_ = new_identity();
  return p;
}

SparsityPattern SparsityPattern::nonzeros_of(const PatternMatrix& A, std::vector<int>* slots) {
  const SparsityPattern& a = A.pattern();
  const auto v = A.values();
  SparsityPattern p;
  p.n_ = a.n_;
  p.col_ptr_.assign(a.n_ + 1, 0);
  if (slots) slots->clear();
  for (int c = 0; c < a.n_; ++c) {
    for (int k = a.col_ptr_[c]; k < a.col_ptr_[c + 1]; ++k) {
      if (v[k] == 0.0 && a.row_idx_[k] != c) continue;
      p.row_idx_.push_back(a.row_idx_[k]);
      if (slots) slots->push_back(k);
    }
    p.col_ptr_[c + 1] = static_cast<int>(p.row_idx_.size());
  }
  p.identity_ = new_identity();
  return p;
}

int SparsityPattern::slot(int row, int col) const {
  if (row < 0 || col < 0 || row >= n_ || col >= n_) return -1;
  const auto first = row_idx_.begin() + col_ptr_[col];
  const auto last = row_idx_.begin() + col_ptr_[col + 1];
  const auto it = std::lower_bound(first, last, row);
  return (it != last && *it == row) ? static_cast<int>(it - row_idx_.begin()) : -1;
}

ScatterMap::ScatterMap(const SparsityPattern& p, const std::vector<ElementDofs>& element_dofs) {
  offset_.reserve(element_dofs.size() + 1);
  for (const auto& dofs : element_dofs) {
    const int n = static_cast<int>(dofs.size());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const int s = (dofs[i] < 0 || dofs[j] < 0) ? -1 : p.slot(dofs[i], dofs[j]);
        if (dofs[i] >= 0 && dofs[j] >= 0 && s < 0)
          throw std::logic_error("ScatterMap: element entry missing from the pattern");
        slots_.push_back(s);
      }
    offset_.push_back(static_cast<int>(slots_.size()));
  }
}

PatternMatrix::EigenView PatternMatrix::view() const {
  const auto& p = *pattern_;
  return EigenView(p.n(), p.n(), p.nnz(), p.col_ptr().data(), p.row_idx().data(), values_.data());
}

void PatternMatrix::multiply(const Vec& x, Vec& y) const {
  const auto& p = *pattern_;
  y.setZero(p.n());
  const auto cp = p.col_ptr();
  const auto ri = p.row_idx();
  for (int c = 0; c < p.n(); ++c)
    for (int k = cp[c]; k < cp[c + 1]; ++k) y[ri[k]] += values_[k] * x[c];
}

void PatternMatrix::multiply_symmetric(const Vec& x, Vec& y) const {
  const auto& p = *pattern_;
  y.resize(p.n());
  const auto cp = p.col_ptr();
  const auto ri = p.row_idx();
  for (int c = 0; c < p.n(); ++c) {
    double sum = 0.0;
    for (int k = cp[c]; k < cp[c + 1]; ++k) sum += values_[k] * x[ri[k]];
    y[c] = sum;
  }
}

MatX PatternMatrix::to_dense() const {
  const auto& p = *pattern_;
  MatX d = MatX::Zero(p.n(), p.n());
  const auto cp = p.col_ptr();
  const auto ri = p.row_idx();
  for (int c = 0; c < p.n(); ++c)
    for (int k = cp[c]; k < cp[c + 1]; ++k) d(ri[k], c) = values_[k];
  return d;
}

double PatternMatrix::coeff(int row, int col) const {
  const int s = pattern_->slot(row, col);
  return s < 0 ? 0.0 : values_[s];
}

}  // namespace para
