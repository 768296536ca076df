#pragma once
/// What a time integrator is, and what an implicit step hands to a nonlinear solver.
/// Implementations live in integrators/ and see only the Model interface.
///
/// Contract of a step (docs/architecture.md §2.5): `step(s, dt)` either advances `s` to s.t + dt_taken
/// and returns Ok, or returns Recoverable / Fatal with `s` unchanged and the reason in `note`.
/// An unconverged implicit step is never returned as Ok.
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "para/model.hpp"
#include "para/params.hpp"  // ParamSet
#include "para/solve/nonlinear_solver.hpp"
#include "para/state.hpp"
#include "para/status.hpp"

namespace para {

/// Work done in one step (or accumulated over a run).
struct StepStats {
  int newton_iters = 0;
  int residual_evals = 0;
  int jacobian_evals = 0;
  int factorizations = 0;
  int linear_iters = 0;
  int solves = 0;
  int rejected = 0;  ///< step attempts cut back inside this step
  // Integrators with their own step control (IDA) report these as such:
  int internal_steps = 0;    ///< internal steps taken
  int error_test_fails = 0;  ///< local error-test failures
  int nonlinear_fails = 0;   ///< nonlinear (Newton) convergence failures
  int order = 0;             ///< method order of the last internal step (0: fixed-order scheme)
  double t_assembly = 0, t_factor = 0, t_solve = 0;  ///< seconds
  /// Field-by-field sum.
  StepStats& operator+=(const StepStats& o);
};

/// Adds the work reported by one nonlinear solve (iterations, evaluations, factorizations,
/// linear iterations, phase times) to `s`; each Newton iteration counts as one linear solve.
void add_solve_report(StepStats& s, const SolveReport& r);

struct StepResult {
  Status status = Status::Ok;
  double dt_taken = 0;
  StepStats stats;
  std::string note;  ///< reason for a non-Ok status, or a warning on an Ok step
  /// The attempt produced a non-finite state or force (a blow-up, not a Newton failure).
  bool nonfinite = false;
};

/// What an integrator keeps between steps beyond (t, u, v, a), for a checkpoint: named arrays
/// (scalars as arrays of one), written and read back bit for bit (docs/run-file.md, /checkpoint).
using IntegratorState = std::map<std::string, std::vector<double>, std::less<>>;

/// Advances a State of a Model.
class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string_view name() const = 0;
  /// Bind to `model` and make `s` consistent (s.a from r(t0, u0, v0, a) = 0). Call again to restart.
  virtual Status init(const Model& model, State& s) = 0;
  /// Why the last init() failed (empty after a successful one).
  virtual std::string init_note() const { return {}; }
  /// A cancellation check for the integrator's inner iterations (Newton); the run loop sets it
  /// for the length of a run. Integrators without such iterations ignore it.
  virtual void set_cancel(CancelCheck check) { (void)check; }
  /// One step from s.t to s.t + dt. On Ok, s is at s.t + dt_taken; otherwise s is unchanged.
  virtual StepResult step(State& s, double dt) = 0;
  /// Resolved parameters and properties (β, γ, order, stability), for logs and HDF5.
  virtual ParamSet describe() const = 0;
  /// The largest step the integrator's own stability rule admits, valid after init() (s):
  /// +∞ for the unconditionally stable schemes. The driver's default step is at most this, and a
  /// requested step above it is refused (central difference: safety · Δt_crit).
  virtual double stable_step() const { return std::numeric_limits<double>::infinity(); }
  /// The state beyond (t, u, v, a) a continuation needs to take the same steps as an
  /// uninterrupted run (valid after init()); empty for schemes that need none.
  virtual IntegratorState save_state() const { return {}; }
  /// A continuation from a checkpoint: called after init() at the checkpoint's (t, u, v) and the
  /// checkpoint's a put back into the state, with what save_state() returned then. Throws
  /// InputError naming the entry if one is missing or has the wrong size.
  virtual void load_state(const IntegratorState& saved) { (void)saved; }
};

/// The entry `name` of `saved` with `size` values; throws InputError naming the integrator and the
/// entry if it is missing or has another size.
const std::vector<double>& saved_entry(const IntegratorState& saved, std::string_view integrator,
                                       std::string_view name, std::size_t size);

}  // namespace para
