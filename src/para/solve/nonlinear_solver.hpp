#pragma once
/// g(x) = 0 with its Jacobian on a fixed pattern: what an implicit step hands to a nonlinear
/// solver (the in-house NewtonSolver, or KINSOL in integrators/sundials/).
#include <limits>
#include <string>
#include <vector>

#include "para/cancel.hpp"
#include "para/sparse/sparsity.hpp"
#include "para/status.hpp"
#include "para/types.hpp"

namespace para {

class NonlinearSystem {
 public:
  virtual ~NonlinearSystem() = default;
  virtual const SparsityPattern& pattern() const = 0;
  /// g(x). Recoverable on a non-finite value or a collapsed element.
  virtual Status eval(const Vec& x, Vec& g) = 0;
  /// J = ∂g/∂x at x (values only; the pattern is fixed).
  virtual Status eval_jacobian(const Vec& x, PatternMatrix& J) = 0;
  /// What eval_with_jacobian() reports: the residual's status and the Jacobian's (Ok if not
  /// evaluated because g failed).
  struct EvalStatus {
    Status g = Status::Ok;
    Status J = Status::Ok;
  };
  /// g(x) and J(x), in one pass where the system can (default: eval, then eval_jacobian if g is
  /// Ok), each with its own status.
  virtual EvalStatus eval_with_jacobian(const Vec& x, Vec& g, PatternMatrix& J) {
    EvalStatus s;
    s.g = eval(x, g);
    if (s.g == Status::Ok) s.J = eval_jacobian(x, J);
    return s;
  }
  /// Scale of x (a length) and of g (a force) for the convergence tests: the solver converges when
  /// ‖g‖∞ ≤ tol_g · g_scale and ‖Δx‖∞ ≤ tol_x · x_scale. Systems state how they choose them. A
  /// system may take g_scale from g at the initial guess: solvers read it after their first
  /// evaluation there, or call prepare_scales() first.
  virtual double x_scale() const { return 1.0; }
  virtual double g_scale() const { return 1.0; }
  /// For a solver that needs g_scale() before evaluating anything (KINSOL): a system whose force
  /// scale comes from g(x₀) evaluates it here. Default: nothing to do.
  virtual void prepare_scales() {}
  /// What J's coefficients depend on besides the state (an implicit step: c_a, set by the step
  /// size): a solver may keep a factorization from one solve for the next (jacobian_lag) only
  /// while this stays equal. NaN (the default): never.
  virtual double jacobian_signature() const { return std::numeric_limits<double>::quiet_NaN(); }
};

struct SolveReport {
  Status status = Status::Ok;
  int iterations = 0;
  int residual_evals = 0;
  int jacobian_evals = 0;
  int factorizations = 0;
  int linear_iters = 0;
  double residual_norm = 0;   ///< ‖g‖∞ at exit
  double increment_norm = 0;  ///< ‖Δx‖∞ of the last iteration
  double t_assembly = 0, t_factor = 0, t_solve = 0;
  /// ‖g‖∞ per iteration (first entry: the initial guess); a Newton solve retried after a failure
  /// on kept factors (jacobian_lag) has one such block per attempt.
  std::vector<double> residual_history;
  std::string note;  ///< why it failed
  /// Adds another attempt's counters and times (iterations, evaluations, factorizations,
  /// linear iterations, seconds) to these.
  void add_work(const SolveReport& other) {
    iterations += other.iterations;
    residual_evals += other.residual_evals;
    jacobian_evals += other.jacobian_evals;
    factorizations += other.factorizations;
    linear_iters += other.linear_iters;
    t_assembly += other.t_assembly;
    t_factor += other.t_factor;
    t_solve += other.t_solve;
  }
};

class NonlinearSolver {
 public:
  virtual ~NonlinearSolver() = default;
  /// Solves in place from the initial guess x. Never silent: a non-converged solve returns
  /// Recoverable with the reason in `note`.
  virtual SolveReport solve(NonlinearSystem& sys, Vec& x) = 0;
  /// A cancellation check asked between iterations (a cancelled solve returns Recoverable with
  /// a note saying so). Solvers that cannot be interrupted ignore it.
  virtual void set_cancel(CancelCheck check) { (void)check; }
  /// The linear solver its iterations use ("klu", "umfpack", ...; with linear_solver = auto the
  /// one chosen once a pattern was analyzed), empty if it has none of its own.
  virtual std::string linear_solver_name() const { return {}; }
  /// What the solver carries from one solve to the next and a continuation must restore to
  /// repeat the run bit for bit (NewtonSolver: the rate test's quadratic constant and, with
  /// jacobian_lag, the kept factorization's matrix); empty if none.
  virtual std::vector<double> save_state() const { return {}; }
  /// Restores save_state(); the next solve, of whichever system, continues with it.
  virtual void load_state(const std::vector<double>& saved) { (void)saved; }
};

}  // namespace para
