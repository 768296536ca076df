#pragma once
/// Sparse LU with UMFPACK (int32 interface): P R⁻¹ A Q = L U by the unsymmetric-pattern
/// multifrontal method, whose dense frontal matrices are factored with BLAS-3 (so its speed is
/// the BLAS's: OpenBLAS, installed by scripts/setup.sh, rather than the reference BLAS). The
/// pattern is ordered and analyzed once (umfpack_di_symbolic, AMD on A + Aᵀ with the symmetric
/// strategy: the structural Jacobians are structurally symmetric with a strong diagonal); every
/// factor() is a numeric umfpack_di_numeric on that analysis, with threshold partial pivoting
/// (a diagonal pivot is kept if |a_kk| ≥ sym_pivot_tol · max_i |a_ik|). Solves do no iterative
/// refinement (as KLU's), so a solve is two triangular solves.
/// Ref: T. A. Davis (2004), "Algorithm 832: UMFPACK V4.3, an unsymmetric-pattern multifrontal
/// method", ACM TOMS 30(2) 196–199; UMFPACK User Guide (SuiteSparse 5), §5 (Control parameters).
///
/// Against KLU (docs/performance.md): KLU's left-looking sparse kernels win on the small scenes,
/// the multifrontal BLAS-3 kernels on the large ones, hence linear_solver = auto picks by size.
/// factor() returns Recoverable, with last_error() naming the cause, on a non-finite entry, on a
/// singular matrix (UMFPACK's singular-matrix warning: an exact zero pivot), when the matrix is
/// numerically singular, and when UMFPACK fails otherwise (out of memory). Numerically singular,
/// as for KLU: when the pivot ratio min|U_kk| / max|U_kk| is below rcond_tol = ε^{2/3}, the
/// 1-norm condition number κ₁ = ‖A‖₁ ‖A⁻¹‖₁ is estimated (Hager's method as refined by Higham,
/// a few solves with A and Aᵀ) and κ₁ > 1/ε is singular. Healthy matrices skip the estimate.
/// Ref: N. J. Higham (1988), "FORTRAN codes for estimating the one-norm of a real or complex
/// matrix", ACM TOMS 14(4) 381–396 (Algorithm 4.1).
#include <limits>
#include <memory>
#include <string>

#include "para/solve/linear_solver.hpp"
#include "para/solve/matrix_checks.hpp"

namespace para {

class UmfpackSolver final : public LinearSolver {
 public:
  struct Options {
    /// Threshold partial pivoting for diagonal entries (UMFPACK_SYM_PIVOT_TOLERANCE; UMFPACK's
    /// default, KLU's pivot_tol).
    double sym_pivot_tol = 0.001;
    /// Pivot ratio at or below which the condition number is estimated (ε^{2/3}, KLU's
    /// rcond_tol; 1: always).
    double rcond_tol = 3.7e-11;
    /// Condition estimate above which the matrix counts as numerically singular (1/ε).
    double singular_condest = 1.0 / std::numeric_limits<double>::epsilon();
    /// Fill-reducing ordering: UMFPACK_ORDERING_AMD (1, the default), _METIS (2), _BEST (3:
    /// AMD, METIS and nested dissection tried once at analysis, the least fill kept).
    int ordering = 1;
  };

  UmfpackSolver();
  explicit UmfpackSolver(Options o);
  ~UmfpackSolver() override;
  UmfpackSolver(const UmfpackSolver&) = delete;
  UmfpackSolver& operator=(const UmfpackSolver&) = delete;

  /// "umfpack".
  std::string_view name() const override { return "umfpack"; }
  /// umfpack_di_symbolic of the pattern (ordering, frontal tree); frees any earlier analysis.
  Status analyze(const SparsityPattern& p) override;
  /// umfpack_di_numeric on the kept analysis (see the class comment for the outcomes).
  Status factor(const PatternMatrix& A) override;
  /// x = A⁻¹ b with the last factorization (x resized only if its size differs).
  Status solve(const Vec& b, Vec& x) override;
  const LinearSolverStats& stats() const override { return stats_; }
  std::string last_error() const override { return error_; }

  /// UMFPACK's reciprocal pivot ratio min|U_kk| / max|U_kk| of the last factorization.
  double last_rcond() const { return rcond_; }
  /// The 1-norm condition estimate of the last factorization if the pivot check computed it,
  /// NaN otherwise.
  double last_condest() const { return condest_; }
  /// Floating-point operations of the last numeric factorization (UMFPACK's count).
  double last_flops() const { return flops_; }
  /// Entries of L + U of the last factorization.
  double last_lu_nnz() const { return lu_nnz_; }

 private:
  struct Umf;  ///< Control, Info, Symbolic, Numeric; freed in ~Umf

  Status fail(Status s, std::string msg);
  /// Higham's estimate of ‖A⁻¹‖₁ with the current factors (≤ 5 pairs of solves).
  double inverse_norm1_estimate();

  Options opt_;
  std::unique_ptr<Umf> umf_;
  solver_detail::AnalyzedStructure structure_;  ///< what analyze() was given
  int n_ = 0;
  double rcond_ = std::numeric_limits<double>::quiet_NaN();
  double condest_ = std::numeric_limits<double>::quiet_NaN();
  double flops_ = 0, lu_nnz_ = 0;
  LinearSolverStats stats_;
  std::string error_;
};

}  // namespace para
