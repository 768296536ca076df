#pragma once
/// Preconditioned Krylov solver for nonsymmetric A x = b (the paper's second solver): BiCGSTAB
/// (default; Eigen preconditions it on the right, A M⁻¹ y = b, x = M⁻¹ y) or restarted GMRES(m)
/// (preconditioned on the left, M⁻¹ A x = M⁻¹ b), with the dual-threshold incomplete LU
/// M = L̃ Ũ ≈ A (ILUT: entries below drop_tol·‖row‖ are dropped and at most
/// fill_factor · nnz(A)/(2n) entries kept per row of L̃ and of Ũ), on an AMD ordering of A + Aᵀ
/// computed once in analyze().
/// Refs: H. A. van der Vorst (1992), "Bi-CGSTAB", SIAM J. Sci. Stat. Comput. 13(2) 631–644;
/// Y. Saad, M. H. Schultz (1986), "GMRES", SIAM J. Sci. Stat. Comput. 7(3) 856–869;
/// Y. Saad (1994), "ILUT: a dual threshold incomplete LU factorization", Numer. Linear Algebra
/// Appl. 1(4) 387–402. Implementations: Eigen::BiCGSTAB, Eigen::GMRES (unsupported module),
/// Eigen::IncompleteLUT.
///
/// factor() copies A's values (so later changes to A do not alter the operator of the next solves)
/// and computes the ILUT preconditioner. solve() starts from x = 0 and succeeds iff the TRUE
/// relative residual ‖b − A x‖₂ ≤ rel_tol · ‖b‖₂ (recomputed after the iteration, not the
/// recursively updated one, nor GMRES's left-preconditioned one). When Eigen's own test has passed
/// but the true residual has not, the method continues from x with its tolerance tightened by the
/// observed ratio (BiCGSTAB: at most 4 rounds; GMRES: checked at every restart; max_iters in
/// total). Otherwise solve() returns Recoverable
/// with the achieved residual and the iteration count in last_error(). No pivot order is chosen,
/// so stats().full_factorizations stays 0; stats().iterations accumulates the Krylov iterations.
#include <memory>
#include <string>
#include <vector>

#include "para/solve/linear_solver.hpp"

namespace para {

class IterativeSolver final : public LinearSolver {
 public:
  enum class Method { BiCGSTAB, GMRES };
  /// ILUT defaults from the demo scene's step Jacobian (40 cells, 5082 DOFs, indefinite): with
  /// (fill 20, drop 1e-5) BiCGSTAB needs ~6 iterations and GMRES(30) ~21; with (10, 1e-4) ~40 and
  /// ~60; with fill ≤ 5 neither converges in 1000 iterations.
  struct Options {
    Method method = Method::BiCGSTAB;
    double rel_tol = 1e-10;  ///< on ‖b − A x‖₂ / ‖b‖₂
    int max_iters = 1000;    ///< Krylov iterations per solve (GMRES: inner iterations in total)
    int fill_factor = 20;    ///< ILUT: keep ≤ fill_factor · nnz(A)/(2n) entries per row of L̃ and of Ũ
    double drop_tol = 1e-5;  ///< ILUT: drop entries below drop_tol · ‖row‖₂
    int restart = 30;        ///< GMRES(m): Krylov dimension between restarts
  };

  /// BiCGSTAB + ILUT with the default Options.
  IterativeSolver();
  explicit IterativeSolver(Options o);
  ~IterativeSolver() override;
  IterativeSolver(const IterativeSolver&) = delete;
  IterativeSolver& operator=(const IterativeSolver&) = delete;

  /// "iterative".
  std::string_view name() const override { return "iterative"; }
  /// Allocates the value copy and computes the ILUT fill-reducing ordering (AMD on A + Aᵀ), once.
  Status analyze(const SparsityPattern& p) override;
  /// Copies A's values and computes the ILUT preconditioner. Recoverable on a non-finite entry or
  /// a zero row.
  Status factor(const PatternMatrix& A) override;
  /// x = A⁻¹ b by the Krylov method from x = 0; Recoverable (with the achieved relative residual
  /// in last_error()) if rel_tol is not reached within max_iters.
  Status solve(const Vec& b, Vec& x) override;
  /// Counts of analyses, preconditioner set-ups (factorizations), solves and Krylov iterations.
  const LinearSolverStats& stats() const override { return stats_; }
  /// Why the last analyze/factor/solve failed; empty after a success.
  std::string last_error() const override { return error_; }

  /// Krylov iterations of the last solve.
  int last_iterations() const { return last_iterations_; }
  /// True relative residual ‖b − A x‖₂ / ‖b‖₂ of the last solve.
  double last_residual() const { return last_residual_; }
  /// The options it was built with.
  const Options& options() const { return opt_; }

 private:
  struct Krylov;  ///< the Eigen solver objects (they hold the ILUT factors)

  Status fail(Status s, std::string msg);

  Options opt_;
  std::unique_ptr<Krylov> krylov_;
  const SparsityPattern* pattern_ = nullptr;
  std::vector<double> values_;  ///< the operator of the solves: A's values at the last factor()
  Vec r_;                       ///< residual work vector
  int n_ = 0, nnz_ = 0;
  bool factored_ = false;
  int last_iterations_ = 0;
  double last_residual_ = 0;
  LinearSolverStats stats_;
  std::string error_;
};

}  // namespace para
