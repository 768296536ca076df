// SUNDIALS IDA through the Integrator interface (docs/formulation.md §8; docs/integrators.md §2):
// error against the exact SDOF solution as the tolerance falls, the energy sign of maximum order
// 2 versus 3 on an undamped oscillator, the iteration matrix against finite differences, and the
// error model (recoverable, fatal, exceptions).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "delegating_model.hpp"
#include "demo_scene.hpp"
#include "gsl_reference.hpp"
#include "para/fe/structural_model.hpp"
#include "para/linear_model.hpp"
#include "para/run.hpp"
#include "sundials/ida_integrator.hpp"

namespace para {
namespace {

constexpr double kOmega = 2 * std::numbers::pi;  // 1 Hz

LinearModel oscillator() {
  MatX M(1, 1), K(1, 1);
  M << 1.0;
  K << kOmega * kOmega;
  return LinearModel(M, MatX(), K);
}

State start(double u0, double v0) {
  State s;
  s.u = Vec::Constant(1, u0);
  s.v = Vec::Constant(1, v0);
  return s;
}

/// |u − cos ωt| at t = 10 periods.
double ida_error(double rtol, int max_order) {
  const LinearModel m = oscillator();
  IdaIntegrator ida(
      {.rtol = rtol, .atol_u = 1e-3 * rtol, .atol_v = 1e-3 * rtol * kOmega, .max_order = max_order});
  State s = start(1.0, 0.0);
  EXPECT_EQ(ida.init(m, s), Status::Ok);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(ida.step(s, 0.1).status, Status::Ok);
  EXPECT_NEAR(s.t, 10.0, 1e-12);
  return std::abs(s.u[0] - std::cos(kOmega * s.t));
}

TEST(Ida, ErrorFallsWithToleranceAndStaysWithinAMultipleOfRtol) {
  // Maximum order 2 (A-stable BDF): over 10 periods the global error stays below 100 rtol
  // (amplitude 1) and falls at least 10× per 100× tolerance (measured: 7e-3, 7e-6, 6e-8 for
  // rtol 1e-4, 1e-6, 1e-8 — about 70, 7 and 6 rtol).
  double prev = 1.0;
  for (double rtol : {1e-4, 1e-6, 1e-8}) {
    const double err = ida_error(rtol, 2);
    EXPECT_LT(err, 100 * rtol) << "rtol " << rtol;
    EXPECT_LT(err, 0.1 * prev) << "rtol " << rtol;
    prev = err;
  }
  // Maximum order 5: far fewer steps but the error is not monotone in rtol on this undamped
  // oscillator (measured 1.1e-4, 5.4e-5, 1.2e-6); it stays within 500 rtol.
  for (double rtol : {1e-4, 1e-6, 1e-8}) EXPECT_LT(ida_error(rtol, 5), 500 * rtol) << "rtol " << rtol;
}

TEST(Ida, ACancellationEndsTheRunWithinAStepAtItsLastAcceptedState) {
  // One output interval for the whole run: the run loop asks before its single step only, so
  // only IDA's own check (at every residual) can stop it early.
  const LinearModel m = oscillator();
  IdaIntegrator ida({.rtol = 1e-10, .max_order = 2});
  State s = start(1.0, 0.0);
  ASSERT_EQ(ida.init(m, s), Status::Ok);
  int asked = 0;
  RunControl c;
  c.t_end = 100.0;
  c.dt = 100.0;
  c.output_every = 100.0;
  c.cancelled = [&] { return ++asked > 200; };
  const RunSummary r = run(m, ida, s, c);
  EXPECT_TRUE(r.cancelled) << r.reason;
  EXPECT_EQ(r.steps, 0);
  EXPECT_EQ(s.t, 0.0);  // the last accepted state: the start
  EXPECT_EQ(s.u[0], 1.0);
  EXPECT_GT(asked, 200);
  EXPECT_LT(asked, 400);  // stopped at the first residual after the request, not at t_end
}

TEST(Ida, ReportsItsOwnCountersAsSuch) {
  const LinearModel m = oscillator();
  IdaIntegrator ida({.rtol = 1e-6, .max_order = 4});
  State s = start(1.0, 0.0);
  ASSERT_EQ(ida.init(m, s), Status::Ok);
  StepStats total;
  for (int k = 0; k < 10; ++k) {
    const StepResult r = ida.step(s, 0.1);
    ASSERT_EQ(r.status, Status::Ok);
    EXPECT_GE(r.stats.order, 1);
    EXPECT_LE(r.stats.order, 4);
    total += r.stats;
  }
  const auto c = ida.counters();
  EXPECT_EQ(total.internal_steps, c.steps);
  EXPECT_EQ(total.error_test_fails, c.error_test_fails);
  EXPECT_EQ(total.nonlinear_fails, c.nonlinear_fails);
  EXPECT_EQ(total.factorizations, c.setups);
  EXPECT_EQ(total.order, c.last_order);
  EXPECT_GT(c.steps, 10);        // IDA's own steps, not the 10 output calls
  EXPECT_LT(c.setups, c.steps);  // modified Newton: fewer factorizations than steps
}

/// A linear oscillator under a ramp load F·min(t/t1, 1) whose corner at t1 is a schedule breakpoint.
LinearModel ramp_loaded(double F, double t1) {
  MatX M(1, 1), K(1, 1);
  M << 1.0;
  K << kOmega * kOmega;
  return LinearModel(M, MatX(), K, [F, t1](double t, Vec& f) { f[0] = F * std::min(t / t1, 1.0); });
}

class WithCorner final : public test::DelegatingModel {
 public:
  WithCorner(const Model& inner, double t1) : DelegatingModel(inner), t1_(t1) {}
  std::vector<double> schedule_breakpoints() const override { return {t1_}; }

 private:
  double t1_;
};

TEST(Ida, ScheduleCornerIsAStopTimeAndTheForcedResponseIsExact) {
  // u'' + ω²u = F min(t/t1, 1), u(0) = u'(0) = 0. For t ≤ t1: u = F/(ω² t1) (t − sin ωt/ω);
  // after t1: u = F/ω² + A cos ω(t−t1) + B sin ω(t−t1), continuous in u and u' at t1.
  const double F = 3.0, t1 = 0.37, w = kOmega;
  const LinearModel loaded = ramp_loaded(F, t1);
  const WithCorner m(loaded, t1);
  IdaIntegrator ida({.rtol = 1e-9, .atol_u = 1e-12, .atol_v = 1e-11});
  State s = start(0.0, 0.0);
  ASSERT_EQ(ida.init(m, s), Status::Ok);
  for (int k = 0; k < 20; ++k) ASSERT_EQ(ida.step(s, 0.1).status, Status::Ok);
  const double k1 = F / (w * w * t1);
  const double u1 = k1 * (t1 - std::sin(w * t1) / w), v1 = k1 * (1 - std::cos(w * t1));
  const double A = u1 - F / (w * w), B = v1 / w, t = s.t;
  const double exact = F / (w * w) + A * std::cos(w * (t - t1)) + B * std::sin(w * (t - t1));
  EXPECT_NEAR(s.u[0], exact, 1e-7 * F / (w * w));
}

TEST(Ida, ConsistentInitialAcceleration) {
  const LinearModel m = oscillator();
  IdaIntegrator ida({});
  State s = start(0.3, 0.0);
  ASSERT_EQ(ida.init(m, s), Status::Ok);
  EXPECT_NEAR(s.a[0], -kOmega * kOmega * 0.3, 1e-12);
}

/// Energy change after 100 periods of u'' + ω²u = 0 (rtol 1e-6). BDF orders above 2 are not
/// A-stable: order 3 has negative damping on the imaginary axis and adds energy; orders 1–2
/// remove it (docs/integrators.md §1.11: BDF2 ξ̄ > 0, BDF3 ξ̄ < 0).
double energy_change(int max_order) {
  const LinearModel m = oscillator();
  IdaIntegrator ida({.rtol = 1e-6, .atol_u = 1e-8, .atol_v = 1e-8 * kOmega, .max_order = max_order});
  State s = start(1.0, 0.0);
  EXPECT_EQ(ida.init(m, s), Status::Ok);
  EXPECT_EQ(ida.step(s, 100.0).status, Status::Ok);
  const double E0 = 0.5 * kOmega * kOmega;
  return (0.5 * s.v[0] * s.v[0] + 0.5 * kOmega * kOmega * s.u[0] * s.u[0] - E0) / E0;
}

TEST(Ida, EnergySignOfMaxOrderTwoVersusThree) {
  const double d2 = energy_change(2), d3 = energy_change(3), d5 = energy_change(5);
  RecordProperty("energy_change_maxord2", std::to_string(d2));
  RecordProperty("energy_change_maxord3", std::to_string(d3));
  RecordProperty("energy_change_maxord5", std::to_string(d5));
  EXPECT_LT(d2, 0.0) << "max order 2 dissipates";
  EXPECT_GT(d3, 0.0) << "max order 3 adds energy";
  EXPECT_LT(std::abs(d5), 1e-2);
}

TEST(Ida, IterationMatrixMatchesFiniteDifferences) {
  // Both block rows of ∂F/∂y + c_j ∂F/∂ẏ on a nonlinear cable–membrane model with drag.
  Scene sc = demo_scene({.cells = 2, .line_segments = 2});
  sc.air.wind = Vec3(1, 0, 0);
  const StructuralModel m(sc);
  IdaIntegrator ida({});
  const int n = m.n_dofs();
  State s;
  s.u = Vec::Zero(n);
  s.v = Vec::Zero(n);
  ASSERT_EQ(ida.init(m, s), Status::Ok);
  std::mt19937 gen(4);
  std::normal_distribution<double> nd;
  Vec y(2 * n), yp(2 * n);
  for (int i = 0; i < n; ++i) y[i] = 0.01 * nd(gen), y[n + i] = nd(gen), yp[i] = nd(gen), yp[n + i] = nd(gen);
  // Stretch the canopy 1 % so the tapes are taut away from their kink.
  Eigen::Matrix3Xd x;
  m.positions(0.0, Vec::Zero(n), x);
  for (int N = 0; N < m.n_nodes(); ++N)
    for (int i = 0; i < 2; ++i)
      if (int d = m.dofs().dof(N, i); d >= 0) y[d] = 0.01 * x(i, N) + 1e-4 * nd(gen);
  const double cj = 350.0, t = 0.3;
  const MatX J = ida.iteration_matrix(t, cj, y, yp);
  MatX fd(2 * n, 2 * n);
  for (int j = 0; j < 2 * n; ++j) {
    const double h = 1e-6 * (1 + std::abs(y[j]));
    Vec yh = y, yph = yp;
    yh[j] += h;
    yph[j] += cj * h;
    const Vec Fp = ida.residual_of(t, yh, yph);
    yh[j] -= 2 * h;
    yph[j] -= 2 * cj * h;
    const Vec Fm = ida.residual_of(t, yh, yph);
    fd.col(j) = (Fp - Fm) / (2 * h);
  }
  EXPECT_LE((J - fd).cwiseAbs().maxCoeff(), 1e-6 * fd.cwiseAbs().maxCoeff());
}

/// Wraps a model and injects failures into its residual.
class FlakyModel final : public test::DelegatingModel {
 public:
  enum class Mode { RecoverableOnce, FatalAfter, ThrowAfter };
  FlakyModel(const Model& inner, Mode mode, int after) : DelegatingModel(inner), mode_(mode), after_(after) {}
  Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const override {
    const Status s = inner_.residual(t, u, v, a, r);
    if (++calls_ <= after_) return s;
    switch (mode_) {
      case Mode::RecoverableOnce:
        if (!fired_) {
          fired_ = true;
          return Status::Recoverable;
        }
        return s;
      case Mode::FatalAfter:
        return Status::Fatal;
      case Mode::ThrowAfter:
        throw std::runtime_error("model exploded");
    }
    return s;
  }
  bool fired() const { return fired_; }

 private:
  Mode mode_;
  int after_;
  mutable int calls_ = 0;
  mutable bool fired_ = false;
};

TEST(Ida, RecoverableOnceIsRetriedAndSucceeds) {
  const LinearModel inner = oscillator();
  const FlakyModel m(inner, FlakyModel::Mode::RecoverableOnce, 20);
  IdaIntegrator ida({.rtol = 1e-8, .atol_u = 1e-10, .atol_v = 1e-10});
  State s = start(1.0, 0.0);
  ASSERT_EQ(ida.init(m, s), Status::Ok);
  const StepResult r = ida.step(s, 1.0);
  EXPECT_TRUE(m.fired());
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_GE(r.stats.rejected, 1);
  EXPECT_NEAR(s.u[0], std::cos(kOmega * 1.0), 1e-5);
}

TEST(Ida, FatalStopsTheStepWithAReason) {
  const LinearModel inner = oscillator();
  const FlakyModel m(inner, FlakyModel::Mode::FatalAfter, 20);
  IdaIntegrator ida({});
  State s = start(1.0, 0.0);
  ASSERT_EQ(ida.init(m, s), Status::Ok);
  const StepResult r = ida.step(s, 1.0);
  EXPECT_EQ(r.status, Status::Fatal);
  EXPECT_NE(r.note.find("IDA_RES_FAIL"), std::string::npos) << r.note;
}

TEST(Ida, ExceptionInACallbackReachesTheCaller) {
  const LinearModel inner = oscillator();
  const FlakyModel m(inner, FlakyModel::Mode::ThrowAfter, 20);
  IdaIntegrator ida({});
  State s = start(1.0, 0.0);
  ASSERT_EQ(ida.init(m, s), Status::Ok);
  EXPECT_THROW(
      {
        try {
          ida.step(s, 1.0);
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "model exploded");
          throw;
        }
      },
      std::runtime_error);
}

TEST(Ida, RejectsOutOfRangeParameters) {
  EXPECT_THROW(IdaIntegrator({.max_order = 6}), InputError);
  EXPECT_THROW(IdaIntegrator({.max_order = 0}), InputError);
  EXPECT_THROW(IdaIntegrator({.rtol = 0}), InputError);
  EXPECT_THROW(IdaIntegrator({.atol_v = -1}), InputError);
}

}  // namespace
}  // namespace para

namespace para {
namespace {

TEST(GslReference, OscillatorToTightTolerance) {
  const LinearModel m = oscillator();
  GslReference gsl({.rtol = 1e-12, .atol = 1e-14});
  State s = start(1.0, 0.0);
  ASSERT_EQ(gsl.init(m, s), Status::Ok);
  EXPECT_NEAR(s.a[0], -kOmega * kOmega, 1e-10);
  for (int k = 0; k < 10; ++k) ASSERT_EQ(gsl.step(s, 0.5).status, Status::Ok);
  EXPECT_NEAR(s.u[0], std::cos(kOmega * 5.0), 1e-9);
  EXPECT_NEAR(s.v[0], -kOmega * std::sin(kOmega * 5.0), 1e-8);
}

}  // namespace
}  // namespace para
