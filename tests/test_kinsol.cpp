// KINSOL as a NonlinearSolver (docs/integrators.md §2.5): the same root as the in-house Newton,
// per-call statistics, and the error model (recoverable, fatal, exceptions).
#include <gtest/gtest.h>

#include <stdexcept>

#include "paired_cubics.hpp"
#include "para/solve/auto_solver.hpp"
#include "para/solve/klu_solver.hpp"
#include "para/solve/make_linear_solver.hpp"
#include "para/solve/newton.hpp"
#include "sundials/kinsol_solver.hpp"

namespace para {
namespace {

/// g_i(x) = x_i³ + x_i + 0.1 (x_{i−1} + x_{i+1}) − b_i with b from a chosen root x*.
class CubicChain final : public NonlinearSystem {
 public:
  enum class Fail { None, RecoverableAlways, FatalAfter, ThrowAfter };
  explicit CubicChain(int n, Fail f = Fail::None) : n_(n), fail_(f) {
    std::vector<ElementDofs> blocks;
    for (int i = 0; i + 1 < n; ++i) blocks.push_back({i, i + 1});
    pattern_ = SparsityPattern::from_elements(n, blocks);
    root_.resize(n);
    for (int i = 0; i < n; ++i) root_[i] = std::sin(0.7 * i) + 0.2;
    b_.resize(n);
    raw(root_, b_);
  }
  const SparsityPattern& pattern() const override { return pattern_; }
  Status eval(const Vec& x, Vec& g) override {
    ++evals_;
    if (fail_ == Fail::RecoverableAlways) return Status::Recoverable;
    if (fail_ == Fail::FatalAfter && evals_ > 2) return Status::Fatal;
    if (fail_ == Fail::ThrowAfter && evals_ > 2) throw std::runtime_error("eval exploded");
    g.resize(n_);
    raw(x, g);
    g -= b_;
    return Status::Ok;
  }
  Status eval_jacobian(const Vec& x, PatternMatrix& J) override {
    J.set_zero();
    auto v = J.values();
    for (int i = 0; i < n_; ++i) {
      v[pattern_.slot(i, i)] = 3 * x[i] * x[i] + 1;
      if (i > 0) v[pattern_.slot(i, i - 1)] = 0.1;
      if (i + 1 < n_) v[pattern_.slot(i, i + 1)] = 0.1;
    }
    return Status::Ok;
  }
  const Vec& root() const { return root_; }

 private:
  void raw(const Vec& x, Vec& g) const {
    for (int i = 0; i < n_; ++i)
      g[i] = x[i] * x[i] * x[i] + x[i] + 0.1 * ((i > 0 ? x[i - 1] : 0) + (i + 1 < n_ ? x[i + 1] : 0));
  }
  int n_;
  Fail fail_;
  SparsityPattern pattern_;
  Vec root_, b_;
  int evals_ = 0;
};

TEST(Kinsol, FindsTheKnownRootLikeTheInHouseNewton) {
  CubicChain sys(40);
  KinsolSolver kin({.residual_tol = 1e-12});
  NewtonSolver newton({.residual_tol = 1e-12, .increment_tol = 1e-12}, make_linear_solver("klu"));
  Vec xk = Vec::Constant(40, 0.5), xn = xk;
  const SolveReport rk = kin.solve(sys, xk);
  const SolveReport rn = newton.solve(sys, xn);
  ASSERT_EQ(rk.status, Status::Ok) << rk.note;
  ASSERT_EQ(rn.status, Status::Ok) << rn.note;
  EXPECT_LE((xk - sys.root()).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LE((xk - xn).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LE(std::abs(rk.iterations - rn.iterations), 2)
      << "kinsol " << rk.iterations << " newton " << rn.iterations;
  EXPECT_EQ(rk.factorizations, rk.jacobian_evals);  // full Newton: one factorization per Jacobian
  // A second solve from the answer reports its own (small) counts: counters are per call.
  const SolveReport again = kin.solve(sys, xk);
  EXPECT_EQ(again.status, Status::Ok);
  EXPECT_LE(again.iterations, 1);
}

TEST(Kinsol, RebindsWhenItsSystemsPatternObjectIsAssignedAnotherStructure) {
  // KINSOL copies the structure into its own sparse matrix when it binds: a pattern object that
  // keeps its address and buffers but is assigned another structure must be bound again (its
  // identity tells), or the recoupled system would be solved with the old structure's Jacobian.
  KinsolSolver kin({.residual_tol = 1e-12});
  const SolveReport r = test::solve_before_and_after_recoupling(kin, 1e-10);
  EXPECT_LE(r.iterations, 12);  // Newton's rate on the right Jacobian, not a crawl on a wrong one
}

TEST(Kinsol, RecoverableEvaluationIsRecoverable) {
  CubicChain sys(5, CubicChain::Fail::RecoverableAlways);
  KinsolSolver kin({});
  Vec x = Vec::Constant(5, 0.5);
  const SolveReport r = kin.solve(sys, x);
  EXPECT_EQ(r.status, Status::Recoverable);
  EXPECT_FALSE(r.note.empty());
}

TEST(Kinsol, FatalEvaluationIsFatal) {
  CubicChain sys(5, CubicChain::Fail::FatalAfter);
  KinsolSolver kin({});
  Vec x = Vec::Constant(5, 3.0);
  EXPECT_EQ(kin.solve(sys, x).status, Status::Fatal);
}

TEST(Kinsol, ExceptionInACallbackReachesTheCaller) {
  CubicChain sys(5, CubicChain::Fail::ThrowAfter);
  KinsolSolver kin({});
  Vec x = Vec::Constant(5, 3.0);
  EXPECT_THROW(kin.solve(sys, x), std::runtime_error);
}

TEST(Kinsol, TooFewIterationsIsNotSuccess) {
  CubicChain sys(10);
  KinsolSolver kin({.max_iters = 1, .residual_tol = 1e-12});
  Vec x = Vec::Constant(10, 4.0);
  const SolveReport r = kin.solve(sys, x);
  EXPECT_EQ(r.status, Status::Recoverable);
  EXPECT_NE(r.note.find("KIN_MAXITER_REACHED"), std::string::npos) << r.note;
}

TEST(Kinsol, RejectsBadOptions) {
  EXPECT_THROW(KinsolSolver({.max_iters = 0}), InputError);
  EXPECT_THROW(KinsolSolver({.residual_tol = 0}), InputError);
}

}  // namespace
}  // namespace para

#include "demo_scene.hpp"
#include "para/fe/structural_model.hpp"
#include "register.hpp"

namespace para {
namespace {

/// One implicit step of `name` on a nonlinear cable–membrane model (pressure, drag, slack lines)
/// with the in-house Newton and with KINSOL: the same step solution to 1e-10 relative.
void expect_kinsol_matches_newton(const std::string& name) {
  const StructuralModel m(demo_scene({.cells = 4, .pressure = 50.0}));
  auto run_step = [&](const std::string& nonlinear, StepResult& res) {
    auto integ = integrators().make(name, {{"nonlinear", nonlinear},
                                           {"residual_tol", "1e-11"},
                                           {"increment_tol", "1e-11"},
                                           {"max_iters", "40"}});
    State s;
    s.u = Vec::Zero(m.n_dofs());
    s.v = Vec::Zero(m.n_dofs());
    EXPECT_EQ(integ->init(m, s), Status::Ok);
    res = integ->step(s, 0.02);
    EXPECT_EQ(res.status, Status::Ok) << nonlinear << ": " << res.note;
    return s;
  };
  StepResult rn, rk;
  const State sn = run_step("newton", rn), sk = run_step("kinsol", rk);
  const double scale = sn.u.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e-4);
  EXPECT_LE((sk.u - sn.u).cwiseAbs().maxCoeff(), 1e-10 * scale) << name;
  EXPECT_LE((sk.v - sn.v).cwiseAbs().maxCoeff(), 1e-10 * sn.v.cwiseAbs().maxCoeff()) << name;
  EXPECT_LE(std::abs(rk.stats.newton_iters - rn.stats.newton_iters), 2)
      << name << ": kinsol " << rk.stats.newton_iters << ", newton " << rn.stats.newton_iters;
}

TEST(Kinsol, NewmarkStepAgreesWithInHouseNewton) {
  expect_kinsol_matches_newton("newmark");
}
TEST(Kinsol, GeneralizedAlphaStepAgreesWithInHouseNewton) {
  expect_kinsol_matches_newton("generalized_alpha");
}

TEST(Kinsol, ModifiedNewtonFactorsLessAndReachesTheSameStep) {
  const StructuralModel m(demo_scene({.cells = 4, .pressure = 50.0}));
  auto step_with = [&](const char* modified, StepResult& r) {
    auto integ = integrators().make("newmark", {{"nonlinear", "kinsol"},
                                                {"modified_newton", modified},
                                                {"residual_tol", "1e-11"},
                                                {"max_iters", "60"}});
    State s{0.0, Vec::Zero(m.n_dofs()), Vec::Zero(m.n_dofs()), Vec()};
    EXPECT_EQ(integ->init(m, s), Status::Ok);
    r = integ->step(s, 0.002);
    EXPECT_EQ(r.status, Status::Ok) << r.note;
    return s;
  };
  StepResult full, modified;
  const State a = step_with("false", full), b = step_with("true", modified);
  // Both stop on the scaled residual test (1e-11): the steps agree to that level, not to round-off.
  // (At Δt = 0.02 s on this pressure-loaded canopy modified Newton diverges where full Newton
  // converges in 5 iterations: it is an option, not the default.)
  EXPECT_LE((a.u - b.u).cwiseAbs().maxCoeff(), 1e-6 * a.u.cwiseAbs().maxCoeff());
  EXPECT_LT(modified.stats.factorizations, modified.stats.newton_iters);
  EXPECT_EQ(full.stats.factorizations, full.stats.newton_iters);
  EXPECT_THROW(integrators().make("newmark", {{"modified_newton", "true"}}), InputError);
}

TEST(Kinsol, OnlyWithKlu) {
  EXPECT_THROW(integrators().make("newmark", {{"nonlinear", "kinsol"}, {"linear_solver", "symmetric"}}),
               InputError);
}

TEST(Kinsol, IncrementEstimateIsTheInHouseNewtonsOnly) {
  try {
    integrators().make("newmark", {{"nonlinear", "kinsol"}, {"increment_estimate", "true"}});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("increment_estimate applies to nonlinear=newton"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(integrators().make("newmark", {{"increment_estimate", "true"}}));
}

/// The InputError a Newmark integrator with parameters p throws, or "no error".
std::string newmark_error(const ParamSet& p) {
  try {
    integrators().make("newmark", p);
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

TEST(Kinsol, KluScalingIsTheInHouseNewtonsKlusOnly) {
  const auto message = newmark_error;
  EXPECT_NE(message({{"nonlinear", "kinsol"}, {"klu_scaling", "none"}})
                .find("klu_scaling applies to nonlinear=newton"),
            std::string::npos);
  EXPECT_NE(
      message({{"linear_solver", "umfpack"}, {"klu_scaling", "sum"}})
          .find("klu_scaling = sum applies to linear_solver = klu or auto only (linear_solver = umfpack;"),
      std::string::npos);
  EXPECT_NE(message({{"klu_scaling", "rows"}}).find("klu_scaling"), std::string::npos);
  for (const char* ls : {"klu", "auto"})
    for (const char* scaling : {"none", "sum", "max"})
      EXPECT_EQ(message({{"linear_solver", ls}, {"klu_scaling", scaling}}), "no error")
          << ls << " " << scaling;
  EXPECT_EQ(message({{"nonlinear", "kinsol"}, {"klu_scaling", "max"}}), "no error");
  // The setting reaches the KLU that factors: make_linear_solver passes it to KLU and to auto's KLU.
  const auto klu = make_linear_solver("klu", {.scale = 0});
  EXPECT_EQ(dynamic_cast<const KluSolver&>(*klu).options().scale, 0);
  const auto automatic = make_linear_solver("auto", {.scale = 1});
  EXPECT_EQ(dynamic_cast<const AutoLinearSolver&>(*automatic).options().klu.scale, 1);
  EXPECT_EQ(dynamic_cast<const KluSolver&>(*make_linear_solver("klu")).options().scale, 2);
}

TEST(Kinsol, TheJacobianLagIsTheInHouseNewtonsOnlyAndGmresNeedsIt) {
  const auto message = newmark_error;
  EXPECT_NE(message({{"nonlinear", "kinsol"}, {"jacobian_lag", "5"}}).find("apply to nonlinear=newton only"),
            std::string::npos);
  EXPECT_NE(message({{"lag_gmres", "true"}}).find("lag_gmres needs jacobian_lag > 0"), std::string::npos);
  EXPECT_NE(message({{"jacobian_lag", "5"}, {"lag_gmres_iters", "4"}}).find("apply to lag_gmres = true only"),
            std::string::npos);
  EXPECT_NE(
      message({{"jacobian_lag", "5"}, {"lag_gmres", "true"}, {"lag_gmres_tol", "1"}}).find("lag_gmres_tol"),
      std::string::npos);
  EXPECT_EQ(message({{"jacobian_lag", "5"}, {"lag_gmres", "true"}, {"lag_gmres_iters", "4"}}), "no error");
  EXPECT_NE(message({{"jacobian_lag", "5"}, {"lag_gmres", "true"}, {"linear_solver", "iterative"}})
                .find("factorizing linear_solver"),
            std::string::npos);
  EXPECT_NE(message({{"jacobian_lag", "5"}, {"lag_gmres", "true"}, {"increment_estimate", "true"}})
                .find("increment_estimate cannot be combined"),
            std::string::npos);
  try {
    integrators().make("energy_momentum", {{"jacobian_lag", "5"}});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no effect on the energy-momentum step"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace para

#include "delegating_model.hpp"
#include "para/linear_model.hpp"
#include "para/run.hpp"

namespace para {
namespace {

/// A linear oscillator whose residual is Recoverable once, at the first evaluation past t_fail.
class OnceRecoverable final : public test::DelegatingModel {
 public:
  OnceRecoverable(const Model& inner, double t_fail) : DelegatingModel(inner), t_fail_(t_fail) {}
  Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const override {
    const Status s = inner_.residual(t, u, v, a, r);
    if (t > t_fail_ && !fired_) {
      fired_ = true;
      return Status::Recoverable;
    }
    return s;
  }
  bool fired() const { return fired_; }

 private:
  double t_fail_;
  mutable bool fired_ = false;
};

TEST(Kinsol, RecoverableOnceMakesTheRunLoopCutBackAndSucceed) {
  MatX M(1, 1), K(1, 1);
  M << 1.0;
  K << 4 * M_PI * M_PI;
  const LinearModel inner(M, MatX(), K);
  const OnceRecoverable m(inner, 0.25);
  auto integ = integrators().make("newmark", {{"nonlinear", "kinsol"}});
  State s;
  s.u = Vec::Constant(1, 1.0);
  s.v = Vec::Zero(1);
  ASSERT_EQ(integ->init(m, s), Status::Ok);
  RunControl c;
  c.t_end = 1.0;
  c.dt = 0.01;
  const RunSummary sum = run(m, *integ, s, c);
  EXPECT_TRUE(m.fired());
  ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
  EXPECT_EQ(sum.rejected, 1);
  EXPECT_NEAR(s.u[0], std::cos(2 * M_PI * 1.0), 2e-3);  // trapezoidal phase error at 100 steps/period
}

}  // namespace
}  // namespace para
