#pragma once
/// Newton's method for g(x) = 0 on a fixed sparsity pattern:
///   J(x_k) Δx_k = −g(x_k),   x_{k+1} = x_k + λ_k Δx_k,
/// with λ_k = 1 (plain Newton) or, with line search, the first λ ∈ {1, ½, ¼, …} (at most
/// max_backtracks halvings) that satisfies Armijo's condition on the merit f = ½‖g‖₂²,
///   f(x_k + λ Δx_k) ≤ (1 − 2 c λ) f(x_k),   c = 10⁻⁴
/// (−2 f(x_k) is f's slope along the Newton direction, ∇fᵀΔx = gᵀ J Δx = −‖g‖²). A trial point whose
/// evaluation is Recoverable (an inverted element, a non-finite value) is treated as a failed trial.
/// With reuse_jacobian (modified Newton) J is evaluated and factored once per solve, at x_0.
/// Ref: J. E. Dennis, R. B. Schnabel (1996), "Numerical Methods for Unconstrained Optimization and
/// Nonlinear Equations", SIAM, §6.3 (backtracking line search, Alg. A6.3.1).
///
/// Convergence requires BOTH  ‖g(x_{k+1})‖∞ ≤ residual_tol · sys.g_scale()  AND
/// ‖λ_k Δx_k‖∞ ≤ increment_tol · sys.x_scale(): the system supplies the scales (e.g. a force scale
/// and a length scale), so the tolerances are relative and unit-free. Hence at least one iteration
/// is always done. With increment_estimate (default off), when ‖g(x_{k+1})‖ is small but the step
/// that led there was not (quadratic convergence: the last step is large, the next one tiny), the
/// next increment is estimated with the factors already at hand, δ = J(x_k)⁻¹ g(x_{k+1}) (one
/// solve, no factorization); when ‖δ‖∞ ≤ increment_tol · x_scale the solve ends at x_{k+1} − δ,
/// with increment_norm = ‖δ‖∞ and residual_norm that of x_{k+1}, the last point evaluated.
/// J(x_k) differs from J(x_{k+1}) by O(‖Δx_k‖), so δ is the next Newton step up to a relative
/// O(‖Δx_k‖): this saves the factorization a confirming step would cost. Measured: 13 % fewer
/// iterations on the ring-slot smoke run and 5 % on the cross's, but the full ring-slot run takes
/// 34 % more (23 761, with 146 rejected steps instead of 29) and the parafoil smoke run 2.2 times
/// the steps: accepting the less refined state makes the slack-line and wrinkling steps that
/// follow harder. Hence off by default.
/// With rate_test (the default) the increment condition may also be met by an estimate of the
/// error left in x_{k+1} from the convergence rate (as SUNDIALS' IDA and CVODE converge):
///   ρ / (1 − ρ) · ‖Δx_k‖ ≤ increment_tol · x_scale   (ρ < 1),
/// the bound of a contraction with rate ρ on ‖x* − x_{k+1}‖, where ρ = ‖Δx_k‖ / ‖Δx_{k−1}‖ from
/// the second iteration on. In the first iteration the rate is predicted from Newton's quadratic
/// convergence, ρ = C ‖Δx_1‖ with C = max ‖Δx_j‖ / ‖Δx_{j−1}‖² over the iterations of the last
/// converged solve of the same system (carried from solve to solve; reset by a failed solve, a
/// new pattern or another system object, e.g. the consistent-acceleration solve): a
/// step whose predictor is nearly right then ends after one factorization instead of two. The
/// residual test is unchanged.
/// Ref: A. C. Hindmarsh et al. (2005), "SUNDIALS: Suite of nonlinear and differential/algebraic
/// equation solvers", ACM TOMS 31(3) 363–396, §4 (IDA's Newton convergence test); C. T. Kelley
/// (1995), "Iterative Methods for Linear and Nonlinear Equations", SIAM, §5.1 (‖e_{k+1}‖ ≤ C ‖e_k‖²).
/// With jacobian_lag = m > 0 (default 0) a solve may start from the factorization of an earlier
/// solve of the same system object — at most m solves old, and only while the system's
/// jacobian_signature() (an implicit step's c_a, i.e. its h) is unchanged: modified Newton
/// across steps, as IDA and CVODE keep their Jacobian. Its iterations converge linearly, so the
/// first one is never accepted by a rate prediction, and as soon as ‖Δx_k‖/‖Δx_{k−1}‖ >
/// jacobian_lag_rate or at iteration jacobian_lag_iters the solve refactors at its current
/// iterate and goes on with full Newton. A solve that fails on kept factors is tried once more
/// from the same initial guess with fresh ones (its report sums both attempts), so that the step
/// is cut only where full Newton fails too. A failed solve drops the kept factors. A continuation
/// (restart) factors the kept J again (save_state carries it), so a lagged run is repeated bit for
/// bit across a restart.
/// With lag_gmres the kept factors only precondition: every iteration evaluates J(x_k) and solves
/// J(x_k) Δx_k = −g(x_k) by right-preconditioned GMRES (PreconditionedGmres) to
/// ‖J Δx_k + g‖₂ ≤ lag_gmres_tol · ‖g‖₂, so the iteration stays Newton's to that factor (an inexact
/// Newton method with the constant forcing term lag_gmres_tol: q-linear with a rate of about
/// lag_gmres_tol once the quadratic term has died out, at 1e-8 not to be told apart from Newton's in
/// the increments the tests see; the rate test and its constant are used as for full Newton); when
/// GMRES does not get there within lag_gmres_iters vectors, J(x_k) is
/// factored (these become the kept factors) and solved directly. A factorization then costs a
/// few triangular solves and sparse products instead of a numeric factorization per iteration.
/// No retry is needed: the iterates do not depend on how old the factors are. The kept factors are
/// used whatever the step size (jacobian_signature()) they were factored at, but only for a system
/// with a finite signature (what a checkpoint carries). lag_gmres excludes reuse_jacobian and
/// increment_estimate (both would solve with the kept factors), and jacobian_lag_rate and
/// jacobian_lag_iters (the chord iteration's refactor rule) do not apply to it.
/// Ref: R. S. Dembo, S. C. Eisenstat, T. Steihaug (1982), "Inexact Newton methods", SIAM J. Numer.
/// Anal. 19(2) 400–408; P. N. Brown, A. C. Hindmarsh (1989), "Reduced storage matrix methods in
/// stiff ODE systems", Appl. Math. Comput. 31 40–91 (Newton–Krylov with a lagged preconditioner).
/// Anything else is reported, never silent: no convergence within max_iters, a non-finite g or Δx,
/// a Recoverable evaluation, a failed factorization or linear solve, or a failed line search give
/// SolveReport::status = Recoverable with a note; a Fatal evaluation gives Fatal. On failure x holds
/// the last iterate (callers keep their own copy of the state).
///
/// One pass for g and J: the first iteration asks for g(x₀) and J(x₀) together
/// (sys.eval_with_jacobian) unless it starts on kept chord factors, and so does every later one
/// without line search whose increment cannot pass the increment test (the next iteration then
/// needs J(x_{k+1}): full Newton, lag_gmres, or a chord iteration whose rate already calls for a
/// refactor — known from the increment before g; not another chord iteration, not
/// increment_estimate).
/// The iterates are those of separate requests (a system's one pass gives the g its eval gives);
/// g alone is asked for where the solve may end, and in the last allowed iteration. Only the
/// counters of a failed or cancelled attempt may differ (a J assembled for an iteration that
/// does not come). Measured on the default runs (side by side, the same iterates): the
/// ring-slot's assembly −7 %, the cross's −22 % (docs/performance.md §5).
///
/// The linear solver is analyzed on the system's pattern on first use and again whenever a system
/// with another pattern object comes; J and the work vectors are allocated then, not per solve or
/// per iteration. The pattern must outlive its use by the solver.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "para/solve/linear_solver.hpp"
#include "para/solve/nonlinear_solver.hpp"
#include "para/solve/preconditioned_gmres.hpp"

namespace para {

struct NewtonOptions {
  int max_iters = 25;
  double residual_tol = 1e-8;    ///< on ‖g‖∞ / sys.g_scale()
  double increment_tol = 1e-10;  ///< on ‖Δx‖∞ / sys.x_scale()
  bool line_search = false;      ///< backtracking (Armijo, halving) on ½‖g‖²
  int max_backtracks = 8;
  bool reuse_jacobian = false;  ///< modified Newton: factor once per solve
  /// Accept x_{k+1} − δ when ‖g‖ is small and the next increment δ, estimated with the current
  /// factors, is small (no confirming factorization); off: a full confirming Newton step.
  bool increment_estimate = false;
  /// Also accept when the rate estimate bounds the remaining error (class comment); off: the
  /// increment itself must be below the tolerance.
  bool rate_test = true;
  /// Keep a factorization for up to this many further solves of the same system while its
  /// jacobian_signature() is unchanged (0: every solve factors; class comment).
  int jacobian_lag = 0;
  /// With old factors: refactor (at the current iterate) once ‖Δx_k‖/‖Δx_{k−1}‖ exceeds this,
  /// or at iteration jacobian_lag_iters.
  double jacobian_lag_rate = 0.3;
  int jacobian_lag_iters = 5;
  /// With jacobian_lag: false (chord), modified Newton on the kept factors; true, J is evaluated
  /// at every iterate and J Δx = −g solved by GMRES preconditioned with the kept factors, to
  /// ‖J Δx + g‖₂ ≤ lag_gmres_tol ‖g‖₂ within lag_gmres_iters Krylov vectors, else J is factored
  /// there and solved directly (class comment).
  bool lag_gmres = false;
  double lag_gmres_tol = 1e-8;
  int lag_gmres_iters = 8;
};

class NewtonSolver final : public NonlinearSolver {
 public:
  /// Takes ownership of the linear solver; throws InputError on a null solver or bad options
  /// ("NewtonSolver: " and options_problem()).
  NewtonSolver(NewtonOptions o, std::unique_ptr<LinearSolver> linear);
  /// What is wrong with the options (a value out of range, or a combination that cannot work,
  /// named by the options' names), or empty: the constructor's check, for callers that name the
  /// options their own way (the integrator registry).
  static std::string options_problem(const NewtonOptions& o);

  /// Solves g(x) = 0 in place from the initial guess x (see the class comment for the outcomes).
  SolveReport solve(NonlinearSystem& sys, Vec& x) override;
  /// Asked before every iteration: true ends the solve (Recoverable, "Newton: cancelled ...").
  void set_cancel(CancelCheck check) override { cancelled_ = std::move(check); }

  std::string linear_solver_name() const override { return std::string(linear_->name()); }
  /// {C} (rate_test's carried quadratic constant; −1: none) and, with jacobian_lag while factors
  /// are kept for a step system with solves left on them, {signature, solves since, J's
  /// values}: load_state() makes the next solve factor that J again, so a continuation takes the
  /// same iterations as the uninterrupted run. Always as the last converged solve left it (a
  /// cancelled or failed solve does not change it), or as load_state() brought it.
  std::vector<double> save_state() const override;
  /// Throws InputError on a malformed state (size, a NaN constant, a signature that is not
  /// finite, a solve count outside [0, jacobian_lag), a Jacobian of another size than the bound
  /// pattern's).
  void load_state(const std::vector<double>& saved) override;
  /// The options it was built with.
  const NewtonOptions& options() const { return opt_; }
  /// The linear solver (its stats accumulate over all solves).
  const LinearSolver& linear_solver() const { return *linear_; }

 private:
  /// (Re)analyzes the linear solver and sizes J and the work vectors for pattern p.
  Status bind(const SparsityPattern& p, std::string& note);
  /// One attempt of solve() (solve() retries a failed attempt that started on kept factors).
  SolveReport solve_once(NonlinearSystem& sys, Vec& x);
  /// After a converged solve: what save_state() carries (`factored`: J_ holds new factors' matrix).
  void commit(bool factored);

  NewtonOptions opt_;
  CancelCheck cancelled_;
  std::unique_ptr<LinearSolver> linear_;
  const SparsityPattern* pattern_ = nullptr;
  std::uint64_t pattern_identity_ = 0;  ///< with pattern_: detects another structure at the same address
  PatternMatrix J_;
  Vec g_, dx_, x_trial_, g_trial_;
  /// C of the last converged solve (rate_test, class comment), in units of 1/x_scale; infinite:
  /// none measured.
  double carried_newton_constant_ = std::numeric_limits<double>::infinity();
  const NonlinearSystem* last_system_ = nullptr;  ///< whose solve measured carried_newton_constant_
  // jacobian_lag: the factors the linear solver holds, whose system and signature, solves since.
  bool lag_valid_ = false;
  const NonlinearSystem* lag_system_ = nullptr;
  double lag_signature_ = 0;
  int lag_solves_ = 0;
  bool adopt_next_system_ = false;  ///< after load_state(): the next system keeps C
  bool restore_pending_ = false;    ///< after load_state(): the next solve factors committed_J_ first
  Vec x_start_;                     ///< jacobian_lag: the initial guess, for the retry
  // save_state(): the state after the last converged solve (or as load_state() brought it).
  double committed_C_ = std::numeric_limits<double>::infinity();
  bool committed_lag_ = false;
  double committed_signature_ = 0;
  int committed_solves_ = 0;
  std::vector<double> committed_J_;
  std::vector<double> factored_J_;  ///< lag_gmres: the values the kept factors factor (J_ moves on)
  PreconditionedGmres gmres_;
  bool started_stale_ = false;  ///< the last attempt started on kept factors
};

}  // namespace para
