#pragma once
/// Helpers the linear solvers share: the check of a matrix's values before a factorization, with
/// an error that names the entry, and the number format of their messages.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "para/sparse/sparsity.hpp"
#include "para/types.hpp"

namespace para::solver_detail {

/// v in the solvers' messages: 3 significant digits, exponent form.
inline std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

/// Column of value slot k of pattern p (binary search in col_ptr).
inline int column_of_slot(const SparsityPattern& p, int k) {
  const auto cp = p.col_ptr();
  const auto it = std::upper_bound(cp.begin(), cp.end(), k);
  return static_cast<int>(it - cp.begin()) - 1;
}

/// "non-finite matrix entry V at (row, col)" for the first non-finite value of A (only the lower
/// triangle, row ≥ col, when lower_only), or nothing if all are finite.
inline std::optional<std::string> non_finite_entry(const PatternMatrix& A, bool lower_only = false) {
  const SparsityPattern& p = A.pattern();
  const auto v = A.values();
  if (all_finite(v.data(), static_cast<Eigen::Index>(v.size()))) return std::nullopt;  // one vectorised pass
  const auto ri = p.row_idx();
  for (int k = 0; k < p.nnz(); ++k) {
    if (std::isfinite(v[k])) continue;
    const int col = column_of_slot(p, k);
    if (lower_only && ri[k] < col) continue;
    return "non-finite matrix entry " + sci(v[k]) + " at (" + std::to_string(ri[k]) + ", " +
           std::to_string(col) + ")";
  }
  return std::nullopt;
}

/// The structure a direct solver analyzed, whose symbolic factorization (ordering, elimination
/// tree, MUMPS' coordinates) holds for it alone: a copy of its column pointers and row indices.
/// mismatch(p) accepts the analyzed pattern, a copy of it, or one assigned from it by its
/// identity (SparsityPattern::identity, O(1)), and any other pattern of the same structure entry by
/// entry (O(nnz), only for a pattern built apart); it names the difference otherwise: a same-size
/// pattern with other entries would be factored silently wrong. A pattern object assigned another
/// structure after the analysis carries that structure's identity, so it is compared too.
class AnalyzedStructure {
 public:
  void record(const SparsityPattern& p) {
    identity_ = p.identity();
    col_ptr_.assign(p.col_ptr().begin(), p.col_ptr().end());
    row_idx_.assign(p.row_idx().begin(), p.row_idx().end());
  }
  /// "factor(): matrix pattern … differs from the analyzed one (…)", or nothing.
  std::optional<std::string> mismatch(const SparsityPattern& p) const {
    if (p.identity() == identity_) return std::nullopt;  // the analyzed structure or a copy of it
    const int n = static_cast<int>(col_ptr_.size()) - 1, nnz = static_cast<int>(row_idx_.size());
    const std::string analyzed =
        "the analyzed one (n = " + std::to_string(n) + ", nnz = " + std::to_string(nnz) + ")";
    if (p.n() != n || p.nnz() != nnz)
      return "factor(): matrix pattern (n = " + std::to_string(p.n()) + ", nnz = " + std::to_string(p.nnz()) +
             ") differs from " + analyzed;
    const auto cp = p.col_ptr();
    const auto ri = p.row_idx();
    for (int c = 0; c < n; ++c)
      if (cp[c + 1] - cp[c] != col_ptr_[c + 1] - col_ptr_[c])
        return "factor(): matrix pattern has " + std::to_string(cp[c + 1] - cp[c]) + " entries in column " +
               std::to_string(c) + " where " + analyzed + " has " +
               std::to_string(col_ptr_[c + 1] - col_ptr_[c]);
    for (int k = 0; k < nnz; ++k)
      if (ri[k] != row_idx_[k])
        return "factor(): matrix pattern has entry (" + std::to_string(ri[k]) + ", " +
               std::to_string(column_of_slot(p, k)) + ") where " + analyzed + " has (" +
               std::to_string(row_idx_[k]) + ", " + std::to_string(column_of_slot(p, k)) + ")";
    return std::nullopt;
  }

 private:
  std::uint64_t identity_ = ~std::uint64_t{0};  ///< no pattern has it: nothing recorded yet
  std::vector<int> col_ptr_, row_idx_;
};

/// ‖A‖₁: the largest column sum of |a_ij|.
inline double norm1(const PatternMatrix& A) {
  const SparsityPattern& p = A.pattern();
  double norm = 0;
  for (int c = 0; c < p.n(); ++c) {
    double sum = 0;
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k) sum += std::abs(A.values()[k]);
    norm = std::max(norm, sum);
  }
  return norm;
}

/// An estimate of ‖A⁻¹‖₁ from at most 5 pairs of solves with the factors at hand, a lower bound
/// that is rarely far off; solve(transposed, b, x) solves A x = b (Aᵀ x = b when transposed) and
/// returns false on failure (then +∞). Ref: N. J. Higham (1988), "FORTRAN codes for estimating
/// the one-norm of a real or complex matrix", ACM TOMS 14(4) 381–396, Alg. 4.1: x = e/n; y = A⁻¹x;
/// ξ = sign(y); z = A⁻ᵀξ; stop when ‖z‖∞ ≤ zᵀx, else x = e_j at j = argmax |z_j|; finally the
/// alternating-sign vector as a safeguard.
template <class Solve>
double inverse_norm1_estimate(int n, Solve&& solve) {
  Vec x = Vec::Constant(n, 1.0 / n), y(n), xi(n), z(n);
  auto solved = [&](bool transposed, const Vec& b, Vec& out) {
    return solve(transposed, b, out) && out.allFinite();
  };
  double est = 0;
  int j_prev = -1;
  for (int it = 0; it < 5; ++it) {
    if (!solved(false, x, y)) return std::numeric_limits<double>::infinity();
    est = y.lpNorm<1>();
    for (int i = 0; i < n; ++i) xi[i] = y[i] >= 0 ? 1.0 : -1.0;
    if (!solved(true, xi, z)) return std::numeric_limits<double>::infinity();
    Eigen::Index j = 0;
    const double z_max = z.cwiseAbs().maxCoeff(&j);
    if (z_max <= z.dot(x) || static_cast<int>(j) == j_prev) break;
    x.setZero();
    x[j] = 1.0;
    j_prev = static_cast<int>(j);
  }
  for (int i = 0; i < n; ++i)
    x[i] = (i % 2 ? -1.0 : 1.0) * (1.0 + static_cast<double>(i) / std::max(1, n - 1));
  if (!solved(false, x, y)) return std::numeric_limits<double>::infinity();
  return std::max(est, 2.0 * y.lpNorm<1>() / (3.0 * n));
}

}  // namespace para::solver_detail
