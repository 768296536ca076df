// The verification problems against their known answers (docs/problems.md), each run through the one
// run loop with the default implicit integrator (trapezoidal Newmark) at its suggested step.
// Tolerances are the problems' own (Reference::tolerance), stated in problems/verification.cpp.
#include <gtest/gtest.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <cmath>

#include "para/fe/structural_model.hpp"
#include "para/run.hpp"
#include "problem_registry.hpp"
#include "register.hpp"  // integrators()
#include "verification.hpp"

namespace para {
namespace {

/// Records probe positions and velocities (StructuralModel) or u (other models) at every output.
class Recorder final : public RunObserver {
 public:
  Recorder(const Model& m, std::vector<Probe> probes) : model_(m), probes_(std::move(probes)) {}
  void output(const State& s, const StepResult&, const StepStats&, const EnergyLedger&) override {
    t.push_back(s.t);
    if (const auto* sm = dynamic_cast<const StructuralModel*>(&model_)) {
      Eigen::Matrix3Xd x, v;
      sm->positions(s.t, s.u, x);
      sm->dofs().scatter(s.v, v);
      std::vector<Vec3> px, pv;
      for (const auto& p : probes_) px.push_back(x.col(p.node)), pv.push_back(v.col(p.node));
      pos.push_back(px);
      vel.push_back(pv);
    }
    u0.push_back(s.u[0]);
  }
  std::vector<double> t, u0;
  std::vector<std::vector<Vec3>> pos, vel;

 private:
  const Model& model_;
  std::vector<Probe> probes_;
};

struct Outcome {
  Outcome(std::unique_ptr<Problem> p, std::unique_ptr<Model> m)
      : problem(std::move(p)), model(std::move(m)), rec(*model, problem->probes()) {}
  std::unique_ptr<Problem> problem;
  std::unique_ptr<Model> model;
  Recorder rec;
  RunSummary summary;
};

std::unique_ptr<Outcome> run_problem(const std::string& name, const ParamSet& params = {},
                                     const std::string& integrator = "newmark",
                                     const ParamSet& iparams = {}) {
  auto problem = problems().make(name, params);
  auto model = problem->make_model();
  auto out = std::make_unique<Outcome>(std::move(problem), std::move(model));
  State s = out->problem->initial_state(*out->model);
  auto integ = integrators().make(integrator, iparams);
  EXPECT_EQ(integ->init(*out->model, s), Status::Ok);
  const TimeSpan span = out->problem->time_span();
  RunControl c;
  c.t_end = span.t_end;
  c.dt = span.dt;
  c.output_every = span.output_every;
  out->summary = run(*out->model, *integ, s, c, &out->rec);
  EXPECT_EQ(out->summary.status, Status::Ok) << out->summary.reason;
  return out;
}

/// Mean period from upward zero crossings of a sampled signal (linear interpolation).
double mean_period(const std::vector<double>& t, const std::vector<double>& y) {
  std::vector<double> up;
  for (std::size_t k = 1; k < y.size(); ++k)
    if (y[k - 1] < 0 && y[k] >= 0)
      up.push_back(t[k - 1] + (t[k] - t[k - 1]) * (-y[k - 1]) / (y[k] - y[k - 1]));
  if (up.size() < 2) return NAN;
  return (up.back() - up.front()) / static_cast<double>(up.size() - 1);
}

TEST(Verification, SdofPeriod) {
  const auto o = run_problem("sdof");
  const Reference ref = o->problem->references()[0];
  EXPECT_NEAR(mean_period(o->rec.t, o->rec.u0), ref.value, ref.tolerance * ref.value);
}

TEST(Verification, TerminalVelocity) {
  const auto o = run_problem("terminal_velocity");
  const Reference ref = o->problem->references()[0];
  const double vz = o->rec.vel.back()[0].z();
  EXPECT_NEAR(vz, ref.value, ref.tolerance * std::abs(ref.value)) << ref.source;
  EXPECT_NEAR(o->rec.vel.back()[0].x(), 0.0, 1e-12);
}

TEST(Verification, TautStringFundamentalFrequency) {
  const auto o = run_problem("taut_string");
  const Reference ref = o->problem->references()[0];
  std::vector<double> y;
  for (const auto& p : o->rec.pos) y.push_back(p[0].y());
  const double f = 1.0 / mean_period(o->rec.t, y);
  EXPECT_NEAR(f, ref.value, ref.tolerance * ref.value) << ref.source;
}

TEST(Verification, TautStringSecondMode) {
  const auto o = run_problem("taut_string", {{"mode", "2"}});
  const Reference ref = o->problem->references()[0];
  std::vector<double> y;
  for (const auto& p : o->rec.pos) y.push_back(p[1].y());  // the quarter point is an antinode
  EXPECT_NEAR(1.0 / mean_period(o->rec.t, y), ref.value, ref.tolerance * ref.value);
}

TEST(Verification, PendulumPeriod) {
  const auto o = run_problem("pendulum");
  const Reference ref = o->problem->references()[0];
  std::vector<double> x;
  for (const auto& p : o->rec.pos) x.push_back(p[0].x());
  EXPECT_NEAR(mean_period(o->rec.t, x), ref.value, ref.tolerance * ref.value) << ref.source;
}

TEST(Verification, PendulumWithIdaErrorFallsWithTolerance) {
  // IDA (maximum order 5) on the same pendulum: the period error falls as rtol falls and is
  // within the problem's tolerance at rtol = 1e-6.
  double prev = 1.0;
  for (const char* rtol : {"1e-4", "1e-6", "1e-8"}) {
    const auto o =
        run_problem("pendulum", {}, "ida", {{"rtol", rtol}, {"atol_u", "1e-10"}, {"atol_v", "1e-9"}});
    const Reference ref = o->problem->references()[0];
    std::vector<double> x;
    for (const auto& p : o->rec.pos) x.push_back(p[0].x());
    const double err = std::abs(mean_period(o->rec.t, x) - ref.value) / ref.value;
    if (std::string(rtol) == "1e-6") {
      EXPECT_LT(err, ref.tolerance) << "rtol " << rtol;
    }
    EXPECT_LT(err, prev) << "rtol " << rtol;
    prev = err;
  }
}

TEST(Verification, ElasticCatenarySag) {
  const auto o = run_problem("catenary");
  const Reference ref = o->problem->references()[0];
  const double sag = -o->rec.pos.back()[0].z();
  EXPECT_NEAR(sag, ref.value, ref.tolerance * ref.value) << ref.source;
  EXPECT_LT(o->rec.vel.back()[0].norm(), 1e-6);  // at rest
}

TEST(Verification, ClosedFormsAgainstLimits) {
  // Small-angle pendulum: T → 2π √(L/g); catenary with a huge EA and a small sag: the
  // inextensible parabola sag ≈ √(3 span (L0 − span) / 8).
  const double T0 = 2 * M_PI * std::sqrt(1 / 9.81), th = 1e-3;
  EXPECT_NEAR(closed_form::pendulum_period(1.0, 9.81, th), T0 * (1 + th * th / 16), 1e-12);
  const auto c = closed_form::elastic_catenary(100.0, 100.01, 1.0, 1e12);
  EXPECT_NEAR(c.sag, std::sqrt(3 * 100.0 * 0.01 / 8), 2e-3 * c.sag);
  EXPECT_THROW(closed_form::elastic_catenary(10, 9, 1, 1), InputError);
}

TEST(Verification, HenckySeriesAgainstShooting) {
  // The series against an independent solution of the same boundary-value problem: integrate
  // s'' = −3 s'/ρ − 1/(8 s²) from ρ = 0 (s = b0, s' = 0; the first two series terms start it off
  // the singular point) with GSL's rk8pd, check the boundary condition (1 − ν) s(1) + s'(1) = 0 and
  // the centre deflection w0 = (a/2) (qa/Eh)^{1/3} ∫ ρ/s dρ carried as a third state.
  const double a = 0.5, h = 3e-5, E = 2e8, nu = 0.3, q = 3.0;
  const auto c = closed_form::hencky_membrane(a, h, E, nu, q);
  struct Sys {
    static int f(double rho, const double y[], double dy[], void*) {
      dy[0] = y[1];
      dy[1] = -3 * y[1] / rho - 1 / (8 * y[0] * y[0]);
      dy[2] = rho / y[0];
      return GSL_SUCCESS;
    }
  };
  gsl_odeiv2_system sys{Sys::f, nullptr, 3, nullptr};
  gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-13, 1e-13);
  const double b0 = c.b0, b1 = -1 / (64 * b0 * b0), r0 = 1e-3;
  double rho = r0, y[3] = {b0 + b1 * r0 * r0, 2 * b1 * r0, r0 * r0 / (2 * b0)};
  ASSERT_EQ(gsl_odeiv2_driver_apply(d, &rho, 1.0, y), GSL_SUCCESS);
  gsl_odeiv2_driver_free(d);
  EXPECT_NEAR((1 - nu) * y[0] + y[1], 0.0, 1e-9);
  const double w0 = 0.5 * a * std::cbrt(q * a / (E * h)) * y[2];
  EXPECT_NEAR(c.centre_deflection, w0, 1e-7 * w0);
  // Hencky's coefficient for ν = 0.3 (Chien's correction, as tabulated by Fichter, NASA TP-3658):
  // w0 = 0.653 a (q a / E h)^{1/3}.
  EXPECT_NEAR(c.centre_deflection / (a * std::cbrt(q * a / (E * h))), 0.653, 1e-3);
  // The problem refuses loads outside the theory's range.
  EXPECT_THROW(problems().make("hencky", {{"pressure", "1000"}}), InputError);
}

TEST(Verification, ProblemParametersAreCheckedNotClamped) {
  EXPECT_THROW(problems().make("sdof", {{"damping_ratio", "1"}}), InputError);
  EXPECT_THROW(problems().make("catenary", {{"cut_length", "9"}}), InputError);
  EXPECT_THROW(problems().make("taut_string", {{"segmnts", "9"}}), InputError);
  EXPECT_THROW(problems().make("no_such_problem", {}), InputError);
  EXPECT_EQ(problems().make("pendulum", {{"length", "2.5"}})->describe().at("length"), "2.5");
}

}  // namespace
}  // namespace para
