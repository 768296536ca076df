#pragma once
/// SUNDIALS KINSOL as the nonlinear solver of an implicit step (docs/formulation.md §8: one Newmark,
/// generalized-α or HHT step g(u_{n+1}) = 0, solved with the same Jacobian), so that
/// `--nonlinear kinsol` reuses the integrators' step systems unchanged. KLU (SUNLinSol_KLU) on the
/// system's fixed pattern, KINSOL's line search, full Newton by default (KINSetMaxSetupCalls = 1;
/// modified Newton as an option).
/// Scaling (docs/integrators.md §2.5): KINSOL's residual test is ‖fscale·g‖∞ ≤ fnormtol, so
/// fscale = 1/sys.g_scale() and uscale = 1/sys.x_scale(): fnormtol = residual_tol and
/// scsteptol = increment_tol then mean what NewtonSolver's tolerances mean. Success is KIN_SUCCESS,
/// or KIN_STEP_LT_STPTOL with the scaled residual also below residual_tol; anything else is
/// Recoverable (step cutback) with KINSOL's flag name, or Fatal when the system said so.
/// Ref: Hindmarsh et al. (2005), ACM TOMS 31(3) 363–396; SUNDIALS 6.4 KINSOL guide.
#include <exception>
#include <vector>

#include "para/solve/nonlinear_solver.hpp"
#include "sundials/sundials_util.hpp"

namespace para {

struct KinsolOptions {
  int max_iters = 25;
  double residual_tol = 1e-8;    ///< on ‖g‖∞ / sys.g_scale()
  double increment_tol = 1e-10;  ///< on ‖Δx‖∞ / sys.x_scale()
  bool line_search = true;       ///< KIN_LINESEARCH, else KIN_NONE
  bool modified_newton = false;  ///< Jacobian and factorization kept for up to 10 iterations
};

class KinsolSolver final : public NonlinearSolver {
 public:
  /// Throws InputError on out-of-range options.
  explicit KinsolSolver(KinsolOptions o);
  ~KinsolSolver() override;
  KinsolSolver(const KinsolSolver&) = delete;
  KinsolSolver& operator=(const KinsolSolver&) = delete;

  SolveReport solve(NonlinearSystem& sys, Vec& x) override;
  const KinsolOptions& options() const { return opt_; }

  // Callbacks (public for the C trampolines; not part of the interface).
  int eval_cb(const double* x, double* g);
  int jacobian_cb(const double* x, SUNMatrix J);

 private:
  void bind(NonlinearSystem& sys);

  KinsolOptions opt_;
  NonlinearSystem* sys_ = nullptr;
  const SparsityPattern* pattern_ = nullptr;
  std::uint64_t pattern_identity_ = 0;  ///< SparsityPattern::identity of the bound structure
  int n_ = 0;
  sundials::Context ctx_;
  sundials::Vector x_, uscale_, fscale_;
  sundials::Matrix J_;
  sundials::LinearSolverPtr ls_;
  void* mem_ = nullptr;
  std::exception_ptr parked_;
  std::string message_;  ///< last SUNDIALS error message
  Status last_eval_ = Status::Ok;
  std::vector<sunindextype> colptr_, rowval_;
  Vec xv_, gv_;
  PatternMatrix Jp_;
  double t_assembly_ = 0;
};

}  // namespace para
