#pragma once
/// GMRES on A x = b, preconditioned on the right by a factorization M ≈ A that a LinearSolver
/// holds (A M⁻¹ y = b, x = M⁻¹ y), from x₀ = 0 and without restarts: at most max_iters Krylov
/// vectors. The preconditioned vectors z_j = M⁻¹ v_j are kept (as flexible GMRES keeps them), so
/// x = Σ y_j z_j costs no further solve. Arnoldi with modified Gram–Schmidt, the least-squares
/// problem by Givens rotations; with right preconditioning the rotated residual |γ_{j+1}| is the
/// true residual ‖b − A x_j‖₂ (in exact arithmetic), which the tolerance is set on:
///   ‖b − A x_j‖₂ ≤ rel_tol · ‖b‖₂.
/// What Newton uses it for (newton.hpp, jacobian_lag with lag_gmres): A the Jacobian at the
/// current iterate, M the factors of an earlier one, so each Newton iteration stays a Newton
/// iteration (to rel_tol) without a factorization.
/// Refs: Y. Saad, M. H. Schultz (1986), "GMRES", SIAM J. Sci. Stat. Comput. 7(3) 856–869;
/// Y. Saad (1993), "A flexible inner-outer preconditioned GMRES algorithm", SIAM J. Sci. Comput.
/// 14(2) 461–469; Y. Saad (2003), "Iterative Methods for Sparse Linear Systems", 2nd ed., SIAM,
/// Alg. 6.10 and §9.3.2.
#include <string>
#include <vector>

#include "para/solve/linear_solver.hpp"

namespace para {

class PreconditionedGmres {
 public:
  struct Result {
    bool converged = false;
    int iterations = 0;              ///< Krylov vectors built (= preconditioner solves)
    double relative_residual = 1.0;  ///< the rotated residual over ‖b‖₂
    std::string error;               ///< a failed preconditioner solve, a non-finite value
  };

  /// Work space for systems of n unknowns and up to max_iters Krylov vectors.
  void reserve(int n, int max_iters);
  /// x ≈ A⁻¹ b (x is resized). Converged: the residual bound holds and x is finite; otherwise x
  /// is left unspecified and `error` says why, unless there were merely too few vectors
  /// (max_iters < 1, a non-finite b or x, a failed preconditioner solve, a breakdown). M must hold
  /// a factorization of a matrix of A's size.
  Result solve(const PatternMatrix& A, LinearSolver& M, const Vec& b, Vec& x, double rel_tol, int max_iters);

 private:
  std::vector<Vec> v_, z_;  ///< the Arnoldi basis and its preconditioned vectors
  MatX h_;                  ///< the Hessenberg matrix, rotated to upper triangular in place
  Vec cs_, sn_, gamma_, y_, w_;
};

}  // namespace para
