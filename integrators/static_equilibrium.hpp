#pragma once
/// Quasi-static continuation (`--static`, docs/integrators.md §7): the run's time t ∈ [t0, t_end]
/// is a pseudo-time, the continuation parameter. Each step t_n → t_{n+1} solves the static
/// equilibrium at t_{n+1},
///   g(u) = R(u) − λ(t) (F_p(t, u) + F_g + F_nodal(t)) = 0,   v = a = 0,
/// with every schedule of the scene taken at t (cut lengths, pressure and nodal-load factors) and
/// the load factor λ(t) = min(1, (t − t0)/load_ramp) (λ = 1 throughout for load_ramp = 0).
/// So a run first raises the loads over [t0, t0 + load_ramp] and then follows the scene's own
/// schedules: a two-stage case (own weight, then a change of cut length) is one run. The run
/// loop's step control is the increment control: a failed solve is cut back and retried at half
/// the increment, the increment grows back after good steps (docs/reliability.md, min_dt).
///
/// The solve is Newton with a pseudo-transient regularisation by the mass matrix:
///   (K(u_k) + μ_k M) Δ_k = −g(u_k),   u_{k+1} = u_k + s Δ_k,
/// K = ∂g/∂u (with the follower-pressure load stiffness). μ = 0 is Newton, with backtracking
/// s ∈ {1, ½, …} (at most max_backtracks halvings) until ‖g‖₂ falls. μ > 0 (units 1/s²) is an
/// implicit step of M ü = −g(u) from rest with Δt² = 1/μ: it moves the modes with stiffness
/// below μ M — the slack cable, the flat unstressed membrane, a chain at zero tension, where K
/// alone is singular and ‖g‖ cannot fall to first order (gᵀKΔ = 0 along a zero-stiffness mode) —
/// by about their load over μ m, and leaves the stiff ones Newton's. Such a step is taken unless
/// its residual is not finite or exceeds both ten times the last and g_scale (then μ ← 10 μ): a
/// slack cable pulled taut within the step raises ‖g‖ before the next iterations bring it down.
/// After an accepted step μ ← μ/4 if ‖g‖∞ did not grow (by more than 1 %: along a zero-stiffness
/// mode it stays put until the structure stiffens, and the steps must lengthen), else μ ← 2μ; μ
/// drops to 0 (Newton) below μ_min = 1e-6 μ₀ or once ‖g‖ is within tolerance. μ starts at 0; a
/// singular K or a failed Newton step sets it to the last μ that worked, or
/// μ₀ = regularization · max_i K_ii / max_i M_ii at u_n.
/// Convergence needs ‖g‖∞ ≤ residual_tol · g_scale and a Newton (μ = 0) increment
/// ‖Δ‖∞ ≤ increment_tol · x_scale, so the equilibrium is exact to the tolerances whatever μ did
/// on the way, and the last iterations converge quadratically. Scales: x_scale =
/// max(‖u_n‖∞, length_floor) (m), g_scale = max(f_ref, ‖g(u_n)‖∞) (N) with f_ref = ‖F_ext‖∞ at t0
/// and full load (docs/integrators.md §7).
/// A step that ends with ‖g‖ small but K singular at the equilibrium (a mechanism: a free rigid
/// body, an unrestrained node) is Fatal, naming the DOFs of the near-null mode found by inverse
/// iteration; a solve that does not converge in max_iters is Recoverable (the run loop cuts the
/// increment).
/// Ref: C. T. Kelley & D. E. Keyes (1998), SIAM J. Numer. Anal. 35, 508–523 (pseudo-transient
/// continuation); K. Levenberg (1944), Q. Appl. Math. 2, 164–168 (the μ update); M. A. Crisfield (1991),
/// Non-linear Finite Element Analysis of Solids and Structures, vol. 1, Wiley, ch. 9 (load stepping).
#include <memory>
#include <string>

#include "para/integrator.hpp"
#include "para/solve/linear_solver.hpp"

namespace para {

class StaticEquilibrium final : public Integrator {
 public:
  struct Params {
    double load_ramp = 0;          ///< pseudo-time over which λ rises from 0 to 1 (s); 0: λ = 1
    int max_iters = 100;           ///< iterations per increment
    double residual_tol = 1e-8;    ///< ‖g‖∞ ≤ residual_tol · g_scale
    double increment_tol = 1e-10;  ///< ‖Δ‖∞ ≤ increment_tol · x_scale (a Newton increment)
    int max_backtracks = 8;        ///< halvings of the Newton step before μ is raised
    double regularization = 1e-6;  ///< μ₀ / (max K_ii / max M_ii)
    double length_floor = 1e-3;    ///< floor of x_scale (m)
  };
  /// Throws InputError on an out-of-range parameter. `linear` factors K + μM (not symmetric).
  StaticEquilibrium(Params p, std::unique_ptr<LinearSolver> linear, ParamSet settings = {});

  std::string_view name() const override { return "static"; }
  /// Binds to the model and puts s at rest (v = a = 0); the load ramp starts at s.t.
  Status init(const Model& model, State& s) override;
  std::string init_note() const override { return init_note_; }
  void set_cancel(CancelCheck check) override { cancelled_ = std::move(check); }
  /// The equilibrium at s.t + dt from the start u_n (s unchanged unless Ok).
  StepResult step(State& s, double dt) override;
  ParamSet describe() const override;
  /// The ramp's origin t0 and f_ref.
  IntegratorState save_state() const override { return {{"load_t0", {t0_}}, {"force_reference", {f_ref_}}}; }
  void load_state(const IntegratorState& saved) override;

  /// λ(t) as above.
  double load_factor(double t) const;

 private:
  /// K + μM at u into J_ (unless `assemble` is false: J_ holds it already), factored;
  /// Recoverable (with the solver's reason) if singular.
  Status factor_at(double t, double lf, const Vec& u, double mu, StepResult& res, bool assemble = true);
  /// The DOFs (node, component) carrying most of the near-null mode of K at u, for the message.
  std::string null_mode_dofs(double t, double lf, const Vec& u, double mu, StepResult& res);

  Params p_;
  std::unique_ptr<LinearSolver> linear_;
  ParamSet settings_;
  CancelCheck cancelled_;
  const Model* model_ = nullptr;
  std::string init_note_;
  double t0_ = 0, f_ref_ = 0, m_max_ = 0;
  PatternMatrix J_, M_;
  Vec g_, g_trial_, du_, u_, u_trial_, m_;
};

}  // namespace para
