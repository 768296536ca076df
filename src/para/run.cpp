#include "para/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>

namespace para {

namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

bool finite_state(const State& s) {
  return s.u.allFinite() && s.v.allFinite() && s.a.allFinite();
}

void copy_state(const State& from, State& to) {
  to.t = from.t;
  to.u = from.u;  // same sizes after the first copy: no allocation
  to.v = from.v;
  to.a = from.a;
}

}  // namespace

std::string status_name(const RunSummary& s) {
  if (s.cancelled) return "interrupted";
  if (s.unstable) return "unstable";
  return std::string(to_string(s.status));
}

std::string grow_hold_max_range_error(int hold, int grow_after) {
  if (hold == 0 || hold >= grow_after) return {};
  return std::to_string(hold) +
         " is out of range (0, or at least grow_after = " + std::to_string(grow_after) +
         ", the steps a doubling needs: a smaller bound would double the step sooner than the rule it "
         "bounds)";
}

double resolved_min_dt(const RunControl& c) {
  return c.min_dt > 0 ? c.min_dt : std::ldexp(c.dt, c.adaptive.enabled ? -30 : -10);
}

RunSummary run(const Model& model, Integrator& integ, State& s, const RunControl& c, RunObserver* observer) {
  if (!(std::isfinite(c.dt) && c.dt > 0)) throw InputError("run: dt must be > 0 (got " + fmt(c.dt) + ")");
  if (!(std::isfinite(c.t_end) && c.t_end > s.t))
    throw InputError("run: t_end must be > t0 = " + fmt(s.t) + " (got " + fmt(c.t_end) + ")");
  if (!(std::isfinite(c.output_every) && c.output_every >= 0))
    throw InputError("run: output_every must be >= 0 (got " + fmt(c.output_every) + ")");
  if (c.max_cuts < 0) throw InputError("run: max_cuts must be >= 0");
  if (c.grow_after < 1) throw InputError("run: grow_after must be >= 1");
  if (c.grow_max_iters < 0) throw InputError("run: grow_max_iters must be >= 0");
  if (const std::string why = grow_hold_max_range_error(c.grow_hold_max, c.grow_after); !why.empty())
    throw InputError("run: grow_hold_max = " + why);
  if (c.max_steps < 0) throw InputError("run: max_steps must be >= 0");
  if (c.max_newton < 0) throw InputError("run: max_newton must be >= 0");
  if (!(std::isfinite(c.min_dt) && c.min_dt >= 0 && c.min_dt <= c.dt))
    throw InputError("run: min_dt must be in [0, dt = " + fmt(c.dt) + "] (got " + fmt(c.min_dt) + ")");
  if (!(std::isfinite(c.max_wall) && c.max_wall >= 0))
    throw InputError("run: max_wall must be >= 0 (got " + fmt(c.max_wall) + ")");
  if (c.cut_window < 1) throw InputError("run: cut_window must be >= 1");
  if (c.max_cuts_in_window < 0) throw InputError("run: max_cuts_in_window must be >= 0");
  if (!(std::isfinite(c.stability.energy_factor) && c.stability.energy_factor > 1))
    throw InputError("run: stability.energy_factor must be > 1 (got " + fmt(c.stability.energy_factor) + ")");
  if (!(std::isfinite(c.checkpoint_every) && c.checkpoint_every >= 0))
    throw InputError("run: checkpoint_every must be >= 0 (got " + fmt(c.checkpoint_every) + ")");
  if (c.adaptive.enabled) {
    validate(c.adaptive);
    if (!integ.has_local_error())
      throw InputError("run: adaptive steps need a local error estimate, which integrator '" +
                       std::string(integ.name()) + "' does not give (the Newmark family does)");
  }
  if (c.resume) {
    const RunCheckpoint& r = *c.resume;
    if (s.t != r.state.t || s.u.size() != r.state.u.size() || s.u != r.state.u || s.v != r.state.v ||
        s.a != r.state.a)
      throw InputError("run: the state is not the checkpoint's (t = " + fmt(r.state.t) + ")");
    if (c.dt != r.dt || c.output_every != r.output_every)
      throw InputError("run: dt and output_every must be the checkpoint's (" + fmt(r.dt) + ", " +
                       fmt(r.output_every) + " s)");
    if (!(r.h > 0 && r.h <= r.dt))
      throw InputError("run: the checkpoint's step " + fmt(r.h) + " is not in (0, dt]");
  }
  const double min_dt = resolved_min_dt(c);
  const auto wall_start = std::chrono::steady_clock::now();
  // The integrator's inner iterations see the same cancellation for the length of the run.
  struct CancelScope {
    Integrator& integ;
    ~CancelScope() {
      integ.set_cancel({});
      integ.want_energy_parts(false);
    }
  } cancel_scope{integ};
  integ.set_cancel(c.cancelled);
  integ.want_energy_parts(c.energy);  // the ledger's configuration parts from the step's own pass

  constexpr double stretch = 1e-6;  // a step may grow by this fraction to land on a target time
  const RunCheckpoint* resume = c.resume;
  const double t0 = resume ? resume->grid_t0 : s.t;  // origin of the output grid
  RunSummary sum;
  EnergyLedger ledger;
  if (c.energy) {
    if (resume && resume->energy)
      ledger.resume(model, s, resume->ledger);
    else
      ledger.start(model, s);
  }
  if (resume) {
    sum.steps = resume->steps;
    sum.rejected = resume->rejected;
    sum.outputs = resume->outputs;
    sum.totals = resume->totals;
    sum.max_energy_error = resume->max_energy_error;
    sum.peak_energy_ratio = resume->peak_energy_ratio;
  }
  StepStats since_output;
  auto emit = [&](const StepResult& r) {
    ++sum.outputs;
    if (observer) observer->output(s, r, since_output, ledger);
    since_output = {};
    if (observer) {
      if (std::string why = observer->stop_reason(); !why.empty()) {
        sum.stopped = true;
        sum.reason = std::move(why);
      }
    }
  };
  emit(StepResult{});
  double t_emitted = s.t;  // time of the last output
  StepResult last_accepted;

  long k_out = resume ? resume->next_output : 1;  // index of the next scheduled output
  auto next_output = [&]() {
    if (c.output_every <= 0) return c.t_end;
    const double t = t0 + static_cast<double>(k_out) * c.output_every;
    // The last grid point may miss t_end by rounding: never leave a sliver interval.
    return (c.t_end - t <= 1e-9 * c.output_every) ? c.t_end : t;
  };

  State saved;
  copy_state(s, saved);
  const bool adaptive = c.adaptive.enabled;
  StepSizeController controller(c.adaptive);
  if (resume) controller.restore(resume->error_prev, resume->error_rejected);
  LocalError local_error;
  auto report_attempt = [&](double t, double dt, double error, StepAttempt::Outcome outcome) {
    if (adaptive && observer) observer->attempt(StepAttempt{t, dt, error, outcome});
  };
  double h = resume ? resume->h : c.dt;  // current step size
  int cuts_in_row = resume ? resume->cuts_in_row : 0, good_in_row = resume ? resume->good_in_row : 0;
  int steps_at_h = resume ? resume->steps_at_h : 0;
  std::deque<char> window;  // 1 per rejected, 0 per accepted attempt, the last cut_window of them
  int cuts_in_window = 0;
  if (resume) {
    for (const double w : resume->window) {
      window.push_back(w != 0 ? 1 : 0);
      cuts_in_window += w != 0 ? 1 : 0;
    }
    while (static_cast<int>(window.size()) > c.cut_window) {
      cuts_in_window -= window.front();
      window.pop_front();
    }
  }
  auto record_attempt = [&](bool rejected) {
    window.push_back(rejected ? 1 : 0);
    cuts_in_window += rejected ? 1 : 0;
    if (static_cast<int>(window.size()) > c.cut_window) {
      cuts_in_window -= window.front();
      window.pop_front();
    }
  };
  // The cut-back budget: more than max_cuts_in_window rejected attempts (Newton cut-backs and
  // error-test rejections alike) among the last cut_window attempts.
  auto window_exhausted = [&] { return c.max_cuts_in_window > 0 && cuts_in_window > c.max_cuts_in_window; };
  auto window_reason = [&](const char* what, double dt, const std::string& why) {
    return std::string(what) + " too often: " + std::to_string(cuts_in_window) + " of the last " +
           std::to_string(window.size()) + " attempts rejected (more than " +
           std::to_string(c.max_cuts_in_window) + ") at t = " + fmt(s.t) + " (dt = " + fmt(dt) + "): " + why;
  };
  auto cancel = [&] {
    sum.status = Status::Fatal;
    sum.cancelled = true;
    sum.reason = "cancelled at t = " + fmt(s.t);
    if (s.t != t_emitted) emit(last_accepted);  // the state computed before the request
  };
  // Blow-up detection: E_in, the most energy the loads, actuators and initial state supplied.
  const bool check_energy = c.stability.enabled && c.energy;
  double e_in = resume ? resume->e_in : c.energy ? ledger.initial_total() : 0;
  auto blew_up = [&]() -> std::string {
    e_in = std::max(e_in, ledger.initial_total() + std::abs(ledger.w_ext()) + std::abs(ledger.w_act()));
    const double e = ledger.kinetic() + ledger.strain();
    if (!(e_in > 0)) return {};
    const double ratio = e / e_in;
    sum.peak_energy_ratio = std::max(sum.peak_energy_ratio, ratio);
    if (!check_energy || !(ratio > c.stability.energy_factor)) return {};
    Eigen::Index dof = 0;
    const double v_max = s.v.size() ? s.v.cwiseAbs().maxCoeff(&dof) : 0.0;
    return "unstable at t = " + fmt(s.t) + ": KE + SE = " + fmt(e) + " J is " + fmt(ratio) +
           " times the energy supplied (initial + |W_ext| + |W_act| = " + fmt(e_in) + " J; limit " +
           fmt(c.stability.energy_factor) + "); largest velocity " + fmt(v_max) + " m/s at DOF " +
           std::to_string(dof);
  };
  sum.min_dt = resume ? resume->min_dt : c.dt;

  // Checkpoints: at t0, then at the first output at or after every checkpoint_every since the
  // last one, at a cancellation and at the end.
  const bool checkpoints = observer && observer->wants_checkpoints();
  RunCheckpoint cp;
  double t_checkpoint = -std::numeric_limits<double>::infinity();
  long steps_checkpoint = -1;
  auto write_checkpoint = [&] {
    if (!checkpoints) return;
    copy_state(s, cp.state);
    cp.dt = c.dt;
    cp.output_every = c.output_every;
    cp.grid_t0 = t0;
    cp.next_output = k_out;
    cp.h = h;
    cp.cuts_in_row = cuts_in_row;
    cp.good_in_row = good_in_row;
    cp.steps_at_h = steps_at_h;
    cp.window.assign(window.begin(), window.end());
    cp.e_in = e_in;
    cp.steps = sum.steps;
    cp.rejected = sum.rejected;
    cp.outputs = sum.outputs;
    cp.totals = sum.totals;
    cp.max_energy_error = sum.max_energy_error;
    cp.min_dt = sum.min_dt;
    cp.peak_energy_ratio = sum.peak_energy_ratio;
    cp.energy = ledger.started();
    cp.ledger = ledger.sums();
    cp.integrator = integ.save_state();
    cp.error_prev = controller.previous_error();
    cp.error_rejected = controller.after_rejection();
    observer->checkpoint(cp);
    t_checkpoint = s.t;
    steps_checkpoint = sum.steps;
  };
  write_checkpoint();
  while (s.t < c.t_end && !sum.stopped) {
    if (cancel_requested(c.cancelled)) {
      cancel();
      write_checkpoint();
      break;
    }
    // A limit ends the run at the state reached, which is written as its last output (as after a
    // signal), so that the file's last row is the run's t_final.
    if (c.max_steps > 0 && sum.steps >= c.max_steps) {
      sum.status = Status::Fatal;
      sum.reason = "step limit " + std::to_string(c.max_steps) + " reached at t = " + fmt(s.t);
      if (s.t != t_emitted) emit(last_accepted);
      break;
    }
    if (c.max_newton > 0 && sum.totals.newton_iters >= c.max_newton) {
      sum.status = Status::Fatal;
      sum.reason = "Newton-iteration limit " + std::to_string(c.max_newton) + " reached at t = " + fmt(s.t) +
                   " (" + std::to_string(sum.totals.newton_iters) + " iterations)";
      if (s.t != t_emitted) emit(last_accepted);
      break;
    }
    if (c.max_wall > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() >= c.max_wall) {
      sum.status = Status::Fatal;
      sum.reason = "wall-time limit " + fmt(c.max_wall) + " s reached at t = " + fmt(s.t);
      if (s.t != t_emitted) emit(last_accepted);
      break;
    }
    const double target = next_output();
    const double remaining = target - s.t;
    const bool lands = remaining <= h * (1 + stretch);
    // Adaptive steps: two equal steps to the output instead of a step and a sliver.
    const double h_try = lands ? remaining : (adaptive && remaining < 2 * h) ? 0.5 * remaining : h;

    copy_state(s, saved);
    StepResult r = integ.step(s, h_try);
    sum.totals += r.stats;
    since_output += r.stats;
    if (r.status == Status::Ok && !finite_state(s)) {
      r.status = Status::Recoverable;
      r.nonfinite = true;
      r.note = "step reported Ok but left a non-finite state";
    }
    if (r.status != Status::Ok && cancel_requested(c.cancelled)) {
      copy_state(saved, s);  // the step was cut short by the request
      cancel();
      write_checkpoint();
      break;
    }
    if (r.status == Status::Fatal) {
      copy_state(saved, s);
      sum.status = Status::Fatal;
      sum.unstable = r.nonfinite;
      sum.reason = (r.nonfinite ? "unstable at t = " : "fatal at t = ") + fmt(s.t) + " (dt = " + fmt(h_try) +
                   "): " + r.note;
      break;
    }
    // The local error test (adaptive steps): E > 1 rejects the step, the controller sets the next.
    double h_next = h, error = std::numeric_limits<double>::quiet_NaN();
    if (adaptive && r.status == Status::Ok) {
      integ.local_error(saved, s, local_error);
      error = controller.scaled_error(weighted_error_norm(c.adaptive, saved, s, local_error), r.dt_taken);
      const double f = controller.factor(error, local_error.order);
      if (!(error <= 1)) {
        copy_state(saved, s);
        ++sum.totals.error_test_fails;
        ++since_output.error_test_fails;
        good_in_row = 0;
        record_attempt(true);
        report_attempt(s.t, h_try, error, StepAttempt::Outcome::ErrorTest);
        const std::string why = "the local error test failed (E = " + fmt(error) + ")";
        // Not bounded by max_cuts (the controller's retries shrink the step by a factor each, and
        // min_dt and the window bound them); a Newton failure still is.
        if (window_exhausted()) {
          sum.status = Status::Recoverable;
          sum.reason = window_reason("step rejected", h_try, why);
          break;
        }
        if (f * h_try < min_dt * (1 - 1e-12)) {
          sum.status = Status::Recoverable;
          sum.reason = "step at t = " + fmt(s.t) + ": " + why + " at dt = " + fmt(h_try) +
                       " and the controller's step " + fmt(f * h_try) +
                       " would go below min_dt = " + fmt(min_dt) + " s";
          break;
        }
        h = f * h_try;
        continue;
      }
      // A step shortened to land on an output says nothing against the step before it.
      h_next = std::min(c.dt, (h_try < h && f >= 1) ? std::max(h, f * h_try) : f * h_try);
    }
    if (r.status == Status::Recoverable) {
      copy_state(saved, s);
      if (adaptive) controller.note_failure();
      report_attempt(s.t, h_try, error, StepAttempt::Outcome::Failed);
      ++sum.rejected;
      ++cuts_in_row;
      good_in_row = 0;
      record_attempt(true);
      if (cuts_in_row > c.max_cuts) {
        sum.status = Status::Recoverable;
        sum.unstable = r.nonfinite;  // the cut-backs ran out on non-finite states: a blow-up
        sum.reason = "step at t = " + fmt(s.t) + " failed after " + std::to_string(c.max_cuts) +
                     " cuts in a row (dt = " + fmt(h_try) + "): " + r.note;
        break;
      }
      if (window_exhausted()) {
        sum.status = Status::Recoverable;
        sum.unstable = r.nonfinite;
        sum.reason = window_reason("step cut", h_try, r.note);
        break;
      }
      if (0.5 * h_try < min_dt * (1 - 1e-12)) {
        sum.status = Status::Recoverable;
        sum.unstable = r.nonfinite;
        sum.reason = "step at t = " + fmt(s.t) + " failed at dt = " + fmt(h_try) +
                     " and a cut would go below min_dt = " + fmt(min_dt) + " s: " + r.note;
        break;
      }
      h = 0.5 * h_try;
      steps_at_h = 0;
      continue;
    }

    // Accepted.
    report_attempt(saved.t, r.dt_taken, error, StepAttempt::Outcome::Accepted);
    const bool landed = lands && r.dt_taken >= remaining * (1 - 1e-12);
    if (landed) s.t = target;  // snap the last ulp: output times are hit exactly
    ++sum.steps;
    sum.min_dt = std::min(sum.min_dt, r.dt_taken);
    cuts_in_row = 0;
    record_attempt(false);
    last_accepted = r;
    if (adaptive) {
      h = h_next;
    } else if (h < c.dt) {
      const bool hard = c.grow_max_iters > 0 && r.stats.newton_iters > c.grow_max_iters;
      good_in_row = hard ? 0 : good_in_row + 1;  // a hard step: not yet back to the doubled step
      if (good_in_row >= c.grow_after || (c.grow_hold_max > 0 && ++steps_at_h >= c.grow_hold_max)) {
        h = std::min(2 * h, c.dt);
        good_in_row = 0;
        steps_at_h = 0;
      }
    }
    if (c.energy) {
      StepWorks works;
      const EnergyParts* parts = integ.step_energy_parts(s.t);
      ledger.update(model, s, integ.step_works(saved, s, works) ? &works : nullptr, parts,
                    parts && integ.step_energy_parts_whole());
      sum.max_energy_error = std::max(sum.max_energy_error, ledger.energy_error());
      if (std::string why = blew_up(); !why.empty()) {
        sum.status = Status::Fatal;
        sum.unstable = true;
        sum.reason = std::move(why);
        emit(r);  // the state that tripped the check, for the post-mortem
        break;
      }
    }
    const bool at_output = c.output_every <= 0 || (landed && s.t == target);
    if (at_output) {
      t_emitted = s.t;
      emit(r);
      if (c.output_every > 0) ++k_out;
      if (s.t >= t_checkpoint + c.checkpoint_every * (1 - 1e-9)) write_checkpoint();
    }
  }
  // The end: the last accepted state, unless it was just checkpointed or it blew up.
  if (!sum.unstable && sum.steps != steps_checkpoint) write_checkpoint();
  sum.t_final = s.t;
  if (observer) observer->end(s, sum, ledger);
  return sum;
}

}  // namespace para
