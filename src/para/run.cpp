#include "para/run.hpp"

#include <algorithm>
#include <cmath>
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

RunSummary run(const Model& model, Integrator& integ, State& s, const RunControl& c, RunObserver* observer) {
  if (!(std::isfinite(c.dt) && c.dt > 0)) throw InputError("run: dt must be > 0 (got " + fmt(c.dt) + ")");
  if (!(std::isfinite(c.t_end) && c.t_end > s.t))
    throw InputError("run: t_end must be > t0 = " + fmt(s.t) + " (got " + fmt(c.t_end) + ")");
  if (!(std::isfinite(c.output_every) && c.output_every >= 0))
    throw InputError("run: output_every must be >= 0 (got " + fmt(c.output_every) + ")");
  if (c.max_cuts < 0) throw InputError("run: max_cuts must be >= 0");
  if (c.grow_after < 1) throw InputError("run: grow_after must be >= 1");
  if (c.max_steps < 0) throw InputError("run: max_steps must be >= 0");

  constexpr double stretch = 1e-6;  // a step may grow by this fraction to land on a target time
  const double t0 = s.t;
  RunSummary sum;
  EnergyLedger ledger;
  if (c.energy) ledger.start(model, s);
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

  long k_out = 1;  // index of the next scheduled output
  auto next_output = [&]() {
    if (c.output_every <= 0) return c.t_end;
    const double t = t0 + static_cast<double>(k_out) * c.output_every;
    // The last grid point may miss t_end by rounding: never leave a sliver interval.
    return (c.t_end - t <= 1e-9 * c.output_every) ? c.t_end : t;
  };

  State saved;
  copy_state(s, saved);
  double h = c.dt;  // current step size
  int cuts_in_row = 0, good_in_row = 0;
  sum.min_dt = c.dt;
  while (s.t < c.t_end && !sum.stopped) {
    if (c.max_steps > 0 && sum.steps >= c.max_steps) {
      sum.status = Status::Fatal;
      sum.reason = "step limit " + std::to_string(c.max_steps) + " reached at t = " + fmt(s.t);
      break;
    }
    const double target = next_output();
    const double remaining = target - s.t;
    const bool lands = remaining <= h * (1 + stretch);
    const double h_try = lands ? remaining : h;

    copy_state(s, saved);
    StepResult r = integ.step(s, h_try);
    sum.totals += r.stats;
    since_output += r.stats;
    if (r.status == Status::Ok && !finite_state(s)) {
      r.status = Status::Recoverable;
      r.note = "step reported Ok but left a non-finite state";
    }
    if (r.status == Status::Fatal) {
      copy_state(saved, s);
      sum.status = Status::Fatal;
      sum.reason = "fatal at t = " + fmt(s.t) + " (dt = " + fmt(h_try) + "): " + r.note;
      break;
    }
    if (r.status == Status::Recoverable) {
      copy_state(saved, s);
      ++sum.rejected;
      ++cuts_in_row;
      good_in_row = 0;
      if (cuts_in_row > c.max_cuts) {
        sum.status = Status::Recoverable;
        sum.reason = "step at t = " + fmt(s.t) + " failed after " + std::to_string(c.max_cuts) +
                     " cuts in a row (dt = " + fmt(h_try) + "): " + r.note;
        break;
      }
      h = 0.5 * h_try;
      continue;
    }

    // Accepted.
    const bool landed = lands && r.dt_taken >= remaining * (1 - 1e-12);
    if (landed) s.t = target;  // snap the last ulp: output times are hit exactly
    ++sum.steps;
    sum.min_dt = std::min(sum.min_dt, r.dt_taken);
    cuts_in_row = 0;
    if (h < c.dt) {
      if (++good_in_row >= c.grow_after) {
        h = std::min(2 * h, c.dt);
        good_in_row = 0;
      }
    }
    if (c.energy) {
      ledger.update(model, s);
      sum.max_energy_error = std::max(sum.max_energy_error, ledger.energy_error());
    }
    const bool at_output = c.output_every <= 0 || (landed && s.t == target);
    if (at_output) {
      emit(r);
      if (c.output_every > 0) ++k_out;
    }
  }
  sum.t_final = s.t;
  if (observer) observer->end(s, sum, ledger);
  return sum;
}

}  // namespace para
