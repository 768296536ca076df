#pragma once
/// Symmetric sparse direct solver (the paper's first solver): P A Pᵀ = L D Lᵀ (default) or
/// P A Pᵀ = L Lᵀ with CHOLMOD. The fill-reducing ordering P (AMD, or METIS when CHOLMOD finds
/// it better) and the symbolic factor are computed once in analyze(); every factor() is a
/// numeric cholmod_factorize into the same L, without numerical pivoting.
/// Ref: Y. Chen, T. A. Davis, W. W. Hager, S. Rajamanickam (2008), "Algorithm 887: CHOLMOD,
/// supernodal sparse Cholesky factorization and update/downdate", ACM TOMS 35(3) 22.
///
/// Only the LOWER triangle (row ≥ col) of the CSC values is read (CHOLMOD stype = −1); the strict
/// upper triangle is ignored, so a nonsymmetric J is solved as the symmetric matrix with J's lower
/// triangle. Callers drop the nonsymmetric terms (JacobianCoeffs::load_stiffness = false).
///
/// Why CHOLMOD rather than Eigen::SimplicialLDLT: CHOLMOD reads our CSC arrays in place (a header
/// with stype selecting the triangle, no copy), it offers a supernodal (BLAS-3) LLᵀ that is much
/// faster on SPD matrices of a few thousand DOFs and up, and its ordering step picks between AMD
/// and METIS. SimplicialLDLT takes an Eigen::SparseMatrix (our zero-copy Map would be copied on
/// every factor) and has no supernodal variant.
///
/// Kinds:
///  - Ldlt (default): simplicial LDLᵀ. Works for symmetric indefinite J too (compressed membranes,
///    slack cables with large steps), as long as no pivot vanishes.
///  - Llt: supernodal LLᵀ, SPD only; Recoverable "not positive definite" otherwise.
/// A pivot (d_k for LDLᵀ, L_kk² for LLᵀ) with |pivot| ≤ pivot_tol · max_j |pivot_j|, pivot_tol =
/// 1e3 ε ≈ 2.2e-13, is cancellation noise: factor() then returns Recoverable "zero pivot" (the
/// matrix is numerically singular), as it does on a NaN pivot or a non-finite matrix entry.
/// The ordering is fixed by analyze(), so stats().full_factorizations stays 0.
#include <limits>
#include <memory>
#include <string>

#include "para/solve/linear_solver.hpp"
#include "para/solve/matrix_checks.hpp"

namespace para {

class SymmetricSolver final : public LinearSolver {
 public:
  enum class Kind { Ldlt, Llt };
  struct Options {
    Kind kind = Kind::Ldlt;
    /// Relative pivot size below which the matrix counts as singular.
    double pivot_tol = 1e3 * std::numeric_limits<double>::epsilon();
  };

  /// LDLᵀ with the default Options.
  SymmetricSolver();
  explicit SymmetricSolver(Options o);
  ~SymmetricSolver() override;
  SymmetricSolver(const SymmetricSolver&) = delete;
  SymmetricSolver& operator=(const SymmetricSolver&) = delete;

  /// "symmetric".
  std::string_view name() const override { return "symmetric"; }
  /// cholmod_analyze of the lower triangle of the pattern: ordering and symbolic factor (once).
  Status analyze(const SparsityPattern& p) override;
  /// cholmod_factorize of A's lower triangle into the analyzed factor. Recoverable on a zero or
  /// NaN pivot, a non-finite entry, or (Llt) a matrix that is not positive definite.
  Status factor(const PatternMatrix& A) override;
  /// x = A⁻¹ b with cholmod_solve2 (its work arrays are kept between calls).
  Status solve(const Vec& b, Vec& x) override;
  /// true: the caller should drop nonsymmetric terms; only the lower triangle is used.
  bool symmetric() const override { return true; }
  /// Counts of analyses, factorizations and solves.
  const LinearSolverStats& stats() const override { return stats_; }
  /// Why the last analyze/factor/solve failed; empty after a success.
  std::string last_error() const override { return error_; }

  /// min |pivot| / max |pivot| of the last factorization (a cheap reciprocal condition estimate).
  double last_pivot_ratio() const { return pivot_ratio_; }
  /// Number of negative pivots of the last LDLᵀ factorization (the inertia: 0 for SPD).
  int last_negative_pivots() const { return negative_pivots_; }
  /// The options it was built with.
  const Options& options() const { return opt_; }

 private:
  struct Chol;  ///< cholmod_common, the factor L and the solve work arrays, freed in ~Chol

  Status fail(Status s, std::string msg);
  Status factor_impl(const PatternMatrix& A);
  Status check_pivots();

  Options opt_;
  std::unique_ptr<Chol> chol_;
  solver_detail::AnalyzedStructure structure_;  ///< what analyze() was given
  int n_ = 0;
  bool factored_ = false;
  double pivot_ratio_ = std::numeric_limits<double>::quiet_NaN();
  int negative_pivots_ = 0;
  LinearSolverStats stats_;
  std::string error_;
};

}  // namespace para
