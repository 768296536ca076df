#pragma once
/// Sparse LU with MUMPS (sequential build, double precision): P A Q = L U by the multifrontal
/// method on the elimination tree of A + Aᵀ, its dense fronts factored with BLAS-3 (OpenBLAS,
/// installed by scripts/setup.sh), threshold partial pivoting inside each front (a pivot is
/// kept if |a_kk| ≥ pivot_tol · the largest entry of its row in the front; pivots that fail are
/// delayed to the parent front). The pattern is ordered and analyzed once (JOB = 1, AMD on the
/// pattern alone: no column matching, ICNTL(6) = 0, so the analysis is the same whatever the
/// values); every factor() is a numeric factorization on that analysis (JOB = 2, with MUMPS'
/// automatic scaling); a solve is two triangular solves (JOB = 3, no iterative refinement).
/// Ref: P. R. Amestoy, I. S. Duff, J. Koster, J.-Y. L'Excellent (2001), "A fully asynchronous
/// multifrontal solver using distributed dynamic scheduling", SIAM J. Matrix Anal. Appl. 23(1)
/// 15–41; MUMPS 5.5 Users' guide (ICNTL, CNTL, INFOG).
///
/// Against KLU and UMFPACK on the problems' Jacobians: docs/performance.md §2.
/// factor() returns Recoverable, with last_error() naming the cause, on a non-finite entry, on a
/// singular matrix, when the matrix is numerically singular, and when MUMPS fails otherwise (out
/// of memory). Numerically singular, as for KLU and UMFPACK, means a 1-norm condition estimate
/// κ₁ = ‖A‖₁ ‖A⁻¹‖₁ above 1/ε (Higham's estimate, solver_detail::inverse_norm1_estimate); it is
/// computed only when MUMPS' null-pivot detection (ICNTL(24) = 1) finds a null pivot row (the
/// pivot and the rest of its row in the front at most rcond_tol · ‖A_pre‖∞, the largest row sum
/// of the scaled matrix: a looser trigger than KLU's and UMFPACK's pivot ratio, and the same
/// verdict), and then on a factorization without that detection (which replaces such pivots by a
/// large value); that factorization is the one kept. Healthy matrices skip it; one factor() is one
/// factorization in stats() either way. A workspace MUMPS finds too small is reported
/// (Recoverable) with its INFOG codes, not retried with more; none was met here, even with no
/// reserve beyond the analysis' estimate (tests: zero diagonals).
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "para/solve/linear_solver.hpp"
#include "para/solve/matrix_checks.hpp"

namespace para {

class MumpsSolver final : public LinearSolver {
 public:
  struct Options {
    /// Relative threshold of partial pivoting (CNTL(1); MUMPS' default for unsymmetric matrices).
    double pivot_tol = 0.01;
    /// Null pivot rows below rcond_tol · ‖A_pre‖∞ trigger the condition estimate (CNTL(3);
    /// ε^{2/3}, the pivot-ratio tolerance of KLU and UMFPACK).
    double rcond_tol = 3.7e-11;
    /// Condition estimate above which the matrix counts as numerically singular (1/ε).
    double singular_condest = 1.0 / std::numeric_limits<double>::epsilon();
    /// Estimate the condition after every factorization (a check of the estimate; costly).
    bool always_estimate = false;
    /// Fill-reducing ordering (ICNTL(7)): 0 AMD (the default: fastest factorizations measured on
    /// the problems' Jacobians), 2 AMF, 4 PORD, 6 QAMD, 7 MUMPS' own choice.
    int ordering = 0;
    /// Workspace beyond the analysis' estimate, in percent (ICNTL(14), MUMPS' default 20).
    int workspace_percent = 20;
  };

  MumpsSolver();
  explicit MumpsSolver(Options o);
  ~MumpsSolver() override;
  MumpsSolver(const MumpsSolver&) = delete;
  MumpsSolver& operator=(const MumpsSolver&) = delete;

  /// "mumps".
  std::string_view name() const override { return "mumps"; }
  /// JOB = 1 on the pattern (ordering, elimination tree, workspace estimates).
  Status analyze(const SparsityPattern& p) override;
  /// JOB = 2 on the kept analysis (see the class comment for the outcomes).
  Status factor(const PatternMatrix& A) override;
  /// x = A⁻¹ b with the last factorization (x resized only if its size differs).
  Status solve(const Vec& b, Vec& x) override;
  const LinearSolverStats& stats() const override { return stats_; }
  std::string last_error() const override { return error_; }

  /// The 1-norm condition estimate of the last factorization if it was computed, NaN otherwise.
  double last_condest() const { return condest_; }
  /// Floating-point operations of the last factorization's elimination (RINFOG(3)).
  double last_flops() const { return flops_; }
  /// Entries of the last factorization's factors (INFOG(29)).
  double last_lu_nnz() const { return lu_nnz_; }

 private:
  struct Instance;  ///< DMUMPS_STRUC_C and the coordinates; ended (JOB = −2) in ~Instance

  Status fail(Status s, std::string msg);
  /// JOB = 2; INFOG(1).
  int factor_numeric();
  bool solve_with(bool transposed, const Vec& b, Vec& x);

  Options opt_;
  std::unique_ptr<Instance> m_;
  const SparsityPattern* pattern_ = nullptr;
  solver_detail::AnalyzedStructure structure_;  ///< what analyze() was given
  int n_ = 0, nnz_ = 0;
  bool factored_ = false;
  double condest_ = std::numeric_limits<double>::quiet_NaN();
  double flops_ = 0, lu_nnz_ = 0;
  LinearSolverStats stats_;
  std::string error_;
};

}  // namespace para
