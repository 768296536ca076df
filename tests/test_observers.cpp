// The library's run observers (para/observers.hpp): the chain hands every call on in order, the
// progress observer writes log lines with a rate over recent wall time, the steady-state
// observer stops a damped oscillator once its kinetic energy and residual are small (and not
// before), the QoI observer samples every output and a final state between outputs, and the
// reference comparison measures, tolerates and declines as documented.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "para/linear_model.hpp"
#include "para/observers.hpp"
#include "para/run.hpp"
#include "register.hpp"

namespace para {
namespace {

/// Records the calls it gets, in a log shared by several.
class Recorder final : public RunObserver {
 public:
  Recorder(std::string name, std::vector<std::string>& log, std::string stop = "", bool checkpoints = false)
      : name_(std::move(name)), log_(log), stop_(std::move(stop)), checkpoints_(checkpoints) {}
  void output(const State&, const StepResult&, const StepStats&, const EnergyLedger&) override {
    log_.push_back(name_ + ".output");
  }
  std::string stop_reason() const override { return stop_; }
  void end(const State&, const RunSummary&, const EnergyLedger&) override { log_.push_back(name_ + ".end"); }
  bool wants_checkpoints() const override { return checkpoints_; }
  void checkpoint(const RunCheckpoint&) override { log_.push_back(name_ + ".checkpoint"); }

 private:
  std::string name_;
  std::vector<std::string>& log_;
  std::string stop_;
  bool checkpoints_;
};

TEST(Observers, ChainHandsEveryCallOnInOrder) {
  std::vector<std::string> log;
  Recorder a("a", log), b("b", log, "b stops", true), c("c", log, "c stops");
  ObserverChain chain;
  chain.add(a);
  chain.add(b);
  chain.add(c);
  const State s;
  const EnergyLedger e;
  chain.output(s, StepResult{}, StepStats{}, e);
  EXPECT_EQ(chain.stop_reason(), "b stops");  // the first non-empty reason
  EXPECT_TRUE(chain.wants_checkpoints());
  chain.checkpoint(RunCheckpoint{});  // only to b
  chain.end(s, RunSummary{}, e);
  EXPECT_EQ(log, (std::vector<std::string>{"a.output", "b.output", "c.output", "b.checkpoint", "a.end",
                                           "b.end", "c.end"}));
  ObserverChain quiet;
  quiet.add(a);
  EXPECT_EQ(quiet.stop_reason(), "");
  EXPECT_FALSE(quiet.wants_checkpoints());
}

/// A damped unit oscillator (omega = 2 pi, zeta = 0.2) under a constant load f = k: released from
/// u = 0, it settles at u = 1 (a steady state with strain energy and load, as a canopy's).
LinearModel damped_oscillator() {
  MatX M(1, 1), C(1, 1), K(1, 1);
  const double w = 2 * std::numbers::pi;
  M << 1;
  C << 2 * 0.2 * w;
  K << w * w;
  return LinearModel(M, C, K, [w](double, Vec& f) { f.setConstant(w * w); });
}

State released(const Model& m) {
  State s;
  s.u = Vec::Zero(m.n_dofs());
  s.v = Vec::Zero(m.n_dofs());
  return s;
}

RunSummary run_with(const Model& m, RunObserver& obs, double t_end, State& s) {
  std::unique_ptr<Integrator> nm = integrators().make("newmark", {{"gamma", "0.5"}});
  EXPECT_EQ(nm->init(m, s), Status::Ok);
  RunControl c;
  c.t_end = t_end;
  c.dt = 1e-3;
  c.output_every = 0.01;
  return run(m, *nm, s, c, &obs);
}

TEST(Observers, SteadyStateStopsADampedOscillatorOnceItHasSettled) {
  const LinearModel m = damped_oscillator();
  // The transient decays as exp(-zeta w t): KE / SE below 1e-10 needs exp(-2 zeta w t) ~ 1e-10,
  // t ~ ln(1e10) / (2 * 0.2 * 2 pi) = 9.2 s; the residual |k u - f| / f below 1e-6 needs
  // exp(-zeta w t) ~ 1e-6, t ~ 11 s. Not before ~9 s, and well before 20 s.
  SteadyStateObserver steady(m, 0.0, 1e-10, 1e-6);
  State s = released(m);
  const RunSummary r = run_with(m, steady, 30, s);
  EXPECT_TRUE(r.stopped);
  EXPECT_NE(r.reason.find("steady state reached at t = "), std::string::npos) << r.reason;
  EXPECT_GT(r.t_final, 8.0);
  EXPECT_LT(r.t_final, 20.0);
  const SteadyStateObserver::Verdict v = steady.verdict();
  EXPECT_TRUE(v.converged);
  EXPECT_LE(v.ke_ratio, 1e-10);
  EXPECT_LE(v.residual_ratio, 1e-6);
  // Too short a run: no steady state, and the ratios say how far it was.
  SteadyStateObserver early(m, 0.0, 1e-10, 1e-6);
  State s2 = released(m);
  const RunSummary r2 = run_with(m, early, 1.0, s2);
  EXPECT_FALSE(r2.stopped);
  EXPECT_FALSE(early.verdict().converged);
  EXPECT_GT(early.verdict().ke_ratio + early.verdict().residual_ratio, 1e-6);
}

TEST(Observers, ProgressLogLinesCarryTimeFractionAndRate) {
  const LinearModel m = damped_oscillator();
  std::ostringstream err;
  long steps = 0;
  ProgressObserver progress(err, {false, 1e-9, 20}, 0.0, 1.0, [&steps] { return steps += 10; });
  State s = released(m);
  run_with(m, progress, 1.0, s);
  EXPECT_GE(progress.lines(), 50);  // a line at (nearly) every output: log_every is tiny
  const std::string text = err.str();
  EXPECT_NE(text.find("parabench: t = 1 of 1 s (100.0 %)"), std::string::npos)
      << text.substr(text.size() - 200);
  EXPECT_NE(text.find("steps/s, ETA"), std::string::npos);
  // Silent without a terminal and without log lines.
  std::ostringstream none;
  ProgressObserver silent(none, {false, 0, 20}, 0.0, 1.0, {});
  State s2 = released(m);
  run_with(m, silent, 0.1, s2);
  EXPECT_EQ(none.str(), "");
  EXPECT_EQ(silent.lines(), 0);
}

/// Counts its samples and remembers the last time.
class CountingTracker final : public QoiTracker {
 public:
  void sample(const State& s) override {
    ++samples;
    last_t = s.t;
  }
  std::vector<QoiValue> values() const override { return {}; }
  int samples = 0;
  double last_t = -1;
};

TEST(Observers, QoisAreSampledAtEveryOutputAndAtAFinalStateBetweenOutputs) {
  const LinearModel m = damped_oscillator();
  CountingTracker tracker;
  QoiObserver qoi(tracker);
  State s = released(m);
  const RunSummary r = run_with(m, qoi, 0.1, s);
  EXPECT_EQ(tracker.samples, r.outputs);  // t0, 10 outputs: the final state is the last output
  EXPECT_DOUBLE_EQ(tracker.last_t, r.t_final);
  // A final state after the last output (a run that stopped between outputs) is sampled once more.
  QoiObserver direct(tracker);
  const int before = tracker.samples;
  State later = s;
  later.t += 0.005;
  direct.output(s, StepResult{}, StepStats{}, EnergyLedger{});
  direct.end(later, RunSummary{}, EnergyLedger{});
  EXPECT_EQ(tracker.samples, before + 2);
  EXPECT_DOUBLE_EQ(tracker.last_t, later.t);
}

TEST(Observers, ReferencesAreMeasuredToleratedOrDeclined) {
  const std::vector<Reference> refs = {{"period", 2.0, 1e-3, "s", "closed form"},
                                       {"sag", 0.5, 1e-2, "m", "Irvine"},
                                       {"tension", 10.0, 0, "N", "statics"},
                                       {"unmeasured", 3.0, 0.1, "m", "nowhere"}};
  auto measure = [](const Reference& r) -> std::optional<double> {
    if (r.quantity == "sag") return 0.51;       // 2 % off: outside 1 %
    if (r.quantity == "tension") return 10.05;  // no tolerance: reported only
    return std::nullopt;
  };
  // Measured by a QoI with the same known answer.
  const QoiValue period{"period_qoi", 2.001, "s", "crossings", 2.0};
  const std::vector<ReferenceCheck> k = compare_references(refs, true, measure, {period});
  ASSERT_EQ(k.size(), 4u);
  EXPECT_TRUE(k[0].compared);
  ASSERT_TRUE(k[0].measured);
  EXPECT_EQ(k[0].measured_by, "period_qoi");
  EXPECT_NEAR(k[0].relative_error, 5e-4, 1e-12);
  EXPECT_TRUE(k[0].within_tolerance);
  EXPECT_NEAR(k[1].relative_error, 0.02, 1e-12);
  EXPECT_FALSE(k[1].within_tolerance);
  EXPECT_EQ(k[1].measured_by, "");
  EXPECT_NEAR(k[2].relative_error, 0.005, 1e-12);
  EXPECT_FALSE(k[2].within_tolerance);  // no tolerance given: never "within"
  EXPECT_FALSE(k[3].measured);
  // A run that did not reach the problem's own t_end compares nothing.
  for (const ReferenceCheck& c : compare_references(refs, false, measure, {period})) {
    EXPECT_FALSE(c.compared);
    EXPECT_FALSE(c.measured);
  }
}

}  // namespace
}  // namespace para
