#pragma once
/// One implicit step of the Newmark family in the Chung–Hulbert form (docs/formulation.md §8), as the
/// nonlinear system g(x) = 0 in x = u_{n+1} that a NonlinearSolver (Newton, KINSOL) solves:
///   ũ = u_n + h v_n + h²(½ − β) a_n,        ṽ = v_n + h (1 − γ) a_n,
///   a(x) = (x − ũ)/(β h²),                  v(x) = ṽ + γ h a(x),
///   g(x) = r(t_n + (1 − α_f) h,  (1 − α_f) x + α_f u_n,  (1 − α_f) v(x) + α_f v_n,
///            (1 − α_m) a(x) + α_m a_n),
///   ∂g/∂x = J(c_u = 1 − α_f, c_v = (1 − α_f) γ/(β h), c_a = (1 − α_m)/(β h²)).
/// Newmark is α_m = α_f = 0; HHT-α is α_m = 0.
///
/// Initial guess x₀ of Newton (Options::predictor; the scheme and its solution do not depend on
/// it, only the iteration count and, where the residual is not smooth, which nearby root Newton
/// finds):
///   acceleration  x₀ = u_n + h v_n + ½ h² a_n   (the default: a(x₀) = a_n kept, O(h³) on smooth motion)
///   velocity      x₀ = u_n + h v_n
///   displacement  x₀ = u_n
/// No one guess is best on every problem (docs/integrators.md §2.9): where a_n is a transient
/// spike (the cross canopy opening from rest under pressure, a₀ ~ 10³ m/s²) the extrapolation lands
/// far from the solution, in the cubic regime of the membrane energy where Newton contracts only
/// linearly, and u_n needs 3× fewer iterations; where the structure moves fast and smoothly (the
/// ring-slot canopy entering at 30 m/s, a swinging pendulum) the extrapolation is the good guess and
/// u_n or u_n + h v_n make the full ring-slot run 4× dearer, with step cuts.
///
/// Scales for the convergence tests (‖g‖∞ ≤ tol_g · g_scale and ‖Δx‖∞ ≤ tol_x · x_scale), fixed
/// for the step (x_scale in begin_step(), g_scale at the first evaluation at x₀):
///   x_scale = max(‖u_n‖∞, h ‖v_n‖∞, h² ‖a_n‖∞, ℓ_floor)                       (m)
///   g_scale = max(c_a m_max x_scale, ‖g(x₀)‖∞, f_ref)                         (N)
/// with m_max the largest lumped (row-sum) mass, f_ref = ‖F_ext(t0, u0, v0)‖∞ from the Model's
/// energy parts at bind time (gravity, nodal loads, pressure at t0) and ℓ_floor a length below
/// which displacements are not resolved (Options::length_floor, default 1e-3 m).
///  * x_scale is the size of the state: tol_x is a relative precision of u. The floor keeps the
///    increment test above the round-off of the positions when u is still ≈ 0.
///  * c_a m_max x_scale = m_max x_scale (1 − α_m)/(βh²) is the inertial force that moves the
///    heaviest DOF by x_scale within the step. It must be in g_scale: g contains
///    m (x − ũ)/(βh²), whose round-off is ≈ ε c_a m ‖u‖ (docs/integrators.md §2.5), so a force
///    scale without it makes small steps unconvergeable. With it, the residual test reads "the
///    residual moves the heaviest DOF by less than tol_g · x_scale" (KINSOL's fscale = βh²/m).
///  * ‖g(x₀)‖∞, the residual at the initial guess, is the force level of stiffness-dominated
///    (large-h) steps, where c_a is small; f_ref keeps loaded states at rest resolvable.
/// A scale that is too loose is harmless (both tests must pass and the increment test is
/// tight); one below round-off would reject every step. g(x₀) is the solver's own first
/// evaluation (Newton: with J(x₀) in the same element pass when it needs both,
/// eval_with_jacobian), and g_scale is set from it; a solver that needs the scale before (KINSOL,
/// prepare_scales()) has g(x₀) evaluated then and reused by its first evaluation. For KINSOL:
/// uscale = 1/x_scale, fscale = 1/g_scale.
/// Ref: J. Chung & G. M. Hulbert (1993), J. Appl. Mech. 60, 371–375; docs/formulation.md §8.
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "para/integrator.hpp"
#include "para/solve/nonlinear_solver.hpp"

namespace para {

class NewmarkSystem final : public NonlinearSystem {
 public:
  struct Coefficients {
    double gamma = 0.5;
    double beta = 0.25;
    double alpha_m = 0.0;
    double alpha_f = 0.0;
  };
  enum class Predictor { Displacement, Velocity, Acceleration };
  /// The names of Predictor values as the command line spells them.
  static std::string_view predictor_name(Predictor p);
  /// Predictor from its name; throws InputError naming the valid ones.
  static Predictor predictor_from_name(std::string_view name);
  struct Options {
    /// false leaves the follower-pressure load stiffness out of J (symmetric linear solvers;
    /// Newton then iterates on that load).
    bool load_stiffness = true;
    double length_floor = 1e-3;  ///< ℓ_floor (m), > 0
    Predictor predictor = Predictor::Acceleration;
  };

  /// Binds to `model` at the initial state `s` (f_ref from the energy parts there) and sizes
  /// every work vector.
  void bind(const Model& model, const State& s, Coefficients c, Options o);
  /// Predictors, the initial guess x₀ and x_scale for a step of size h from s; g_scale follows
  /// from the first evaluation at x₀ (class comment). Returns Ok. No allocation.
  Status begin_step(const State& s, double h);
  /// x₀ chosen by begin_step() (Options::predictor).
  void initial_guess(Vec& x) const { x = x0_; }
  /// Writes the step's end state for the solution x: u = x, a = a(x), v = v(x), t = t_n + h.
  void finish(const Vec& x, State& s);

  /// The ledger's energy parts from the step's own residual (Integrator::want_energy_parts).
  /// Where g is r at t_{n+1}, u_{n+1} = x and v_{n+1} = v(x) itself (α_f = 0: Newmark,
  /// generalized-α at ρ∞ = 0, HHT at ρ∞ = 1; otherwise r is at an intermediate level) and the
  /// model offers the one-pass path (Model::residual_fills_energy), every eval() fills them from
  /// its element pass, and they are kept if the solver accepts that very x. The residual is the
  /// same bit for bit; the cost is the parts' bookkeeping in each evaluation (and, on a scene
  /// without drag or damping, the general cable loop instead of the forces-only one).
  void want_energy_parts(bool on) { want_parts_ = on; }
  /// Those parts if the last finish() accepted the x of an eval() that filled them and t is the
  /// new state's time; nullptr otherwise (the ledger evaluates them itself).
  const EnergyParts* step_energy_parts(double t) const {
    return parts_valid_ && t == parts_t_ ? &parts_ : nullptr;
  }
  /// Drops them (a step that fails before begin_step() offers none either).
  void forget_energy_parts() { parts_filled_ = parts_valid_ = false; }
  /// Whether those parts were evaluated at the new state's v too: whenever they are offered, as
  /// levels() and finish() compute v(x) = ṽ + γh a(x) by the same expression (α_f = 0 leaves v
  /// unblended), so their velocity parts are the state's.
  bool step_energy_parts_whole() const { return parts_valid_; }

  const SparsityPattern& pattern() const override { return model_->pattern(); }
  Status eval(const Vec& x, Vec& g) override;
  Status eval_jacobian(const Vec& x, PatternMatrix& J) override;
  /// One element pass (Model::residual_and_jacobian); if that pass fails, g alone is evaluated
  /// again to tell the residual's status from the Jacobian's.
  EvalStatus eval_with_jacobian(const Vec& x, Vec& g, PatternMatrix& J) override;
  double x_scale() const override { return x_scale_; }
  /// Valid once g(x₀) was evaluated (the first evaluation at x₀, or prepare_scales()).
  double g_scale() const override { return g_scale_; }
  /// Evaluates g(x₀) if no evaluation at x₀ has yet set g_scale; the next eval() at x₀ reuses it.
  void prepare_scales() override;

  /// The coefficients of J for the current step.
  JacobianCoeffs coeffs() const { return jc_; }
  /// c_a of the step (its h and the scheme's coefficients fix J's mixture of M, C and K).
  double jacobian_signature() const override { return jc_.c_a; }
  /// γ, β, α_m, α_f as bound.
  const Coefficients& coefficients() const { return c_; }
  /// Load-stiffness flag and length floor as bound.
  const Options& options() const { return o_; }
  /// Force scale f_ref (N) found at bind().
  double force_reference() const { return f_ref_; }
  /// Restores f_ref from a checkpoint (bind() at a later state would find another one).
  void set_force_reference(double f_ref) { f_ref_ = f_ref; }

 private:
  /// u_α, v_α, a_α of x into the work vectors.
  void levels(const Vec& x);
  /// g_scale from g(x₀) (its status: a failed evaluation counts as ‖g(x₀)‖ = 0).
  void set_force_scale(Status g0_status, const Vec& g0);

  const Model* model_ = nullptr;
  Coefficients c_;
  JacobianCoeffs jc_;
  Options o_;
  double h_ = 0, t_eval_ = 0, x_scale_ = 1, g_scale_ = 1, f_ref_ = 0, m_max_ = 0;
  Vec x0_, g0_;  ///< initial guess and g(x₀) of prepare_scales(), reused by the first eval()
  Status g0_status_ = Status::Ok;
  bool g0_fresh_ = false;
  bool scale_pending_ = false;  ///< g_scale not yet set from g(x₀) in this step
  Vec m_;                       ///< lumped mass
  Vec u_n_, v_n_, a_n_;         ///< start of the step
  Vec u_tilde_, v_tilde_;       ///< predictors
  Vec u_al_, v_al_, a_al_;      ///< the α-levels at which r is evaluated
  bool want_parts_ = false;
  EnergyParts parts_;  ///< configuration energy parts of the last eval() that filled them, at parts_x_
  Vec parts_x_;        ///< the x at which parts_ were filled
  bool parts_filled_ = false;  ///< parts_ and parts_x_ belong to this step's last evaluation
  bool parts_valid_ = false;   ///< the last accepted x is parts_x_ (at time parts_t_)
  double parts_t_ = 0;         ///< the time of the state they were accepted for
};

/// The consistent start of an implicit integrator: a₀ from r(t0, u0, v0, a₀) = 0, i.e.
///   M a₀ = −r(t0, u0, v0, 0),
/// solved by the integrator's own NonlinearSolver (r is linear in a with ∂r/∂a = M, so Newton
/// converges in one iteration and confirms in the second). The system evaluates
/// g(a) = M a + r₀ with r₀ = r(t0, u0, v0, 0) computed once and M from Model::mass (exactly the
/// model's residual, since r is affine in a), so the round-off of g is relative to ‖r₀‖ and not to
/// the internal forces. Scales: g_scale = ‖r₀‖∞ (N), x_scale = ‖r₀ / m‖∞ (m/s², m the lumped
/// mass), both floored at the smallest normal double. Its Jacobian is M itself.
/// On Ok, s.a holds a₀; otherwise s is unchanged and `note` says why.
Status consistent_acceleration(const Model& model, NonlinearSolver& solver, State& s, StepStats& stats,
                               std::string& note);

/// The implicit step of a scheme whose step is one nonlinear system in x = u_{n+1} (`System`:
/// begin_step(s, h), initial_guess(x), finish(x, s); NewmarkSystem, EnergyMomentumSystem): the
/// checks, one solve from the system's initial guess, the update on success, `s` untouched and
/// the reason on failure. `x` is the caller's work vector.
template <class System>
StepResult solve_implicit_step(System& system, NonlinearSolver& solver, bool bound, State& s, double h,
                               Vec& x) {
  StepResult r;
  if (!bound) {
    r.status = Status::Fatal;
    r.note = "step() before a successful init()";
    return r;
  }
  if (!(std::isfinite(h) && h > 0)) {
    r.status = Status::Fatal;
    r.note = "step size must be finite and > 0";
    return r;
  }
  if (const Status st = system.begin_step(s, h); st != Status::Ok) {
    r.status = st;
    r.note = "residual could not be evaluated at the predictor";
    r.stats.residual_evals = 1;
    return r;
  }
  system.initial_guess(x);
  const SolveReport rep = solver.solve(system, x);
  add_solve_report(r.stats, rep);
  if (rep.status != Status::Ok) {
    r.status = rep.status;
    r.note = rep.note.empty() ? std::string("nonlinear solve failed") : rep.note;
    return r;
  }
  if (!x.allFinite()) {  // a solver must not report Ok on this; never accept it
    r.status = Status::Recoverable;
    r.note = "nonlinear solve returned a non-finite solution";
    return r;
  }
  system.finish(x, s);
  r.dt_taken = h;
  return r;
}

/// The start of Newton shared by the one-system implicit steps (NewmarkSystem, EnergyMomentumSystem):
/// writes the predictor's x₀ (u_n, u_n + h v_n, or u_n + h v_n + ½h² a_n) and returns the length
/// scale x_scale = max(‖u_n‖∞, h‖v_n‖∞, h²‖a_n‖∞, ℓ_floor).
double newton_start(NewmarkSystem::Predictor p, double length_floor, const State& s, double h, Vec& x0);

/// The force scale of Newton's residual test, g_scale = max(inertial, ‖g(x₀)‖∞, f_ref), with
/// ‖g(x₀)‖∞ taken as 0 where g(x₀) could not be evaluated or is not finite (see NewmarkSystem).
double newton_force_scale(Status g0_status, const Vec& g0, double inertial, double f_ref);

/// Checks the initial state's sizes against the model (InputError naming both) and sizes s.a.
void check_initial_state(const Model& model, State& s);

/// {"force_reference": f_ref, "nonlinear_solver": solver.save_state() (if not empty)}.
IntegratorState implicit_state(double force_reference, const NonlinearSolver& solver);
/// Restores implicit_state() into the solver and returns f_ref. A checkpoint written before the
/// solver carried state has no "nonlinear_solver" entry: the solver then starts afresh.
double load_implicit_state(const IntegratorState& saved, std::string_view integrator,
                           NonlinearSolver& solver);

/// With linear_solver = auto in d, records the solver it chose (d["linear_solver_used"]) once
/// init() has analyzed the model's pattern.
void describe_linear_solver(const NonlinearSolver& solver, ParamSet& d);

/// The step shared by Newmark and generalized-α: predictors, one nonlinear solve of the
/// NewmarkSystem, the update on success, the state untouched and the reason on failure.
class NewmarkStepper {
 public:
  explicit NewmarkStepper(std::unique_ptr<NonlinearSolver> solver) : solver_(std::move(solver)) {}
  /// Binds the system and computes the consistent a₀ (consistent_acceleration).
  Status init(const Model& model, State& s, NewmarkSystem::Coefficients c, NewmarkSystem::Options o);
  /// One step of size h (> 0, finite), or Recoverable / Fatal with s unchanged.
  StepResult step(State& s, double h);
  /// Why init() failed (empty after a successful init()).
  const std::string& init_note() const { return init_note_; }
  /// True after a successful init().
  bool bound() const { return bound_; }
  /// The step's nonlinear system (tests, benchmarks, a KINSOL solver's scaling).
  NewmarkSystem& system() { return system_; }
  const NewmarkSystem& system() const { return system_; }
  /// The nonlinear solver the step uses.
  NonlinearSolver& solver() { return *solver_; }
  const NonlinearSolver& solver() const { return *solver_; }
  /// What a step uses beyond (u, v, a): the force scale f_ref of the initial state
  /// ("force_reference") and what the nonlinear solver carries between steps ("nonlinear_solver":
  /// Newton's rate-test constant and, with jacobian_lag, the matrix of its kept factorization,
  /// which a continuation factors again). Otherwise a continuation factorizes afresh (KLU: the
  /// pivots of a fresh factorization of the same matrices).
  IntegratorState save_state() const { return implicit_state(system_.force_reference(), *solver_); }
  /// The local error of the step from `before` to `after` (h = after.t − before.t), from the
  /// difference of the scheme's update and the cubic that matches the accelerations at both ends
  /// (Zienkiewicz & Xie 1991):
  ///   e_u = (β + δ/2 − 1/6) h² (ā_{n+1} − ā_n),   e_v = (γ + δ − ½) h (ā_{n+1} − ā_n),
  /// δ = α_m − α_f the shift of the scheme's acceleration variable, a_n ≈ ü(t_n + δh) (Arnold &
  /// Brüls 2007; 0 for Newmark), which sets the error constants, and ā the physical acceleration
  /// of the state, ā = −r(t, u, v, 0)/m_l (m_l the lumped mass), not the scheme's a: at steps
  /// that leave a mode unresolved the scheme's a carries that mode's algorithmic oscillation (with
  /// ρ∞ near 1 it hardly decays, and a smaller retry from the same a_n cannot remove it), which
  /// the state's own acceleration does not. Order 3 (e_v = 0 for the second-order schemes), or 2
  /// where γ + δ ≠ ½ (Newmark γ > ½, first order). The first step from init() starts from the
  /// consistent a₀ = ü(t₀), not from the shifted one, and has the constants of a_n unshifted and
  /// a_{n+1} shifted: e_u = (β(1 + δ) − 1/6) h² Δā, e_v = (γ(1 + δ) − ½) h Δā (order 2 where
  /// δ ≠ 0: the start-up error of generalized-α and HHT, an O(h₀²) error in v that later steps
  /// do not remove). One residual evaluation per step (ā of the step's end;
  /// that of its start is kept from the step before). docs/adaptive-steps.md §1.
  /// Ref: O. C. Zienkiewicz & Y. M. Xie (1991), Earthq. Eng. Struct. Dyn. 20, 871–887;
  ///      M. Arnold & O. Brüls (2007), Multibody Syst. Dyn. 18, 185–202.
  void local_error(const State& before, const State& after, LocalError& e) const;
  /// Restores save_state() after init(); `integrator` names the scheme in errors.
  void load_state(const IntegratorState& saved, std::string_view integrator) {
    start_t_ = std::numeric_limits<double>::quiet_NaN();  // a continuation's a is the scheme's own
    system_.set_force_reference(load_implicit_state(saved, integrator, *solver_));
  }

 private:
  /// ā of a state (see local_error), kept for the last two states asked about.
  const Vec& physical_acceleration(const State& x) const;
  struct PhysicalAcceleration {
    double t = 0;
    Vec u, a;
  };

  std::unique_ptr<NonlinearSolver> solver_;
  NewmarkSystem system_;
  const Model* model_ = nullptr;
  Vec lumped_mass_;
  double start_t_ = 0;  ///< t of init()'s consistent state (NaN after a continuation)
  mutable PhysicalAcceleration physical_[2];
  mutable int next_slot_ = 0;
  mutable Vec zero_;
  Vec x_;
  std::string init_note_;
  bool bound_ = false;
};

}  // namespace para
