// Error-controlled steps of the Newmark family (para/step_control.hpp, docs/adaptive-steps.md),
// against closed forms:
//  * the undamped SDOF ü + ω²u = 0 (u = cos ωt): with the error per unit step the global error is
//    proportional to the tolerance (slope 1 in log–log over three decades, for the second-order
//    schemes and for Newmark γ > ½); with the error per step the slope is the theory's p/(p+1)
//    of the controlled quantity's local order: 2/3 for the second-order schemes (e_u = O(h³),
//    global O(h²)), 1/2 for Newmark γ > ½ (e_v = O(h²), global O(h));
//  * the error estimate itself: on the SDOF the estimated local error of one step agrees with the
//    true one (the step from the exact state, against cos/sin) to O(h) relatively;
//  * the pendulum released from 60° (the elastic model's motion from GSL's RK8(9) at 1e-12,
//    itself checked against the rigid pendulum's θ(t) from Jacobi's sn): the largest error of the
//    bob's position over 1.35 periods follows the tolerance over three decades with a cable whose
//    axial mode is 32 times the swing's frequency, and stays within 20 times the tolerance with a
//    stiff one (1 000 rad/s);
//  * a mass falling on a slack cable: free fall (ü = g, no error to control) at the largest
//    step, the step cut down where the cable snaps taut, grown back in the free flight after the
//    bounce;
//  * the controller's rules (PI formula, bounds, no growth after a rejection) and the run loop's
//    bookkeeping (rejections counted as error-test failures, every attempt reported, output times
//    hit, no sliver steps), and bad input.
#include <gtest/gtest.h>

#include <gsl/gsl_sf_ellint.h>
#include <gsl/gsl_sf_elljac.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "para/fe/structural_model.hpp"
#include "para/run.hpp"
#include "register.hpp"
#include "scenes.hpp"
#include "spectral.hpp"

namespace para {
namespace {

/// Least-squares slope of log y against log x.
double log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/// Records every attempt the run loop reports.
class AttemptLog final : public RunObserver {
 public:
  void output(const State& s, const StepResult&, const StepStats&, const EnergyLedger&) override {
    output_times.push_back(s.t);
  }
  void attempt(const StepAttempt& a) override { attempts.push_back(a); }
  std::vector<StepAttempt> attempts;
  std::vector<double> output_times;
  std::vector<StepAttempt> accepted() const {
    std::vector<StepAttempt> r;
    for (const StepAttempt& a : attempts)
      if (a.outcome == StepAttempt::Outcome::Accepted) r.push_back(a);
    return r;
  }
};

struct Scheme {
  std::string name;
  ParamSet params;
  bool second_order;
};

const std::vector<Scheme> schemes = {
    {"newmark", {{"gamma", "0.5"}, {"beta", "0.25"}}, true},
    {"generalized_alpha", {{"rho_inf", "0.5"}}, true},
    {"hht", {{"rho_inf", "0.8"}}, true},
    {"newmark", {{"gamma", "0.6"}}, false},
};

std::string label(const Scheme& s) {
  std::string l = s.name;
  for (const auto& [k, v] : s.params) l += " " + k + "=" + v;
  return l;
}

constexpr double omega = 2 * M_PI;  // period 1 s

struct SdofRun {
  double error = 0;  ///< max(|u − cos ωt|, |v + ω sin ωt|/ω) at t_end
  RunSummary summary;
  AttemptLog log;
};

SdofRun run_sdof(const Scheme& sc, double rtol, AdaptiveControl::Per per, double t_end = 5.0) {
  const LinearModel model = spectral::sdof(omega, 0.0);
  auto integ = integrators().make(sc.name, sc.params);
  State s{0.0, Vec::Constant(1, 1.0), Vec::Zero(1), Vec::Zero(1)};
  EXPECT_EQ(integ->init(model, s), Status::Ok);
  RunControl c;
  c.t_end = t_end;
  c.dt = 0.1;  // the largest step: Ω = 0.63
  c.output_every = t_end;
  c.adaptive.enabled = true;
  // The absolute tolerance on the amplitude's scale (1 m, 2π m/s): a purely relative test would
  // demand the relative accuracy of u where u crosses 0.
  c.adaptive.rtol = rtol;
  c.adaptive.atol = rtol;
  c.adaptive.per = per;
  SdofRun r;
  r.summary = run(model, *integ, s, c, &r.log);
  EXPECT_EQ(r.summary.status, Status::Ok) << label(sc) << " rtol " << rtol << ": " << r.summary.reason;
  r.error = std::max(std::abs(s.u[0] - std::cos(omega * s.t)),
                     std::abs(s.v[0] + omega * std::sin(omega * s.t)) / omega);
  return r;
}

/// Three decades: 1e-3 to 1e-6 for the second-order schemes, 1e-2 to 1e-5 for Newmark γ > ½ (its
/// step is proportional to the tolerance: 1.5 million steps at 1e-5 already).
std::vector<double> tolerances(const Scheme& sc) {
  return sc.second_order ? std::vector<double>{1e-3, 1e-4, 1e-5, 1e-6}
                         : std::vector<double>{1e-2, 1e-3, 1e-4, 1e-5};
}

TEST(AdaptiveSteps, GlobalErrorIsProportionalToTheToleranceWithTheErrorPerUnitStep) {
  for (const Scheme& sc : schemes) {
    std::vector<double> errors;
    const std::vector<double> tols = tolerances(sc);
    for (double tol : tols) errors.push_back(run_sdof(sc, tol, AdaptiveControl::Per::UnitStep).error);
    const double slope = log_slope(tols, errors);
    EXPECT_NEAR(slope, 1.0, 0.12) << label(sc) << ": errors " << errors[0] << " " << errors[1] << " "
                                  << errors[2] << " " << errors[3];
    // The constant: the local errors summed over 5 s are 5 · tol (relative to |u| ≤ 1); the global
    // error is that, propagated: within a decade of it, on either side.
    for (std::size_t i = 0; i < errors.size(); ++i) {
      EXPECT_LT(errors[i], 50 * tols[i]) << label(sc) << " tol " << tols[i];
      EXPECT_GT(errors[i], 0.05 * tols[i]) << label(sc) << " tol " << tols[i];
    }
  }
}

TEST(AdaptiveSteps, GlobalErrorFollowsTheTheorysPowerOfTheToleranceWithTheErrorPerStep) {
  for (const Scheme& sc : schemes) {
    std::vector<double> errors;
    const std::vector<double> tols = tolerances(sc);
    for (double tol : tols) errors.push_back(run_sdof(sc, tol, AdaptiveControl::Per::Step).error);
    // Local error ≈ tol per step, e = C h^{p}: h ∝ tol^{1/p}; global error ∝ h^{p−1} ∝ tol^{(p−1)/p}:
    // p = 3 (second order) → 2/3, p = 2 (Newmark γ > ½) → 1/2.
    const double expected = sc.second_order ? 2.0 / 3.0 : 0.5;
    EXPECT_NEAR(log_slope(tols, errors), expected, 0.08)
        << label(sc) << ": errors " << errors[0] << " " << errors[1] << " " << errors[2] << " " << errors[3];
  }
}

TEST(AdaptiveSteps, EstimateMatchesTheTrueLocalErrorOfOneStep) {
  // 40 steps of size h from the exact state at t = 0 (the shifted acceleration of generalized-α and
  // HHT settles: its start-up transient decays like ρ∞^k), then one more step from (u_n, v_n, a_n),
  // against the exact flow from (u_n, v_n): u(t) = u_n cos ωτ + (v_n/ω) sin ωτ, τ = t − t_n.
  const LinearModel model = spectral::sdof(omega, 0.0);
  for (const Scheme& sc : schemes) {
    for (double h : {0.01, 0.005}) {
      auto integ = integrators().make(sc.name, sc.params);
      State s{0.0, Vec::Constant(1, 1.0), Vec::Zero(1), Vec::Zero(1)};
      ASSERT_EQ(integ->init(model, s), Status::Ok);
      for (int k = 0; k < 40; ++k) ASSERT_EQ(integ->step(s, h).status, Status::Ok);
      const State before = s;
      ASSERT_EQ(integ->step(s, h).status, Status::Ok);
      LocalError e;
      integ->local_error(before, s, e);
      const double c = std::cos(omega * h), sn = std::sin(omega * h);
      const double true_u = s.u[0] - (before.u[0] * c + before.v[0] / omega * sn);
      const double true_v = s.v[0] - (-before.u[0] * omega * sn + before.v[0] * c);
      if (sc.second_order) {
        EXPECT_EQ(e.order, 3) << label(sc);
        EXPECT_NEAR(e.u[0] / true_u, 1.0, 20 * h) << label(sc) << " h " << h;
      } else {
        EXPECT_EQ(e.order, 2) << label(sc);
        EXPECT_NEAR(e.v[0] / true_v, 1.0, 20 * h) << label(sc) << " h " << h;
      }
    }
  }
}

// --- the pendulum ----------------------------------------------------------------------------

// One fixed node, a tension-only cable L = 1 m, a 1 kg bob released at rest from θ₀ = 60° with the
// cable stretched by the tension at release, m g cos θ₀ L/EA, so that the axial mode is not set
// ringing; the tension stays above m g cos θ₀ (never slack).
constexpr double L = 1.0, m = 1.0, g = 9.81, theta0 = M_PI / 3;

Scene pendulum_scene(double EA) {
  return test::pendulum_scene(Vec3(L * std::sin(theta0), 0, -L * std::cos(theta0)), EA, m, L, g);
}

/// The bob's displacement at every output.
class Trajectory final : public RunObserver {
 public:
  explicit Trajectory(std::vector<int> dofs) : dofs_(std::move(dofs)) {}
  void output(const State& s, const StepResult&, const StepStats&, const EnergyLedger&) override {
    t.push_back(s.t);
    Vec3 x;
    for (int d = 0; d < 3; ++d) x[d] = s.u[dofs_[d]];
    u.push_back(x);
  }
  std::vector<double> t;
  std::vector<Vec3> u;

 private:
  std::vector<int> dofs_;
};

/// The largest error of the bob's position at T/40 intervals over 1.35 periods, for each
/// tolerance (rtol = atol: m, m/s, the motion's own scale), against GSL's Runge–Kutta–Prince–
/// Dormand (8, 9) at rtol 1e-12 on the same model.
std::vector<double> pendulum_errors(double EA, const Scheme& sc, const std::vector<double>& tols) {
  const double T = 4 * std::sqrt(L / g) * gsl_sf_ellint_Kcomp(std::sin(theta0 / 2), GSL_PREC_DOUBLE);
  const StructuralModel model(pendulum_scene(EA));
  const int n = model.n_dofs();
  const std::vector<int> bob = {model.dofs().dof(1, 0), model.dofs().dof(1, 1), model.dofs().dof(1, 2)};
  auto start = [&] {
    State s{0.0, Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
    const Vec3 radial(std::sin(theta0), 0, -std::cos(theta0));
    for (int d = 0; d < 3; ++d) s.u[bob[d]] = m * g * std::cos(theta0) * L / EA * radial[d];
    return s;
  };
  RunControl c;
  c.t_end = 1.35 * T;
  c.output_every = T / 40;
  Trajectory ref(bob);
  {
    auto gsl = integrators().make("gsl", {{"rtol", "1e-12"}, {"atol", "1e-14"}});
    State s = start();
    EXPECT_EQ(gsl->init(model, s), Status::Ok);
    c.dt = c.output_every;
    EXPECT_EQ(run(model, *gsl, s, c, &ref).status, Status::Ok);
  }
  // The reference is the rigid pendulum's motion, sin(θ/2) = k sn(K(k) − ω₀t | k²), k = sin(θ₀/2)
  // (Jacobi's sn), to within what the cable's stretch (m g L/EA) changes in 1.35 periods.
  for (std::size_t i = 0; i < ref.t.size(); ++i) {
    const double k = std::sin(theta0 / 2);
    double sn = 0, cn = 0, dn = 0;
    gsl_sf_elljac_e(gsl_sf_ellint_Kcomp(k, GSL_PREC_DOUBLE) - std::sqrt(g / L) * ref.t[i], k * k, &sn, &cn,
                    &dn);
    const Vec3 x = L * Vec3(std::sin(theta0), 0, -std::cos(theta0)) + ref.u[i];
    EXPECT_NEAR(std::atan2(x[0], -x[2]), 2 * std::asin(k * sn), 30 * m * g / EA)
        << "reference at t = " << ref.t[i];
  }
  std::vector<double> errors;
  for (double tol : tols) {
    auto integ = integrators().make(sc.name, sc.params);
    State s = start();
    EXPECT_EQ(integ->init(model, s), Status::Ok);
    Trajectory traj(bob);
    // The largest step below the pendulum's nonlinear stability limit of generalized-α ρ∞ = 0.5
    // (2.8 × 0.01 s, docs/studies.md: the error estimate does not see its onset).
    c.dt = 0.01;
    c.adaptive.enabled = true;
    c.adaptive.rtol = tol;
    c.adaptive.atol = tol;
    const RunSummary sum = run(model, *integ, s, c, &traj);
    EXPECT_EQ(sum.status, Status::Ok) << label(sc) << ": " << sum.reason;
    double e = 0;
    for (std::size_t i = 0; i < std::min(ref.t.size(), traj.t.size()); ++i)
      e = std::max(e, (traj.u[i] - ref.u[i]).cwiseAbs().maxCoeff());
    errors.push_back(traj.t.size() == ref.t.size() ? e : std::numeric_limits<double>::infinity());
  }
  return errors;
}

TEST(AdaptiveSteps, PendulumGlobalErrorFollowsTheTolerance) {
  // EA = 1e4 N: the axial mode at 100 rad/s, 32 times the swing's frequency (an elastic pendulum,
  // not a stiff one at these tolerances).
  const std::vector<double> tols = {1e-4, 1e-5, 1e-6, 1e-7};
  for (const Scheme& sc : {schemes[0], schemes[1], schemes[2]}) {
    const std::vector<double> errors = pendulum_errors(1e4, sc, tols);
    EXPECT_NEAR(log_slope(tols, errors), 1.0, 0.15)
        << label(sc) << ": errors " << ::testing::PrintToString(errors);
    for (std::size_t i = 0; i < errors.size(); ++i)
      EXPECT_LT(errors[i], 20 * tols[i]) << label(sc) << " tol " << tols[i];
  }
}

TEST(AdaptiveSteps, PendulumWithAStiffCableKeepsTheErrorBoundedByTheTolerance) {
  // EA = 1e6 N: the axial mode at 1 000 rad/s. Its ringing, nanometres that the steps excite and
  // that the state's acceleration shows at ω² times that, enters the estimate at tight tolerances,
  // so the steps shrink more slowly than tol^(1/2) and the error falls only about as tol^(2/3)
  // (measured: 0.65 to 0.85); it stays within 20 times the tolerance (docs/adaptive-steps.md §3).
  const std::vector<double> tols = {1e-4, 1e-5, 1e-6, 1e-7};
  for (const Scheme& sc : {schemes[0], schemes[1], schemes[2]}) {
    const std::vector<double> errors = pendulum_errors(1e6, sc, tols);
    const double slope = log_slope(tols, errors);
    EXPECT_GT(slope, 0.5) << label(sc) << ": errors " << ::testing::PrintToString(errors);
    EXPECT_LT(slope, 1.1) << label(sc);
    for (std::size_t i = 0; i < errors.size(); ++i)
      EXPECT_LT(errors[i], 20 * tols[i]) << label(sc) << " tol " << tols[i];
  }
}

// --- a slack cable snapping taut -------------------------------------------------------------

TEST(AdaptiveSteps, StepGrowsInFreeFallAndShrinksWhereTheCableSnapsTaut) {
  // A 1 kg mass hangs 0.5 m below the anchor of a 1 m cable (slack), released from rest: free fall
  // (ü = g: the estimate is 0, the step grows to its largest), the cable goes taut at
  // t_snap = √(2 · 0.5/g) = 0.319 s and stops the mass within ~π/ω = 10 ms (ω = √(EA/(mL)) =
  // 316 rad/s), which throws it back up into free flight on a slack cable again.
  Scene sc;
  sc.nodes = {Vec3(0, 0, 0), Vec3(0, 0, -0.5)};
  sc.fixed = {{true, true, true}, {false, false, false}};
  sc.cable_properties.push_back({"line", 1e5, 0.0, 0.0, 0.0});
  sc.cables.push_back({{0, 1}, 0, 1.0, -1});
  sc.point_masses.push_back({1, 1.0, 0.0});
  sc.gravity = Vec3(0, 0, -9.81);
  const StructuralModel model(sc);
  const double t_snap = std::sqrt(2 * 0.5 / 9.81);
  for (const Scheme& s : {schemes[1], schemes[0]}) {
    auto integ = integrators().make(s.name, s.params);
    const int n = model.n_dofs();
    State st{0.0, Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
    ASSERT_EQ(integ->init(model, st), Status::Ok);
    AttemptLog log;
    RunControl c;
    c.dt = 0.02;
    c.t_end = 0.6;
    c.output_every = 0.1;
    c.adaptive.enabled = true;
    c.adaptive.rtol = 1e-4;
    c.adaptive.atol = 1e-9;
    const RunSummary sum = run(model, *integ, st, c, &log);
    ASSERT_EQ(sum.status, Status::Ok) << label(s) << ": " << sum.reason;
    double fall_max = 0, snap_min = 1, flight_max = 0;
    for (const StepAttempt& a : log.accepted()) {
      if (a.t + a.dt < t_snap - 0.02) fall_max = std::max(fall_max, a.dt);
      if (std::abs(a.t - t_snap) < 0.01) snap_min = std::min(snap_min, a.dt);
      if (a.t > t_snap + 0.1) flight_max = std::max(flight_max, a.dt);
    }
    EXPECT_NEAR(fall_max, c.dt, 1e-12) << label(s) << ": free fall reaches the largest step";
    EXPECT_LT(snap_min, fall_max / 20) << label(s) << ": the snap is resolved";
    EXPECT_GT(flight_max, 10 * snap_min) << label(s) << ": the step grows back in the free flight";
    // The snap's steps are rejected ones too: the controller found them by the error test.
    EXPECT_GT(sum.totals.error_test_fails, 0) << label(s);
  }
}

// --- the controller and the run loop ---------------------------------------------------------

TEST(AdaptiveSteps, ControllerFollowsThePiFormulaAndItsBounds) {
  AdaptiveControl c;
  StepSizeController ctl(c);
  // First step (p = 3, per unit step: q = 2): the elementary controller 0.9 E^(−1/2).
  EXPECT_NEAR(ctl.factor(0.25, 3), 0.9 * 2.0, 1e-14);
  // Then the PI: 0.9 E^(−0.7/2) E_prev^(0.4/2).
  EXPECT_NEAR(ctl.factor(0.5, 3), 0.9 * std::pow(0.5, -0.35) * std::pow(0.25, 0.2), 1e-14);
  // Bounds: a tiny error grows by max_factor at most, a huge one shrinks by min_factor at most.
  EXPECT_EQ(ctl.factor(1e-12, 3), c.max_factor);
  EXPECT_EQ(ctl.factor(1e12, 3), c.min_factor);
  // After a rejection the next accepted step does not grow, whatever its error.
  EXPECT_TRUE(ctl.after_rejection());
  EXPECT_EQ(ctl.factor(1e-6, 3), 1.0);
  // A rejected step always shrinks, even when E is just above 1; a second rejection in a row by 4.
  EXPECT_NEAR(ctl.factor(1.0000001, 3), 0.9 * std::pow(1.0000001, -0.5), 1e-14);
  EXPECT_EQ(ctl.factor(1.0000001, 3), 0.25);
  EXPECT_EQ(ctl.factor(1.0000001, 3), 0.25);
  // Per step, q = p.
  AdaptiveControl per_step;
  per_step.per = AdaptiveControl::Per::Step;
  StepSizeController ctl3(per_step);
  EXPECT_NEAR(ctl3.factor(0.125, 3), 0.9 * 2.0, 1e-14);
  EXPECT_NEAR(ctl3.scaled_error(0.01, 0.1), 0.01, 0);
  EXPECT_NEAR(ctl.scaled_error(0.01, 0.1), 0.1, 1e-16);
}

TEST(AdaptiveSteps, RunLoopCountsRejectionsHitsOutputsAndLeavesNoSliver) {
  const SdofRun r = run_sdof(schemes[0], 1e-5, AdaptiveControl::Per::UnitStep, 1.0);
  long accepted = 0, rejected = 0;
  double min_dt = 1;
  for (const StepAttempt& a : r.log.attempts) {
    if (a.outcome == StepAttempt::Outcome::Accepted) {
      ++accepted;
      EXPECT_LE(a.error, 1.0);
      min_dt = std::min(min_dt, a.dt);
    } else {
      EXPECT_EQ(a.outcome, StepAttempt::Outcome::ErrorTest);
      EXPECT_GT(a.error, 1.0);
      ++rejected;
    }
  }
  EXPECT_EQ(accepted, r.summary.steps);
  EXPECT_EQ(rejected, r.summary.totals.error_test_fails);
  EXPECT_EQ(r.summary.rejected, 0);  // no Newton failure on a linear problem
  // Consecutive accepted attempts join up: each starts where the previous ended.
  const std::vector<StepAttempt> acc = r.log.accepted();
  for (std::size_t i = 1; i < acc.size(); ++i) EXPECT_NEAR(acc[i].t, acc[i - 1].t + acc[i - 1].dt, 1e-12);
  // The last step lands on t_end: no step much below the run's smallest (the start's), no sliver.
  EXPECT_DOUBLE_EQ(r.log.output_times.back(), 1.0);
  EXPECT_GT(acc.back().dt, 0.2 * min_dt);
}

TEST(AdaptiveSteps, BadControlsAndIntegratorsWithoutAnEstimateAreRefused) {
  const LinearModel model = spectral::sdof(omega, 0.0);
  auto run_with = [&](const std::string& name, ParamSet p, AdaptiveControl a) {
    auto integ = integrators().make(name, p);
    State s{0.0, Vec::Constant(1, 1.0), Vec::Zero(1), Vec::Zero(1)};
    integ->init(model, s);
    RunControl c;
    c.t_end = 1;
    c.dt = 0.01;
    c.adaptive = a;
    return run(model, *integ, s, c);
  };
  AdaptiveControl ok;
  ok.enabled = true;
  try {
    run_with("central_difference", {}, ok);
    FAIL() << "central difference has no estimate";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("central_difference"), std::string::npos) << e.what();
  }
  for (auto [field, value] : {std::pair{"rtol", 0.0}, std::pair{"rtol", 1.0}, std::pair{"atol", 0.0},
                              std::pair{"safety", 1.5}, std::pair{"max_factor", 1.0}}) {
    AdaptiveControl bad = ok;
    (std::string(field) == "rtol"     ? bad.rtol
     : std::string(field) == "atol"   ? bad.atol
     : std::string(field) == "safety" ? bad.safety
                                      : bad.max_factor) = value;
    try {
      run_with("newmark", {}, bad);
      FAIL() << field << " = " << value << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace para
