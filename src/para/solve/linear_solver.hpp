#pragma once
/// Sparse linear solvers on the Model's fixed pattern, selectable per run.
/// analyze() once per pattern; factor() per new matrix values; solve() per right-hand side.
#include <memory>
#include <string>
#include <string_view>

#include "para/sparse/sparsity.hpp"
#include "para/status.hpp"
#include "para/types.hpp"

namespace para {

struct LinearSolverStats {
  int analyses = 0;
  int factorizations = 0;       ///< numeric factorizations (full or refactor)
  int full_factorizations = 0;  ///< of which with a new pivot order
  int solves = 0;
  int iterations = 0;  ///< iterative solvers: total Krylov iterations
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  virtual std::string_view name() const = 0;
  /// Symbolic analysis of the fixed pattern (once).
  virtual Status analyze(const SparsityPattern& p) = 0;
  /// Numeric factorization (or preconditioner set-up) of A, whose pattern was analyzed.
  /// Recoverable on a singular or badly conditioned matrix.
  virtual Status factor(const PatternMatrix& A) = 0;
  /// x = A⁻¹ b with the last factorization. Recoverable if an iterative solve does not converge.
  virtual Status solve(const Vec& b, Vec& x) = 0;
  /// True if the solver assumes a symmetric matrix (the caller drops nonsymmetric terms).
  virtual bool symmetric() const { return false; }
  virtual const LinearSolverStats& stats() const = 0;
  virtual std::string last_error() const { return {}; }
};

}  // namespace para
