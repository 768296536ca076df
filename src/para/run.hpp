#pragma once
/// The one time loop for every integrator: output schedule, step cutback, stop on a fatal status.
///
///   t_{k+1} = t_k + h_k,  h_k = min(h, next output time − t_k)   (h the current step)
///   Recoverable step → h ← h/2 and retry from the same state (at most max_cuts in a row);
///   after grow_after accepted steps in a row at a reduced h → h ← min(2h, dt), where with
///   grow_max_iters = N > 0 only a step of at most N Newton iterations counts (a harder one
///   starts the count again), and with grow_hold_max = M > 0 the step doubles anyway after M
///   accepted steps at the same reduced h;
///   Fatal, or more than max_cuts cuts in a row, or a cut below min_dt, or more than
///   max_cuts_in_window cuts among the last cut_window attempts → stop with the reason;
///   max_steps accepted steps, max_newton Newton iterations or max_wall seconds of wall time →
///   stop with the reason.
/// Cancellation (RunControl::cancelled, asked before every step attempt and, through
/// Integrator::set_cancel, by Newton before every iteration) ends the run at the last accepted
/// state, which is passed to the observer as an output if it is not one already.
/// Output times are t0 + k·output_every (computed from k, not accumulated) and t_end; a step is
/// stretched by at most 1e-6·h to land on one instead of leaving a sliver step behind.
/// An unconverged step is never accepted; a step that reports Ok but leaves a non-finite state
/// is treated as Recoverable (the state is restored from a copy taken before the step).
/// The §9 energy ledger is updated after every accepted step.
/// Blow-up detection (RunControl::stability, needs the ledger): after every accepted step,
///   KE + SE > energy_factor · E_in,   E_in = max over the accepted states of
///                                            (KE + SE)_0 + |W_ext| + |W_act|,
/// stops the run as unstable. Physically KE + SE = (KE + SE)_0 + W_ext + W_act + W_drag − W_damp
/// ≤ E_in (drag and damping only remove energy), so a total energy an order of magnitude above
/// what the loads and the actuators supplied is energy the integrator made. A step that leaves
/// a non-finite state is cut back; a run whose cut-backs end on non-finite states is unstable too.
/// Checkpoints (RunObserver::checkpoint, if the observer wants_checkpoints()): the state and
/// everything the loop, the ledger and the integrator carry from step to step, at t0, at the
/// first output at or after every checkpoint_every of simulated time since the last one (0: at
/// every output), at a cancellation and at the end (not after a blow-up). A run given
/// RunControl::resume continues from one exactly as the run that wrote it would have: the same
/// output grid (origin and index), step size, cut-back counters and window, ledger sums, E_in,
/// summary counters (steps, rejected, totals, min_dt, max_energy_error: of the whole run).
/// Adaptive steps (RunControl::adaptive, para/step_control.hpp; docs/adaptive-steps.md): after
/// every Ok step the integrator's local error estimate is measured (scaled error E); E > 1
/// rejects the step (the state is restored, StepStats::error_test_fails counts it) and the
/// controller's ratio sets the retry's step, E ≤ 1 accepts it and sets the next step (≤ dt, the
/// largest step; grow_after does not apply). A Newton failure still halves the step (and counts
/// towards max_cuts); the rejections of both kinds count towards the cut window, and a step
/// below min_dt stops the run. Every attempt is passed to RunObserver::attempt (the run file's /steps).
#include <limits>
#include <string>
#include <vector>

#include "para/cancel.hpp"
#include "para/energy_ledger.hpp"
#include "para/integrator.hpp"
#include "para/model.hpp"
#include "para/state.hpp"

namespace para {

struct RunSummary;

/// Everything a run needs to continue bit for bit from an accepted state (docs/run-file.md,
/// /checkpoint). The schedules ψ(t), η(t), L0(t) are functions of t alone and need no state.
struct RunCheckpoint {
  State state;              ///< t, u, v, a
  double dt = 0;            ///< RunControl::dt as used (the largest step, s)
  double output_every = 0;  ///< RunControl::output_every (s)
  double grid_t0 = 0;       ///< origin of the output grid t0 + k·output_every (s)
  long next_output = 1;     ///< k of the next scheduled output
  double h = 0;             ///< the current step size (s)
  int cuts_in_row = 0;      ///< rejected attempts in a row before this state
  int good_in_row = 0;      ///< accepted steps in a row at a reduced step
  int steps_at_h = 0;  ///< accepted steps since h last changed (at a reduced step; 0 without grow_hold_max)
  std::vector<double> window;  ///< the cut window, oldest first: 1 rejected, 0 accepted attempt
  double e_in = 0;             ///< blow-up detection: the energy supplied so far (J)
  long steps = 0, rejected = 0, outputs = 0;
  StepStats totals;
  double max_energy_error = 0, min_dt = 0, peak_energy_ratio = 0;
  bool energy = false;  ///< the ledger was kept (then `ledger` holds its sums)
  EnergyLedger::Sums ledger;
  IntegratorState integrator;   ///< Integrator::save_state()
  double error_prev = 0;        ///< adaptive steps: the controller's E_(n−1) (0: none)
  bool error_rejected = false;  ///< adaptive steps: the last attempt was rejected
};

struct RunControl {
  double t_end = 0;         ///< end time (s), > s.t
  double dt = 0;            ///< requested (and largest) step (s), > 0
  double output_every = 0;  ///< output interval (s); 0 = after every accepted step
  int max_cuts = 10;        ///< halvings of the step in a row before the run stops
  int grow_after = 4;       ///< accepted steps in a row at a reduced step before it doubles
  /// > 0: a step at a reduced h counts towards grow_after only if it took at most this many
  /// Newton iterations, and a harder one starts the count again, so that a step that needed a cut
  /// is not doubled back while the steps after it still converge slowly (they would fail at the
  /// doubled step and cut again: the ring-slot's snaps, docs/performance.md §3). 0: every
  /// accepted step counts. Time incrementation by iteration counts, as Abaqus grows its increment
  /// only after two consecutive increments converged in fewer than I_G iterations (Abaqus
  /// Analysis User's Guide, "Commonly used control parameters"; here grow_after steps). Like
  /// grow_after, it does not apply to adaptive steps (their controller sets every step).
  int grow_max_iters = 0;
  /// > 0: the bound on that hold — after this many accepted steps at the same reduced h, h
  /// doubles whatever their iterations (a cut or a doubling starts the count again). A snap that
  /// needed the cut passes in a bounded time; a run held far longer than that is held because
  /// its steps keep taking more than grow_max_iters iterations (the ring-slot's smoke mesh with
  /// Newton started from u + Δt v: at Δt/8 from 0.17 s to its end, 7–10 iterations a step,
  /// docs/performance.md §3). If the doubled step fails, the cut comes back. 0: no
  /// bound; otherwise at least grow_after (a bound below it would grow faster than the rule).
  int grow_hold_max = 0;
  long max_steps = 0;  ///< accepted-step limit (0 = none); reaching it stops the run (Fatal)
  /// Newton-iteration limit over the whole run (0 = none): a bound on the work that, unlike
  /// max_wall or a CPU-time limit, does not depend on the machine or its load (Fatal).
  long max_newton = 0;
  /// Smallest step a cut may make (s): a cut below it stops the run (Recoverable). 0: dt·2⁻¹⁰
  /// (the depth max_cuts = 10 halvings reach from dt); with adaptive steps dt·2⁻³⁰ (≈ 1e-9 dt:
  /// the controller goes where the error takes it, dt is only the largest step).
  double min_dt = 0;
  double max_wall = 0;  ///< wall-time limit of the loop (s, 0 = none); reaching it stops the run (Fatal)
  /// Cut-back budget over a window: more than max_cuts_in_window rejected attempts among the
  /// last cut_window attempts stop the run (Recoverable), so that a run that cuts, grows back
  /// and cuts again does not creep on for ever. max_cuts_in_window = 0: no window budget.
  int cut_window = 200;
  int max_cuts_in_window = 100;
  bool energy = true;  ///< keep the §9 ledger
  /// Blow-up detection (see above). enabled = false turns it off for experiments; it is off
  /// too when the ledger is (energy = false), except for the non-finite-state rule.
  struct Stability {
    bool enabled = true;
    double energy_factor = 10;  ///< > 1
  } stability;
  CancelCheck cancelled;  ///< true: stop at the last accepted state (RunSummary::cancelled)
  /// Simulated time between checkpoints (s): one at the first output at or after each interval
  /// since the last; 0 = at every output. Only for an observer that wants_checkpoints().
  double checkpoint_every = 0;
  /// Continue from this checkpoint (not owned): `s` must hold its state, the integrator must be
  /// init()-ed there and load_state()-d, dt and output_every must be its own.
  const RunCheckpoint* resume = nullptr;
  /// Error-controlled steps (off by default); needs an integrator with has_local_error().
  AdaptiveControl adaptive;
};

/// One step attempt of an adaptive run (RunObserver::attempt).
struct StepAttempt {
  enum class Outcome { Failed = -1, ErrorTest = 0, Accepted = 1 };
  double t = 0;   ///< start of the attempt (s)
  double dt = 0;  ///< its size (s)
  /// The scaled local error E (NaN: not measured, the step failed before).
  double error = std::numeric_limits<double>::quiet_NaN();
  Outcome outcome = Outcome::Accepted;
};

/// RunControl::min_dt as used: the given value, or dt·2⁻¹⁰ (adaptive: dt·2⁻³⁰) if 0.
double resolved_min_dt(const RunControl& c);

/// Empty if grow_hold_max = `hold` is in range for `grow_after` (0, or at least grow_after);
/// otherwise why not, for the caller to prefix with what it names (an option, a record).
std::string grow_hold_max_range_error(int hold, int grow_after);

struct RunSummary {
  /// Ok; Fatal (a step returned Fatal, or the step limit); Recoverable (more than max_cuts cuts
  /// in a row: the run stopped at the last accepted state).
  Status status = Status::Ok;
  std::string reason;  ///< why the run stopped early (empty on success)
  long steps = 0;      ///< accepted steps
  long rejected = 0;   ///< step attempts that returned Recoverable (cut back)
  long outputs = 0;    ///< observer calls at output times (including t0 and t_end)
  StepStats totals;    ///< work of all attempts, accepted and rejected
  double max_energy_error = 0;
  double min_dt = 0;     ///< smallest step accepted (s)
  double t_final = 0;    ///< time of the last accepted state (s)
  bool stopped = false;  ///< ended by the observer's stop_reason() before t_end
  /// Ended by RunControl::cancelled (status Fatal, reason "cancelled at t = ..."): the last
  /// accepted state was the last output.
  bool cancelled = false;
  /// Ended by the blow-up detection (status Fatal; the reason says which rule and where).
  bool unstable = false;
  double peak_energy_ratio = 0;  ///< max over the run of (KE + SE) / E_in (0 without the ledger)
};

/// "ok", "recoverable", "fatal", or "unstable" / "interrupted" for runs ended by the blow-up
/// detection / by cancellation: the status word of the log, the run file and the summary.
std::string status_name(const RunSummary& s);

/// Receives the state at output times (t0, every output_every, t_end) and at the end.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  /// At an output time. `last` is the result of the step that reached it (default at t0);
  /// `since_output` the work since the previous output; `energy` the ledger (not started if
  /// RunControl::energy is false).
  virtual void output(const State& s, const StepResult& last, const StepStats& since_output,
                      const EnergyLedger& energy) = 0;
  /// Asked after every output: a non-empty reason ends the run there (status Ok, the reason in
  /// RunSummary::reason, RunSummary::stopped set), e.g. a steady state reached.
  virtual std::string stop_reason() const { return {}; }
  /// Once, after the loop ends (successfully or not), with the final state.
  virtual void end(const State& s, const RunSummary& summary, const EnergyLedger& energy) {
    (void)s, (void)summary, (void)energy;
  }
  /// Whether the loop should make checkpoints for checkpoint() (it costs a copy of the state).
  virtual bool wants_checkpoints() const { return false; }
  /// A checkpoint of the run at an accepted state (see above); the state was just passed to
  /// output(), except the one at the end of a run that stopped between outputs.
  virtual void checkpoint(const RunCheckpoint& cp) { (void)cp; }
  /// Every step attempt of an adaptive run, in order (not called without RunControl::adaptive).
  virtual void attempt(const StepAttempt& a) { (void)a; }
};

/// Runs `integ` (already init()-ed on `model` and `s`) from s.t to c.t_end. Throws InputError on
/// a bad control (t_end ≤ s.t, dt ≤ 0, negative output_every, max_cuts < 0, grow_after < 1,
/// min_dt < 0 or > dt, max_wall < 0, cut_window < 1, max_cuts_in_window < 0,
/// stability.energy_factor ≤ 1, checkpoint_every < 0, an adaptive control out of range or with
/// an integrator without a local error estimate, a resume whose state is not `s`, or whose dt or
/// output_every differ from the control's).
RunSummary run(const Model& model, Integrator& integ, State& s, const RunControl& c,
               RunObserver* observer = nullptr);

}  // namespace para
