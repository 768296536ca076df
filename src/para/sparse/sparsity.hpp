#pragma once
/// Fixed compressed-column sparsity shared by M, K, C and every integrator's Jacobian.
/// Built once from element connectivity and never changed afterwards: slack cables and
/// zero load-stiffness blocks keep their slots (no allocation after set-up).
#include <Eigen/SparseCore>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "para/types.hpp"

namespace para {

/// Global DOF indices of one element's local DOFs; -1 marks a constrained component.
using ElementDofs = std::vector<int>;

class PatternMatrix;

class SparsityPattern {
 public:
  SparsityPattern() = default;
  SparsityPattern(const SparsityPattern&) = default;
  SparsityPattern& operator=(const SparsityPattern&) = default;
  /// A move takes the structure and its identity along; the source is left with no structure
  /// (n = 0, no arrays: fit only to be assigned or destroyed) under an identity of its own, so
  /// that equal identities still mean equal structures. No allocation.
  SparsityPattern(SparsityPattern&& o) noexcept
      : n_(o.n_), col_ptr_(std::move(o.col_ptr_)), row_idx_(std::move(o.row_idx_)), identity_(o.identity_) {
    o.left_behind();
  }
  SparsityPattern& operator=(SparsityPattern&& o) noexcept {
    if (this != &o) {
      n_ = o.n_;
      col_ptr_ = std::move(o.col_ptr_);
      row_idx_ = std::move(o.row_idx_);
      identity_ = o.identity_;
      o.left_behind();
    }
    return *this;
  }
  /// Union of the dense blocks element_dofs[e] x element_dofs[e] plus the full diagonal.
  /// Entries equal to -1 are skipped. Rows within a column are sorted.
  static SparsityPattern from_elements(int n_dofs, const std::vector<ElementDofs>& element_dofs);
  /// The entries of A that are not zero, plus the full diagonal: a sub-pattern of A's. If
  /// `slots` is given, it receives for every entry of the result its slot in A's pattern.
  static SparsityPattern nonzeros_of(const PatternMatrix& A, std::vector<int>* slots = nullptr);

  int n() const { return n_; }
  int nnz() const { return static_cast<int>(row_idx_.size()); }
  std::span<const int> col_ptr() const { return col_ptr_; }  ///< n+1 entries
  std::span<const int> row_idx() const { return row_idx_; }  ///< nnz entries
  /// Index of (row, col) into the value array, -1 if absent. Binary search: set-up and tests only.
  int slot(int row, int col) const;
  /// Equal structure (the identity aside).
  bool operator==(const SparsityPattern& o) const {
    return n_ == o.n_ && col_ptr_ == o.col_ptr_ && row_idx_ == o.row_idx_;
  }
  /// A token of the structure: each pattern the factories build gets a new one, and a copy or an
  /// assignment carries it with the structure, so equal identities mean equal structures (the
  /// converse need not hold). What a solver's analysis checks first (solver_detail::
  /// AnalyzedStructure), in O(1).
  std::uint64_t identity() const { return identity_; }

 private:
  /// The state a move leaves: no structure, a new identity.
  void left_behind() noexcept {
    n_ = 0;
    col_ptr_.clear();
    row_idx_.clear();
    identity_ = new_identity();
  }
  static std::uint64_t new_identity() noexcept;
  int n_ = 0;
  std::vector<int> col_ptr_{0};
  std::vector<int> row_idx_;
  std::uint64_t identity_ = 0;  ///< 0: the empty pattern of the default constructor
};

/// Element-local (a, b) -> value slot, computed once (row-major n_e x n_e per element;
/// -1 where a row or column is constrained).
class ScatterMap {
 public:
  ScatterMap() = default;
  ScatterMap(const SparsityPattern& p, const std::vector<ElementDofs>& element_dofs);
  std::span<const int> slots(int element) const {
    return {slots_.data() + offset_[element], slots_.data() + offset_[element + 1]};
  }
  int n_elements() const { return static_cast<int>(offset_.size()) - 1; }

 private:
  std::vector<int> offset_{0};
  std::vector<int> slots_;
};

/// Values on a shared pattern; never allocates after construction.
class PatternMatrix {
 public:
  using EigenView = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>>;

  PatternMatrix() = default;
  explicit PatternMatrix(const SparsityPattern& p) : pattern_(&p), values_(p.nnz(), 0.0) {}

  void set_zero() { std::fill(values_.begin(), values_.end(), 0.0); }
  /// values[slots[i*n+j]] += scale * ke(i, j) for every unconstrained (i, j).
  template <class Derived>
  void scatter(std::span<const int> slots, const Eigen::MatrixBase<Derived>& ke, double scale = 1.0) {
    const int n = static_cast<int>(ke.rows());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const int s = slots[i * n + j];
        if (s >= 0) values_[s] += scale * ke(i, j);
      }
  }
  std::span<double> values() { return values_; }
  std::span<const double> values() const { return values_; }
  const SparsityPattern& pattern() const { return *pattern_; }
  /// Zero-copy Eigen view of the matrix.
  EigenView view() const;
  /// y = A x.
  void multiply(const Vec& x, Vec& y) const;
  /// y = A x for an A whose pattern and values are exactly symmetric (the mass matrix): column c
  /// read as row c, y_c = Σ_j A_jc x_j, a gather with no read-modify-write of y. The products and
  /// their order are multiply()'s (y_r sums A_rj x_j over ascending j in both), so are the bits.
  void multiply_symmetric(const Vec& x, Vec& y) const;
  /// Dense copy (tests and small problems only).
  MatX to_dense() const;
  /// (row, col) value; 0 if outside the pattern (set-up and tests only).
  double coeff(int row, int col) const;

 private:
  const SparsityPattern* pattern_ = nullptr;
  std::vector<double> values_;
};

}  // namespace para
