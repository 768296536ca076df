// The shared time loop run(): step cutback on Recoverable (halve, bounded, grow back), stop on
// Fatal with the reason, output times hit exactly, an unconverged step never accepted, and the
// energy ledger fed from accepted states only.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "para/linear_model.hpp"
#include "para/run.hpp"
#include "register.hpp"

namespace para {
namespace {

/// u'' + u = 0 that misbehaves on purpose: the residual returns `status` when evaluated at a
/// time t > t_bad — once (`once`), or every time.
class FlakyModel final : public Model {
 public:
  FlakyModel(double t_bad, Status status, bool once)
      : inner_(MatX::Ones(1, 1), MatX(), MatX::Ones(1, 1)), t_bad_(t_bad), status_(status), once_(once) {}
  int n_dofs() const override { return inner_.n_dofs(); }
  const SparsityPattern& pattern() const override { return inner_.pattern(); }
  void mass(PatternMatrix& M) const override { inner_.mass(M); }
  void lumped_mass(Vec& m) const override { inner_.lumped_mass(m); }
  Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const override {
    if (t > t_bad_ && !(once_ && fired_)) {
      fired_ = true;
      ++failures;
      return status_;
    }
    return inner_.residual(t, u, v, a, r);
  }
  Status jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c,
                  PatternMatrix& J) const override {
    return inner_.jacobian(t, u, v, a, c, J);
  }
  void energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const override {
    inner_.energy_parts(t, u, v, e);
  }
  mutable int failures = 0;

 private:
  LinearModel inner_;
  double t_bad_;
  Status status_;
  bool once_;
  mutable bool fired_ = false;
};

State start() {
  return {0.0, Vec::Ones(1), Vec::Zero(1), Vec::Zero(1)};
}

/// Records every output (here: every accepted step) with the step size that reached it.
class Recorder final : public RunObserver {
 public:
  void output(const State& s, const StepResult& r, const StepStats&, const EnergyLedger& e) override {
    t.push_back(s.t);
    dt.push_back(r.dt_taken);
    energy_error.push_back(e.energy_error());
  }
  void end(const State& s, const RunSummary& sum, const EnergyLedger&) override {
    ended = true;
    t_end = s.t;
    status = sum.status;
  }
  std::vector<double> t, dt, energy_error;
  bool ended = false;
  double t_end = 0;
  Status status = Status::Ok;
};

TEST(RunLoop, RecoverableStepIsCutAndTheRunSucceeds) {
  for (const std::string name : {"newmark", "generalized_alpha", "central_difference"}) {
    const FlakyModel model(0.55, Status::Recoverable, true);  // the attempt 0.5 → 0.6 fails once
    auto integ = integrators().make(name, {});
    State s = start();
    ASSERT_EQ(integ->init(model, s), Status::Ok);
    RunControl c;
    c.t_end = 2.0;
    c.dt = 0.1;
    c.grow_after = 3;
    Recorder rec;
    const RunSummary sum = run(model, *integ, s, c, &rec);
    ASSERT_EQ(sum.status, Status::Ok) << name << ": " << sum.reason;
    EXPECT_EQ(model.failures, 1) << name;
    EXPECT_EQ(sum.rejected, 1) << name;
    EXPECT_EQ(s.t, 2.0) << name;
    EXPECT_TRUE(rec.ended);
    // Step sizes: 0.1 up to t = 0.5, the failed attempt to 0.6 is retried with 0.05, three good
    // steps of 0.05 (grow_after = 3), then 0.1 again; never above the requested dt.
    std::vector<double> expected_dt(5, 0.1);
    for (int k = 0; k < 3; ++k) expected_dt.push_back(0.05);
    ASSERT_GE(rec.dt.size(), 10u);
    for (std::size_t k = 0; k < expected_dt.size(); ++k)
      EXPECT_NEAR(rec.dt[k + 1], expected_dt[k], 1e-12) << name << " step " << k;  // rec.dt[0] is t0
    for (std::size_t k = expected_dt.size() + 1; k < rec.dt.size(); ++k) EXPECT_LE(rec.dt[k], 0.1 + 1e-12);
    EXPECT_NEAR(rec.dt[expected_dt.size() + 1], 0.1, 1e-12) << name << ": grown back";
    EXPECT_NEAR(sum.min_dt, 0.05, 1e-12);
    // The cut did not spoil the solution: u = cos t within the scheme's error at h = 0.1.
    EXPECT_NEAR(s.u[0], std::cos(2.0), 0.01) << name;
  }
}

/// Forwards to an integrator and records the size of every attempted and accepted step. With
/// newton_iters set, an accepted step reports the Newton iterations it returns for the step's dt.
class RecordingIntegrator final : public ForwardingIntegrator {
 public:
  explicit RecordingIntegrator(std::unique_ptr<Integrator> inner,
                               std::function<int(double dt)> newton_iters = nullptr)
      : ForwardingIntegrator(*inner), owned_(std::move(inner)), newton_iters_(std::move(newton_iters)) {}
  StepResult step(State& s, double dt) override {
    if (fails && fails(s.t, dt)) {  // a scripted failure: the state is not touched
      rejected.push_back(dt);
      StepResult f;
      f.status = Status::Recoverable;
      f.note = "scripted failure";
      return f;
    }
    StepResult r = inner().step(s, dt);
    if (r.status == Status::Ok && newton_iters_) r.stats.newton_iters = newton_iters_(dt);
    (r.status == Status::Ok ? accepted : rejected).push_back(dt);
    return r;
  }
  std::vector<double> accepted, rejected;
  std::function<bool(double t, double dt)> fails;  ///< if set and true: the attempt fails (Recoverable)

 private:
  std::unique_ptr<Integrator> owned_;  ///< the inner scheme (the base holds a reference to it)
  std::function<int(double)> newton_iters_;
};

/// Answers every Integrator call with something of its own, and counts the calls.
class SpyIntegrator final : public Integrator {
 public:
  std::string_view name() const override { return count("name"), "spy"; }
  Status init(const Model& m, State& s) override {
    count(m.n_dofs() == 1 && s.t == 0.25 ? "init" : "init?");
    return Status::Recoverable;
  }
  std::string init_note() const override { return count("init_note"), "spy note"; }
  void set_cancel(CancelCheck check) override { count(check && check() ? "set_cancel" : "set_cancel?"); }
  StepResult step(State&, double dt) override {
    count("step");
    StepResult r;
    r.dt_taken = 0.5 * dt;
    return r;
  }
  ParamSet describe() const override { return count("describe"), ParamSet{{"spy", "1"}}; }
  double stable_step() const override { return count("stable_step"), 0.125; }
  IntegratorState save_state() const override { return count("save_state"), IntegratorState{{"k", {7}}}; }
  void load_state(const IntegratorState& saved) override { count(saved.count("k") ? "load_state" : "?"); }
  bool step_works(const State& before, const State& after, StepWorks& w) const override {
    w.ext = 3;
    return count(before.t < after.t ? "step_works" : "step_works?"), true;
  }
  void want_energy_parts(bool on) override { count(on ? "want_energy_parts" : "want_energy_parts(false)"); }
  const EnergyParts* step_energy_parts(double t) const override {
    return count("step_energy_parts"), t == 2 ? &parts_ : nullptr;
  }
  bool step_energy_parts_whole() const override { return count("step_energy_parts_whole"), true; }
  bool has_local_error() const override { return count("has_local_error"), true; }
  bool step_is_one_solve() const override { return count("step_is_one_solve"), true; }
  void local_error(const State& before, const State& after, LocalError& e) const override {
    count(before.t < after.t ? "local_error" : "local_error?");
    e.order = 5;
  }
  mutable std::map<std::string, int> calls;

 private:
  void count(const std::string& what) const { ++calls[what]; }
  EnergyParts parts_;
};

TEST(ForwardingIntegrator, ForwardsEveryCallToTheInnerScheme) {
  SpyIntegrator spy;
  ForwardingIntegrator fwd(spy);
  const MatX one = MatX::Ones(1, 1);
  const LinearModel model(one, MatX(), one);
  State s = start(), t = start();  // before and after: told apart by their times
  s.t = 0.25;
  t.t = 0.5;
  EXPECT_EQ(fwd.name(), "spy");
  EXPECT_EQ(fwd.init(model, s), Status::Recoverable);
  EXPECT_EQ(fwd.init_note(), "spy note");
  fwd.set_cancel([] { return true; });
  EXPECT_EQ(fwd.step(s, 0.5).dt_taken, 0.25);
  EXPECT_EQ(fwd.describe().at("spy"), "1");
  EXPECT_EQ(fwd.stable_step(), 0.125);
  EXPECT_EQ(fwd.save_state().at("k")[0], 7);
  fwd.load_state({{"k", {1}}});
  StepWorks w;
  EXPECT_TRUE(fwd.step_works(s, t, w));
  EXPECT_EQ(w.ext, 3);
  fwd.want_energy_parts(true);
  fwd.want_energy_parts(false);
  EXPECT_NE(fwd.step_energy_parts(2), nullptr);
  EXPECT_EQ(fwd.step_energy_parts(1), nullptr);
  EXPECT_TRUE(fwd.step_energy_parts_whole());
  EXPECT_TRUE(fwd.has_local_error());
  EXPECT_TRUE(fwd.step_is_one_solve());
  LocalError e;
  fwd.local_error(s, t, e);
  EXPECT_EQ(e.order, 5);
  const std::map<std::string, int> expected{{"name", 1},
                                            {"init", 1},
                                            {"init_note", 1},
                                            {"set_cancel", 1},
                                            {"step", 1},
                                            {"describe", 1},
                                            {"stable_step", 1},
                                            {"save_state", 1},
                                            {"load_state", 1},
                                            {"step_works", 1},
                                            {"want_energy_parts", 1},
                                            {"want_energy_parts(false)", 1},
                                            {"step_energy_parts", 2},
                                            {"step_energy_parts_whole", 1},
                                            {"has_local_error", 1},
                                            {"step_is_one_solve", 1},
                                            {"local_error", 1}};
  EXPECT_EQ(spy.calls, expected);
}

TEST(RunLoop, GrowBackAfterACutLandingStepNeverExceedsTheRequestedDt) {
  // The failing attempt is the shortened step 0.2 → 0.25 that lands on an output time: it is
  // halved to 0.025, then doubled back after grow_after good steps, 0.05, 0.1, never to 0.2.
  const FlakyModel model(0.22, Status::Recoverable, true);
  RecordingIntegrator integ(integrators().make("newmark", {}));
  State s = start();
  ASSERT_EQ(integ.init(model, s), Status::Ok);
  RunControl c;
  c.t_end = 2.0;
  c.dt = 0.1;
  c.output_every = 0.25;
  c.grow_after = 2;
  Recorder rec;
  const RunSummary sum = run(model, integ, s, c, &rec);
  ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
  ASSERT_EQ(integ.rejected.size(), 1u);
  EXPECT_NEAR(integ.rejected[0], 0.05, 1e-12);  // the landing step 0.2 → 0.25
  const std::vector<double> expected = {0.1, 0.1, 0.025, 0.025, 0.05, 0.05, 0.1};
  ASSERT_GE(integ.accepted.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_NEAR(integ.accepted[k], expected[k], 1e-12) << k;
  for (double h : integ.accepted) EXPECT_LE(h, 0.1 + 1e-12);
  EXPECT_EQ(rec.t.size(), 9u);  // t0 and 0.25 k, k = 1 … 8
  for (std::size_t k = 0; k < rec.t.size(); ++k) EXPECT_EQ(rec.t[k], 0.25 * static_cast<double>(k));
}

TEST(RunLoop, GrowMaxItersKeepsTheCutStepWhileItsStepsConvergeSlowly) {
  // The attempt 0.5 → 0.6 fails once; the first three steps of 0.05 after it take 9 Newton
  // iterations, the later ones 2. grow_after = 2: without grow_max_iters the step doubles after
  // two steps of 0.05; with grow_max_iters = 5 only the steps of at most 5 iterations count, so
  // three slow and two easy steps of 0.05 come before 0.1. A bound at the slow steps' own count
  // (9) lets them count again.
  struct Case {
    int grow_max_iters, steps_at_half;
  };
  for (const Case k : {Case{0, 2}, Case{5, 5}, Case{9, 2}, Case{8, 5}}) {
    const FlakyModel model(0.55, Status::Recoverable, true);
    // 9 iterations for the first three accepted steps below 0.1, 2 for every other one.
    int hard_steps = 3;
    RecordingIntegrator integ(integrators().make("newmark", {}),
                              [&](double dt) { return dt < 0.1 * (1 - 1e-12) && hard_steps-- > 0 ? 9 : 2; });
    State s = start();
    ASSERT_EQ(integ.init(model, s), Status::Ok);
    RunControl c;
    c.t_end = 2.0;
    c.dt = 0.1;
    c.grow_after = 2;
    c.grow_max_iters = k.grow_max_iters;
    const RunSummary sum = run(model, integ, s, c, nullptr);
    ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
    EXPECT_EQ(sum.rejected, 1);
    std::vector<double> expected(5, 0.1);
    expected.insert(expected.end(), k.steps_at_half, 0.05);
    expected.push_back(0.1);
    ASSERT_GE(integ.accepted.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i)
      EXPECT_NEAR(integ.accepted[i], expected[i], 1e-12)
          << "grow_max_iters " << k.grow_max_iters << ", step " << i;
  }
}

TEST(RunLoop, GrowHoldMaxBoundsTheHoldOfStepsThatStayHard) {
  // Two cuts: the attempt 0.5 → 0.6 fails, two steps of 0.05 pass, the attempt 0.6 → 0.65 fails.
  // Every step below 0.1 takes 9 Newton iterations, more than grow_max_iters = 5 at any size, so
  // without a bound the run stays at 0.025 to its end; with grow_hold_max = M the step doubles
  // after M accepted steps of 0.025, and again after M of 0.05 (grow_after = 2 alone would after
  // 2). The count starts again at the second cut (the two steps of 0.05 before it do not count)
  // and at the first doubling.
  for (const int hold : {0, 3, 4, 7}) {  // from 3: at 0.6 the step is still 0.05
    const MatX one = MatX::Ones(1, 1);
    const LinearModel model(one, MatX(), one);
    bool first_failed = false, second_failed = false;
    RecordingIntegrator integ(integrators().make("newmark", {}),
                              [](double dt) { return dt < 0.1 * (1 - 1e-12) ? 9 : 2; });
    integ.fails = [&](double t, double dt) {
      if (!first_failed && std::abs(t - 0.5) < 1e-9) return first_failed = true;
      if (!second_failed && std::abs(t - 0.6) < 1e-9 && std::abs(dt - 0.05) < 1e-9)
        return second_failed = true;
      return false;
    };
    State s = start();
    ASSERT_EQ(integ.init(model, s), Status::Ok);
    RunControl c;
    c.t_end = 2.0;
    c.dt = 0.1;
    c.grow_after = 2;
    c.grow_max_iters = 5;
    c.grow_hold_max = hold;
    const RunSummary sum = run(model, integ, s, c, nullptr);
    ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
    EXPECT_EQ(sum.rejected, 2);
    std::vector<double> expected(5, 0.1);
    expected.insert(expected.end(), 2, 0.05);
    if (hold == 0) {
      expected.insert(expected.end(), 56, 0.025);  // 1.4 s left at 0.025
    } else {
      expected.insert(expected.end(), hold, 0.025);
      expected.insert(expected.end(), hold, 0.05);
      expected.insert(expected.end(), 3, 0.1);
    }
    ASSERT_GE(integ.accepted.size(), expected.size()) << "grow_hold_max " << hold;
    for (std::size_t i = 0; i < expected.size(); ++i)
      EXPECT_NEAR(integ.accepted[i], expected[i], 1e-12) << "grow_hold_max " << hold << ", step " << i;
  }
}

TEST(RunLoop, TooManyCutsStopsWithTheReason) {
  const FlakyModel model(0.5 + 1e-9, Status::Recoverable, false);  // fails for every t > 0.5
  auto integ = integrators().make("newmark", {});
  State s = start();
  ASSERT_EQ(integ->init(model, s), Status::Ok);
  RunControl c;
  c.t_end = 2.0;
  c.dt = 0.1;
  c.max_cuts = 6;
  const RunSummary sum = run(model, *integ, s, c);
  EXPECT_EQ(sum.status, Status::Recoverable);
  EXPECT_EQ(sum.rejected, 7);  // 6 cuts, then the 7th failure stops
  EXPECT_NE(sum.reason.find("6 cuts"), std::string::npos) << sum.reason;
  EXPECT_NE(sum.reason.find("residual could not be evaluated"), std::string::npos)
      << sum.reason;             // the step's note
  EXPECT_NEAR(s.t, 0.5, 1e-12);  // the last accepted state
  EXPECT_EQ(sum.t_final, s.t);
}

TEST(RunLoop, FatalStopsWithTheReason) {
  const FlakyModel model(0.35, Status::Fatal, false);
  for (const std::string name : {"newmark", "central_difference"}) {
    auto integ = integrators().make(name, {});
    State s = start();
    ASSERT_EQ(integ->init(model, s), Status::Ok);
    RunControl c;
    c.t_end = 1.0;
    c.dt = 0.1;
    Recorder rec;
    const RunSummary sum = run(model, *integ, s, c, &rec);
    EXPECT_EQ(sum.status, Status::Fatal) << name;
    EXPECT_EQ(sum.rejected, 0) << name;  // no cutback on Fatal
    EXPECT_NE(sum.reason.find("fatal at t = 0.3"), std::string::npos) << sum.reason;
    EXPECT_NEAR(s.t, 0.3, 1e-12) << name;
    EXPECT_EQ(sum.steps, 3) << name;
    EXPECT_TRUE(rec.ended);
    EXPECT_EQ(rec.status, Status::Fatal);
  }
}

TEST(RunLoop, OutputTimesAreHitExactly) {
  MatX one = MatX::Ones(1, 1);
  const LinearModel model(one, MatX(), one);
  for (double dt : {0.03, 0.025, 0.1, 0.7}) {
    auto integ = integrators().make("newmark", {});  // trapezoidal: energy conserved for any step
    State s = start();
    ASSERT_EQ(integ->init(model, s), Status::Ok);
    RunControl c;
    c.t_end = 1.05;
    c.dt = dt;
    c.output_every = 0.1;
    Recorder rec;
    const RunSummary sum = run(model, *integ, s, c, &rec);
    ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
    ASSERT_EQ(rec.t.size(), 12u) << "dt " << dt;  // t0, 0.1 … 1.0, t_end
    for (int k = 0; k <= 10; ++k) EXPECT_EQ(rec.t[k], k * 0.1) << "dt " << dt << " output " << k;
    EXPECT_EQ(rec.t.back(), 1.05);
    EXPECT_EQ(s.t, 1.05);
    EXPECT_EQ(sum.outputs, 12);
    for (double e : rec.energy_error) EXPECT_LE(e, 1e-12);  // also across the shortened landing steps
  }
  // A step that divides the interval in exact arithmetic does not leave a sliver step behind.
  auto integ = integrators().make("newmark", {});
  State s = start();
  ASSERT_EQ(integ->init(model, s), Status::Ok);
  RunControl c;
  c.t_end = 1.0;
  c.dt = 0.1;
  const RunSummary sum = run(model, *integ, s, c);
  EXPECT_EQ(sum.steps, 10);
  EXPECT_EQ(s.t, 1.0);
}

/// u'' + k u = 0 whose Jacobian has twice the true stiffness: Newton converges only linearly
/// (error factor ≈ ½ per iteration when k dominates J), the consistent start (J = M) is exact.
class WrongJacobianModel final : public Model {
 public:
  explicit WrongJacobianModel(double k) : inner_(MatX::Ones(1, 1), MatX(), k * MatX::Ones(1, 1)) {}
  int n_dofs() const override { return inner_.n_dofs(); }
  const SparsityPattern& pattern() const override { return inner_.pattern(); }
  void mass(PatternMatrix& M) const override { inner_.mass(M); }
  void lumped_mass(Vec& m) const override { inner_.lumped_mass(m); }
  Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const override {
    return inner_.residual(t, u, v, a, r);
  }
  Status jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c,
                  PatternMatrix& J) const override {
    c.c_u *= 2;
    return inner_.jacobian(t, u, v, a, c, J);
  }
  void energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const override {
    inner_.energy_parts(t, u, v, e);
  }

 private:
  LinearModel inner_;
};

TEST(RunLoop, UnconvergedStepIsNeverAccepted) {
  // With max_iters = 2 and a Jacobian off by a factor 2 in k (k = 1e7 ≫ the mass term even after
  // three cuts), Newton never meets its tolerances: every attempt is Recoverable, nothing is
  // accepted, and the state stays the initial one.
  const WrongJacobianModel model(1e7);
  auto integ = integrators().make("newmark", {{"max_iters", "2"}});
  State s = start();
  ASSERT_EQ(integ->init(model, s), Status::Ok) << integ->describe()["init_note"];
  const State s0 = s;
  RunControl c;
  c.t_end = 1.0;
  c.dt = 0.1;
  c.max_cuts = 3;
  const RunSummary sum = run(model, *integ, s, c);
  EXPECT_EQ(sum.status, Status::Recoverable);
  EXPECT_EQ(sum.steps, 0);
  EXPECT_EQ(sum.rejected, 4);
  EXPECT_NE(sum.reason.find("no convergence"), std::string::npos) << sum.reason;
  EXPECT_EQ(s.t, s0.t);
  EXPECT_EQ(s.u, s0.u);
  EXPECT_EQ(s.v, s0.v);
  EXPECT_EQ(s.a, s0.a);
  EXPECT_EQ(sum.totals.newton_iters, 8);  // the work of rejected attempts is counted
  // The same with the true Jacobian converges at once.
  MatX one = MatX::Ones(1, 1);
  const LinearModel good(one, MatX(), 1e7 * one);
  auto ok = integrators().make("newmark", {{"max_iters", "2"}});
  State g = start();
  ASSERT_EQ(ok->init(good, g), Status::Ok);
  EXPECT_EQ(run(good, *ok, g, c).status, Status::Ok);
}

/// An integrator that violates its contract: reports Ok but leaves NaN (once).
class BrokenIntegrator final : public Integrator {
 public:
  std::string_view name() const override { return "broken"; }
  Status init(const Model&, State&) override { return Status::Ok; }
  StepResult step(State& s, double dt) override {
    StepResult r;
    s.t += dt;
    s.u[0] = calls++ == 0 ? std::numeric_limits<double>::quiet_NaN() : s.u[0] + dt;
    r.dt_taken = dt;
    return r;
  }
  ParamSet describe() const override { return {}; }
  int calls = 0;
};

TEST(RunLoop, NonFiniteStateAfterOkIsTreatedAsRecoverable) {
  MatX one = MatX::Ones(1, 1);
  const LinearModel model(one, MatX(), one);
  BrokenIntegrator integ;
  State s = start();
  RunControl c;
  c.t_end = 0.4;
  c.dt = 0.2;
  const RunSummary sum = run(model, integ, s, c);
  ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
  EXPECT_EQ(sum.rejected, 1);
  EXPECT_EQ(s.t, 0.4);
  EXPECT_NEAR(s.u[0], 1.4, 1e-12);  // restored, then 0.1 + 0.1 + 0.2 added
}

TEST(RunLoop, ExplicitBlowUpStopsWithTheReason) {
  MatX one = MatX::Ones(1, 1);
  const LinearModel model(one, MatX(), 1e4 * one);  // ω = 100, dt_crit = 0.02
  for (const bool energy_check : {true, false}) {
    auto integ = integrators().make("central_difference", {{"dt_policy", "free"}});
    State s = start();
    ASSERT_EQ(integ->init(model, s), Status::Ok);
    RunControl c;
    c.t_end = 1000.0;
    c.dt = 0.05;
    c.stability.enabled = energy_check;
    const RunSummary sum = run(model, *integ, s, c);
    EXPECT_EQ(sum.status, Status::Fatal);
    EXPECT_TRUE(sum.unstable);
    EXPECT_EQ(status_name(sum), "unstable");
    // With the check, the energy rule trips long before the state overflows: |λ| = 4.8 a step at
    // Ω = 5 (λ² − (2 − Ω²)λ + 1 = 0), so KE + SE passes 10 E_in within two steps.
    if (energy_check) {
      EXPECT_NE(sum.reason.find("times the energy supplied"), std::string::npos) << sum.reason;
      EXPECT_LE(sum.steps, 3);
    } else {
      EXPECT_NE(sum.reason.find("non-finite"), std::string::npos) << sum.reason;
    }
    EXPECT_TRUE(s.u.allFinite());  // the last accepted (finite) state
  }
}

TEST(RunLoop, BadControlIsAnInputError) {
  MatX one = MatX::Ones(1, 1);
  const LinearModel model(one, MatX(), one);
  auto integ = integrators().make("newmark", {});
  State s = start();
  ASSERT_EQ(integ->init(model, s), Status::Ok);
  RunControl c;
  c.t_end = 1.0;
  c.dt = 0.0;
  EXPECT_THROW(run(model, *integ, s, c), InputError);
  c.dt = 0.1;
  c.t_end = 0.0;
  EXPECT_THROW(run(model, *integ, s, c), InputError);
  c.t_end = 1.0;
  c.output_every = -1;
  EXPECT_THROW(run(model, *integ, s, c), InputError);
  c.output_every = 0;
  c.grow_max_iters = -1;
  EXPECT_THROW(run(model, *integ, s, c), InputError);
  c.grow_max_iters = 0;
  c.grow_hold_max = -1;
  EXPECT_THROW(run(model, *integ, s, c), InputError);
  c.grow_hold_max = c.grow_after - 1;  // a bound below grow_after would grow faster than the rule
  EXPECT_THROW(run(model, *integ, s, c), InputError);
  c.grow_hold_max = c.grow_after;  // the smallest bound allowed
  EXPECT_NO_THROW(run(model, *integ, s, c));
}

}  // namespace
}  // namespace para
