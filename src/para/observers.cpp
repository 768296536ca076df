#include "para/observers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "para/params.hpp"  // format_time

namespace para {

namespace {

template <class... A>
std::string printf_string(const char* f, A... a) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a...);
  return buf;
}

}  // namespace

// --- ObserverChain ---------------------------------------------------------------------------

void ObserverChain::output(const State& s, const StepResult& last, const StepStats& since_output,
                           const EnergyLedger& energy) {
  for (RunObserver* o : observers_) o->output(s, last, since_output, energy);
}

std::string ObserverChain::stop_reason() const {
  for (const RunObserver* o : observers_)
    if (std::string r = o->stop_reason(); !r.empty()) return r;
  return {};
}

void ObserverChain::end(const State& s, const RunSummary& summary, const EnergyLedger& energy) {
  for (RunObserver* o : observers_) o->end(s, summary, energy);
}

bool ObserverChain::wants_checkpoints() const {
  return std::any_of(observers_.begin(), observers_.end(),
                     [](const RunObserver* o) { return o->wants_checkpoints(); });
}

void ObserverChain::checkpoint(const RunCheckpoint& cp) {
  for (RunObserver* o : observers_)
    if (o->wants_checkpoints()) o->checkpoint(cp);
}

void ObserverChain::attempt(const StepAttempt& a) {
  for (RunObserver* o : observers_) o->attempt(a);
}

// --- ProgressObserver ------------------------------------------------------------------------

ProgressObserver::ProgressObserver(std::ostream& err, Options options, double t0, double t_end,
                                   std::function<long()> steps)
    : err_(err), options_(options), t0_(t0), t_end_(t_end), steps_(std::move(steps)) {}

void ProgressObserver::output(const State& s, const StepResult&, const StepStats&, const EnergyLedger&) {
  if (!options_.terminal && !(options_.log_every > 0)) return;
  const auto now = Clock::now();
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if (drawn_ && since < (options_.terminal ? 0.1 : options_.log_every)) return;
  last_draw_ = now;
  drawn_ = true;
  const long steps = steps_ ? steps_() : 0;
  recent_.push_back({wall, s.t, steps});
  while (recent_.size() > 2 && wall - recent_[1].wall >= options_.window) recent_.pop_front();
  const Sample& from = recent_.size() > 1 ? recent_.front() : Sample{0.0, t0_, 0};
  const double dw = wall - from.wall;
  const double frac = t_end_ > t0_ ? (s.t - t0_) / (t_end_ - t0_) : 1.0;
  const double rate = dw > 0 ? static_cast<double>(steps - from.steps) / dw : 0.0;
  const double sim_rate = dw > 0 ? (s.t - from.t) / dw : 0.0;  // simulated s per wall s
  const double eta = sim_rate > 0 ? (t_end_ - s.t) / sim_rate : NAN;
  if (options_.terminal)
    err_ << printf_string("\r  t = %-10.5g / %-10.5g s  %5.1f %%  %9.0f steps/s  ETA %7.1f s ", s.t, t_end_,
                          100 * frac, rate, eta)
         << std::flush;
  else
    err_ << printf_string(
                "parabench: t = %.6g of %.6g s (%.1f %%), %.0f steps/s, ETA %.0f s, %.0f s elapsed\n", s.t,
                t_end_, 100 * frac, rate, eta, wall)
         << std::flush;
  ++lines_;
}

void ProgressObserver::end(const State&, const RunSummary&, const EnergyLedger&) {
  if (options_.terminal && drawn_) err_ << "\r" << std::string(78, ' ') << "\r" << std::flush;
}

// --- SteadyStateObserver ---------------------------------------------------------------------

SteadyStateObserver::SteadyStateObserver(const Model& model, double t0, double ke_tol, double residual_tol)
    : model_(model),
      t0_(t0),
      ke_tol_(ke_tol),
      residual_tol_(residual_tol),
      zero_(Vec::Zero(model.n_dofs())),
      r_(model.n_dofs()) {}

void SteadyStateObserver::output(const State& s, const StepResult&, const StepStats&,
                                 const EnergyLedger& energy) {
  if (!energy.started() || !(s.t > t0_)) return;
  const double e_scale = std::max({energy.strain(), std::abs(energy.w_ext()), 1e-300});
  ke_ratio_ = energy.kinetic() / e_scale;
  const double f_scale =
      std::max(energy.parts().f_ext.size() ? energy.parts().f_ext.cwiseAbs().maxCoeff() : 0.0, 1.0);
  const Status st = model_.residual(s.t, s.u, zero_, zero_, r_);
  residual_ratio_ = st == Status::Ok ? r_.cwiseAbs().maxCoeff() / f_scale : NAN;
  if (ke_ratio_ <= ke_tol_ && residual_ratio_ <= residual_tol_)
    stop_ = "steady state reached at t = " + format_time(s.t) + " s";
}

// --- QoiObserver -----------------------------------------------------------------------------

void QoiObserver::output(const State& s, const StepResult&, const StepStats&, const EnergyLedger&) {
  tracker_.sample(s);
  t_last_ = s.t;
  sampled_ = true;
}

void QoiObserver::end(const State& s, const RunSummary&, const EnergyLedger&) {
  if (!sampled_ || s.t > t_last_) tracker_.sample(s);  // a run that stopped between outputs
}

// --- references ------------------------------------------------------------------------------

std::vector<ReferenceCheck> compare_references(
    const std::vector<Reference>& references, bool reached_own_t_end,
    const std::function<std::optional<double>(const Reference&)>& measure,
    const std::vector<QoiValue>& qois) {
  std::vector<ReferenceCheck> out;
  for (const Reference& ref : references) {
    ReferenceCheck c;
    c.reference = ref;
    c.compared = reached_own_t_end;
    if (c.compared) {
      if (measure) c.measured = measure(ref);
      // A reference measured by one of the problem's QoIs (the same known answer).
      if (!c.measured)
        for (const QoiValue& q : qois)
          if (!std::isnan(q.known) && !std::isnan(q.value) &&
              std::abs(q.known - ref.value) <= 1e-12 * std::max(std::abs(ref.value), 1e-300)) {
            c.measured = q.value;
            c.measured_by = q.name;
            break;
          }
      if (c.measured) {
        c.relative_error =
            ref.value != 0 ? std::abs(*c.measured - ref.value) / std::abs(ref.value) : std::abs(*c.measured);
        c.within_tolerance = ref.tolerance > 0 && c.relative_error <= ref.tolerance;
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace para
