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
#include <utility>
#include <vector>

#include "para/model.hpp"
#include "para/params.hpp"  // ParamSet
#include "para/solve/nonlinear_solver.hpp"
#include "para/state.hpp"
#include "para/status.hpp"
#include "para/step_control.hpp"

namespace para {

/// Work done in one step (or accumulated over a run). Every field is a counter of the table
/// step_counters() below, which the accumulation, the run file, the checkpoint, the summary row
/// and the JSON summary are all made from: a new counter is a field here and a line there.
struct StepStats {
  int newton_iters = 0;
  int residual_evals = 0;
  int jacobian_evals = 0;
  int factorizations = 0;
  int linear_iters = 0;
  int solves = 0;
  int rejected = 0;  ///< step attempts cut back inside this step
  // Integrators with their own step control (IDA) report these as such:
  int internal_steps = 0;         ///< internal steps taken
  int error_test_fails = 0;       ///< local error-test failures
  int nonlinear_fails = 0;        ///< nonlinear (Newton) convergence failures
  int order = 0;                  ///< method order of the last internal step (0: fixed-order scheme)
  double last_internal_step = 0;  ///< size of the last internal step (s; 0: none)
  double t_assembly = 0, t_factor = 0, t_solve = 0;  ///< seconds
  /// Per step_counters(): sums, and the latest non-zero value of the "latest" counters.
  StepStats& operator+=(const StepStats& o);
};

/// One counter of StepStats, with what it means and where it is shown.
struct CounterSpec {
  enum class Merge { Sum, Latest };  ///< over steps: summed, or the latest non-zero value
  std::string_view name;             ///< /stats/<name>, total.<name> (Sum only), the JSON summary's key
  std::string_view unit;             ///< "1" (a count) or "s"
  std::string_view meaning;          ///< for the docs (docs/run-file.md lists the table)
  Merge merge = Merge::Sum;
  int StepStats::*count = nullptr;     ///< an int counter, or
  double StepStats::*value = nullptr;  ///< a real one
  std::string_view summary_group;      ///< the JSON summary's group: "counters" or "timing"
  std::string_view summary_key;        ///< its key there
  std::string_view column;             ///< heading in the summary row ("": not in the row)
  /// In the summary's "own step control" line (integrators with their own step control): the
  /// phrase after (Sum) or before (Latest) the value, "": not in the line.
  std::string_view own_step_phrase;
};

/// The counters, in the order of the run file's /stats and the summary row.
const std::vector<CounterSpec>& step_counters();

/// The table as the Markdown table docs/run-file.md shows (tests/test_counters.cpp keeps the two
/// equal).
std::string counters_markdown();

/// The value of counter `c` in `s` (an int counter as a double).
double counter_value(const StepStats& s, const CounterSpec& c);
/// Sets counter `c` of `s` (an int counter from a double that holds an integer).
void set_counter(StepStats& s, const CounterSpec& c, double value);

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

/// Advances a State of a Model. A virtual added here is forwarded in ForwardingIntegrator (and
/// checked by the SpyIntegrator test of tests/test_run_loop.cpp).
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
  /// The works of the step just taken from `before` to `after` as the scheme applies the forces
  /// (a discrete-gradient scheme: exact, EnergyLedger::update takes them); false: the scheme has
  /// none of its own and the ledger integrates the powers by the trapezoidal rule.
  virtual bool step_works(const State& before, const State& after, StepWorks& w) const {
    (void)before, (void)after, (void)w;
    return false;
  }
  /// Asks the scheme to keep, from each step's own force evaluation at the new state, the
  /// configuration energy parts (Model::residual_with_energy) for the ledger. Central difference
  /// evaluates them at the new state with v_{n+½}; the Newmark family, where its residual is at
  /// the new state (α_f = 0: Newmark, generalized-α at ρ∞ = 0, HHT at ρ∞ = 1), at its accepted
  /// iterate if that was a residual evaluation; other schemes and settings ignore it.
  virtual void want_energy_parts(bool on) { (void)on; }
  /// Those parts, if the last successful step() evaluated them at time t (the new state's);
  /// nullptr otherwise (the ledger evaluates them itself).
  virtual const EnergyParts* step_energy_parts(double t) const {
    (void)t;
    return nullptr;
  }
  /// Whether the parts step_energy_parts() offers were evaluated at the new state's velocity
  /// itself, so that their velocity parts (KE, f_drag, f_damp) are the state's too (Newmark:
  /// r at v_{n+1}); false where the step's force pass had another velocity (central difference:
  /// v_{n+½}) and the ledger adds the velocity parts itself.
  virtual bool step_energy_parts_whole() const { return false; }
  /// Whether local_error() gives an estimate (then the run loop can control the step by it).
  virtual bool has_local_error() const { return false; }
  /// Whether a step is one nonlinear solve whose iterations StepStats::newton_iters counts (the
  /// one-step implicit schemes): what RunControl::grow_max_iters compares. False for schemes
  /// without Newton, with internal steps of their own (IDA) or with load increments (static).
  virtual bool step_is_one_solve() const { return false; }
  /// The local error of the step just taken from `before` to `after` (an Ok step; the run loop
  /// may still reject it and restart from `before`, so a scheme that has this keeps no state of
  /// its own from step to step beyond the State). e.order = 0: no estimate.
  virtual void local_error(const State& before, const State& after, LocalError& e) const {
    (void)before, (void)after;
    e.order = 0;
  }
};

/// An integrator that forwards every call to another: the base of wrappers that observe or adjust
/// steps (the command line's step counter, tests' recorders). A wrapper overrides what it changes;
/// everything else, including what a scheme offers the run loop (its energy parts, its local
/// error, whether a step is one solve), stays the inner scheme's. A virtual added to Integrator is
/// forwarded here once, not in each wrapper.
class ForwardingIntegrator : public Integrator {
 public:
  explicit ForwardingIntegrator(Integrator& inner) : inner_(inner) {}
  /// Not copyable: a copy would forward to the original's inner scheme, not wrap the original.
  ForwardingIntegrator(const ForwardingIntegrator&) = delete;
  ForwardingIntegrator& operator=(const ForwardingIntegrator&) = delete;
  std::string_view name() const override { return inner_.name(); }
  Status init(const Model& model, State& s) override { return inner_.init(model, s); }
  std::string init_note() const override { return inner_.init_note(); }
  void set_cancel(CancelCheck check) override { inner_.set_cancel(std::move(check)); }
  StepResult step(State& s, double dt) override { return inner_.step(s, dt); }
  ParamSet describe() const override { return inner_.describe(); }
  double stable_step() const override { return inner_.stable_step(); }
  IntegratorState save_state() const override { return inner_.save_state(); }
  void load_state(const IntegratorState& saved) override { inner_.load_state(saved); }
  bool step_works(const State& before, const State& after, StepWorks& w) const override {
    return inner_.step_works(before, after, w);
  }
  void want_energy_parts(bool on) override { inner_.want_energy_parts(on); }
  const EnergyParts* step_energy_parts(double t) const override { return inner_.step_energy_parts(t); }
  bool step_energy_parts_whole() const override { return inner_.step_energy_parts_whole(); }
  bool has_local_error() const override { return inner_.has_local_error(); }
  bool step_is_one_solve() const override { return inner_.step_is_one_solve(); }
  void local_error(const State& before, const State& after, LocalError& e) const override {
    inner_.local_error(before, after, e);
  }

 protected:
  Integrator& inner() { return inner_; }
  const Integrator& inner() const { return inner_; }

 private:
  Integrator& inner_;
};

/// The entry `name` of `saved` with `size` values; throws InputError naming the integrator and the
/// entry if it is missing or has another size.
const std::vector<double>& saved_entry(const IntegratorState& saved, std::string_view integrator,
                                       std::string_view name, std::size_t size);

}  // namespace para
