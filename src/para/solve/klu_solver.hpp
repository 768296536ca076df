#pragma once
/// Sparse LU with KLU (int32 interface): P R⁻¹ A Q = L U on the BTF blocks of A, with
/// threshold partial pivoting inside each block. The fixed pattern is ordered and analyzed once
/// (klu_analyze), the first factor() is a full klu_factor, and every later factor() reuses that
/// pivot order (klu_refactor), as SUNDIALS' SUNLinSol_KLU does.
/// Ref: T. A. Davis, E. Palamadai Natarajan (2010), "Algorithm 907: KLU, a direct sparse solver
/// for circuit simulation problems", ACM TOMS 37(3) 36; SUNDIALS src/sunlinsol/klu/sunlinsol_klu.c.
///
/// Pivot check after a refactor (ε = machine epsilon, all thresholds in Options):
///  1. rcond = min|U_kk| / max|U_kk| (klu_rcond, O(n)). If rcond ≥ rcond_tol = ε^{2/3} ≈ 3.7e-11,
///     the refactor is kept (SUNDIALS' threshold, `uround_twothirds`).
///  2. Otherwise the estimate is confirmed with the 1-norm condition estimate κ (klu_condest,
///     a few solves). If κ > 1/rcond_tol the matrix is ill-conditioned with the old pivots and a
///     full klu_factor is done (SUNDIALS' rule).
///  3. If κ ≤ 1/rcond_tol the matrix is well conditioned, yet the diagonal of U spans more than
///     1/rcond_tol: the old pivots have become tiny. SUNDIALS keeps such a factorization, whose
///     solves can lose most of their digits (element growth ~ 1/pivot). Here the reciprocal pivot
///     growth ρ (klu_rgrowth, O(nnz(A) + nnz(U))) decides: ρ < rgrowth_tol = ε^{1/3} ≈ 6e-6
///     (growth above 1.6e5, i.e. more than ~5 of 16 digits at stake) gives a full klu_factor.
/// An exact zero pivot in a refactor also leads to a full klu_factor (a new pivot order may avoid
/// it). factor() returns Recoverable, with last_error() naming the cause, when the (full)
/// factorization hits an exact zero pivot (KLU_SINGULAR), when the condition estimate exceeds
/// singular_condest = 1/ε (no correct digit left: numerically singular; only evaluated when
/// rcond < rcond_tol, so it costs nothing on healthy matrices), on a non-finite matrix entry, or
/// when KLU fails otherwise (out of memory, integer overflow).
#include <limits>
#include <memory>
#include <string>

#include "para/solve/linear_solver.hpp"
#include "para/solve/matrix_checks.hpp"

namespace para {

class KluSolver final : public LinearSolver {
 public:
  struct Options {
    /// Threshold on klu_rcond below which a refactor is checked (SUNDIALS: ε^{2/3}).
    double rcond_tol = default_rcond_tol();
    /// Threshold on klu_rgrowth below which a refactor of a well-conditioned matrix counts as
    /// degraded (ε^{1/3}).
    double rgrowth_tol = default_rgrowth_tol();
    /// Condition estimate above which the matrix counts as numerically singular (1/ε).
    double singular_condest = 1.0 / std::numeric_limits<double>::epsilon();
    /// KLU's partial-pivoting tolerance (diagonal preference): a diagonal pivot is taken if
    /// |a_kk| ≥ pivot_tol · max_i |a_ik|. KLU's default.
    double pivot_tol = 0.001;
    /// Fill-reducing ordering of each BTF block: 0 = AMD on A + Aᵀ (KLU's default, suited to the
    /// structurally symmetric structural Jacobians), 1 = COLAMD (SUNDIALS' default).
    int ordering = 0;
    /// KLU's row scaling R: 0 none, 1 row sums, 2 row maxima (KLU's default). Without it the
    /// threshold pivoting compares unscaled rows: on the ring-slot's Jacobian (each row dominated
    /// by its diagonal) a refactor is 11 % faster and its run the same to 10 digits, but where
    /// large rows' off-diagonals dominate small rows' columns the solve loses digits
    /// (docs/performance.md §2), so the default scales.
    int scale = 2;
    /// false: every factor() is a full klu_factor (for benchmarks and comparisons).
    bool reuse_pivots = true;

    /// ε^{2/3} ≈ 3.7e-11.
    static double default_rcond_tol();
    /// ε^{1/3} ≈ 6.1e-6.
    static double default_rgrowth_tol();
    /// Throws InputError naming the option unless scale is 0, 1 or 2.
    void validate() const;
  };

  /// KLU with the default Options.
  KluSolver();
  explicit KluSolver(Options o);
  ~KluSolver() override;
  KluSolver(const KluSolver&) = delete;
  KluSolver& operator=(const KluSolver&) = delete;

  /// "klu".
  std::string_view name() const override { return "klu"; }
  /// klu_analyze of the pattern (BTF + ordering); frees any earlier analysis and factorization.
  Status analyze(const SparsityPattern& p) override;
  /// Full klu_factor the first time, klu_refactor with the old pivot order after (see the class
  /// comment for the pivot check). Recoverable on a singular matrix or a non-finite entry.
  Status factor(const PatternMatrix& A) override;
  /// x = A⁻¹ b: copies b into x and calls klu_solve in place (x is resized only if its size differs).
  Status solve(const Vec& b, Vec& x) override;
  /// Counts of analyses, factorizations (full and refactor), full factorizations and solves.
  const LinearSolverStats& stats() const override { return stats_; }
  /// Why the last analyze/factor/solve failed; empty after a success.
  std::string last_error() const override { return error_; }

  /// klu_rcond of the last factorization (NaN if not computed).
  double last_rcond() const { return rcond_; }
  /// klu_condest of the last factorization if it was computed by the pivot check, NaN otherwise.
  double last_condest() const { return condest_; }
  /// AMD's estimate of a factorization's flop count (klu_analyze; NaN before it). Deterministic:
  /// a function of the pattern only, hence what linear_solver = auto decides on.
  double estimated_flops() const { return est_flops_; }
  /// AMD's estimate of the entries of L + U (klu_analyze; NaN before it).
  double estimated_lu_nnz() const { return est_lu_nnz_; }
  /// Refactors rejected by the pivot check and redone as a full factorization.
  int pivot_recoveries() const { return pivot_recoveries_; }
  /// The options it was built with.
  const Options& options() const { return opt_; }

 private:
  struct Klu;  ///< the KLU objects (klu_common, klu_symbolic, klu_numeric), freed in ~Klu

  Status fail(Status s, std::string msg);
  Status factor_impl(const PatternMatrix& A);
  Status full_factor(int* ap, int* ai, double* ax);
  bool refactor_degraded(int* ap, int* ai, double* ax);
  Status check_conditioning(int* ap, double* ax);

  Options opt_;
  std::unique_ptr<Klu> klu_;
  solver_detail::AnalyzedStructure structure_;  ///< what analyze() was given
  int n_ = 0;
  double rcond_ = std::numeric_limits<double>::quiet_NaN();
  double condest_ = std::numeric_limits<double>::quiet_NaN();
  double est_flops_ = std::numeric_limits<double>::quiet_NaN();
  double est_lu_nnz_ = std::numeric_limits<double>::quiet_NaN();
  int pivot_recoveries_ = 0;
  LinearSolverStats stats_;
  std::string error_;
};

}  // namespace para
