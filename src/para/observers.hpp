#pragma once
/// Run observers a driver composes (docs/architecture.md §2.7): the run loop (run.hpp) calls one
/// RunObserver; an ObserverChain hands every call on to several, in the order they were added.
///   ProgressObserver     progress on a terminal (a line redrawn in place) or as log lines
///   SteadyStateObserver  stops the run at a steady state (dynamic relaxation, --steady)
///   QoiObserver          samples a problem's quantities of interest at every output
/// and compare_references() checks a run's answers against a problem's known ones.
#include <chrono>
#include <deque>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "para/problem.hpp"
#include "para/qoi.hpp"
#include "para/run.hpp"

namespace para {

/// Hands every call on to its observers in order; stop_reason() is the first non-empty one,
/// checkpoints go to the observers that want them. Does not own them.
class ObserverChain final : public RunObserver {
 public:
  void add(RunObserver& o) { observers_.push_back(&o); }
  void output(const State& s, const StepResult& last, const StepStats& since_output,
              const EnergyLedger& energy) override;
  std::string stop_reason() const override;
  void end(const State& s, const RunSummary& summary, const EnergyLedger& energy) override;
  bool wants_checkpoints() const override;
  void checkpoint(const RunCheckpoint& cp) override;
  void attempt(const StepAttempt& a) override;

 private:
  std::vector<RunObserver*> observers_;
};

/// Progress: on a terminal a line redrawn in place at most every 0.1 s; otherwise, with
/// log_every > 0, a log line every log_every seconds of wall time ("parabench: t = T of T_END s
/// (P %), R steps/s, ETA E s, W s elapsed"). The rate and the ETA are over the last `window`
/// seconds of wall time, not since the start (a parachute's opening is slower than its descent).
class ProgressObserver final : public RunObserver {
 public:
  using Clock = std::chrono::steady_clock;
  struct Options {
    bool terminal = false;
    double log_every = 0;  ///< s; 0 (and not a terminal): silent
    double window = 20;    ///< s of wall time for the rate and the ETA
  };
  /// `steps` gives the accepted steps so far (the observer sees outputs, not steps).
  ProgressObserver(std::ostream& err, Options options, double t0, double t_end, std::function<long()> steps);
  void output(const State& s, const StepResult& last, const StepStats& since_output,
              const EnergyLedger& energy) override;
  void end(const State& s, const RunSummary& summary, const EnergyLedger& energy) override;
  /// Lines written so far.
  long lines() const { return lines_; }

 private:
  struct Sample {
    double wall, t;
    long steps;
  };
  std::ostream& err_;
  Options options_;
  double t0_, t_end_;
  std::function<long()> steps_;
  Clock::time_point start_ = Clock::now(), last_draw_{};
  bool drawn_ = false;
  long lines_ = 0;
  std::deque<Sample> recent_;
};

/// Steady state (dynamic relaxation): the run stops at the first output after t0 where
///   KE ≤ ke_tol · max(SE, |W_ext|)  and  ‖r(t, u, 0, 0)‖∞ ≤ residual_tol · max(‖F_ext‖∞, 1 N).
class SteadyStateObserver final : public RunObserver {
 public:
  struct Verdict {
    bool converged = false;
    double ke_ratio = NAN, residual_ratio = NAN;  ///< at the last output
    double ke_tol = 0, residual_tol = 0;
  };
  SteadyStateObserver(const Model& model, double t0, double ke_tol, double residual_tol);
  void output(const State& s, const StepResult& last, const StepStats& since_output,
              const EnergyLedger& energy) override;
  std::string stop_reason() const override { return stop_; }
  Verdict verdict() const { return {!stop_.empty(), ke_ratio_, residual_ratio_, ke_tol_, residual_tol_}; }

 private:
  const Model& model_;
  double t0_, ke_tol_, residual_tol_;
  double ke_ratio_ = NAN, residual_ratio_ = NAN;
  Vec zero_, r_;
  std::string stop_;
};

/// Samples a QoiTracker at every output, and at the final state of a run that stopped between
/// outputs.
class QoiObserver final : public RunObserver {
 public:
  explicit QoiObserver(QoiTracker& tracker) : tracker_(tracker) {}
  void output(const State& s, const StepResult& last, const StepStats& since_output,
              const EnergyLedger& energy) override;
  void end(const State& s, const RunSummary& summary, const EnergyLedger& energy) override;
  const QoiTracker& tracker() const { return tracker_; }

 private:
  QoiTracker& tracker_;
  bool sampled_ = false;
  double t_last_ = 0;
};

/// One known answer against the run.
struct ReferenceCheck {
  Reference reference;
  bool compared = false;           ///< the run reached the problem's own t_end and ended Ok
  std::optional<double> measured;  ///< empty: this run does not measure it
  std::string measured_by;         ///< "" (the final state) or the QoI that measured it
  double relative_error = NAN;     ///< |measured − value| / |value| (|measured| for value 0)
  bool within_tolerance = false;   ///< relative_error ≤ tolerance (a tolerance > 0 only)
};

/// Checks each reference: measured at the final state by `measure` (empty if it cannot), else by
/// the QoI whose known answer is the reference's value; compared only when `reached_own_t_end`.
std::vector<ReferenceCheck> compare_references(
    const std::vector<Reference>& references, bool reached_own_t_end,
    const std::function<std::optional<double>(const Reference&)>& measure, const std::vector<QoiValue>& qois);

}  // namespace para
