// NewtonSolver on small nonlinear systems with known roots: convergence and its rate, the line
// search, modified Newton, the failure reports, and the three linear solvers inside it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "paired_cubics.hpp"
#include "para/solve/iterative_solver.hpp"
#include "para/solve/klu_solver.hpp"
#include "para/solve/make_linear_solver.hpp"
#include "para/solve/newton.hpp"
#include "para/solve/symmetric_solver.hpp"

namespace para {
namespace {

/// g_i(x) = x_i³ + x_i + k (2 x_i − x_{i−1} − x_{i+1}) − b_i (x_0 = x_{n+1} = 0): a nonlinear
/// spring chain, symmetric positive definite Jacobian diag(3x² + 1) + k·tridiag(−1, 2, −1).
/// b is built from a chosen root x*, so the root is known exactly. Can be told to fail an
/// evaluation (eval number `fail_at`, counted from 1) with `fail_status`.
class CubicChain final : public NonlinearSystem {
 public:
  CubicChain(int n, double k) : n_(n), k_(k), root_(n), b_(n) {
    std::vector<ElementDofs> springs;
    for (int i = 0; i + 1 < n; ++i) springs.push_back({i, i + 1});
    pattern_ = SparsityPattern::from_elements(n, springs);
    for (int i = 0; i < n; ++i) root_[i] = 1.0 + 0.5 * std::sin(0.7 * i);
    b_.setZero();
    raw(root_, b_);
  }
  const SparsityPattern& pattern() const override { return pattern_; }
  Status eval(const Vec& x, Vec& g) override {
    if (++evals_ == fail_at) return fail_status;
    g.resize(n_);
    raw(x, g);
    g -= b_;
    return Status::Ok;
  }
  Status eval_jacobian(const Vec& x, PatternMatrix& J) override {
    if (jacobian_fail) return Status::Recoverable;
    J.set_zero();
    auto v = J.values();
    for (int i = 0; i < n_; ++i) {
      v[pattern_.slot(i, i)] = 3 * x[i] * x[i] + 1 + 2 * k_;
      if (i > 0) v[pattern_.slot(i, i - 1)] = -k_;
      if (i + 1 < n_) v[pattern_.slot(i, i + 1)] = -k_;
    }
    return Status::Ok;
  }
  const Vec& root() const { return root_; }
  double jacobian_signature() const override { return signature; }
  /// Moves the root to `r` (b rebuilt so that g(r) = 0 exactly up to round-off).
  void set_root(const Vec& r) {
    root_ = r;
    b_.setZero();
    raw(root_, b_);
  }
  int fail_at = -1;
  Status fail_status = Status::Recoverable;
  bool jacobian_fail = false;
  double signature = std::numeric_limits<double>::quiet_NaN();  ///< NaN: J never kept

 private:
  void raw(const Vec& x, Vec& g) const {
    for (int i = 0; i < n_; ++i) {
      const double left = i > 0 ? x[i - 1] : 0.0, right = i + 1 < n_ ? x[i + 1] : 0.0;
      g[i] = x[i] * x[i] * x[i] + x[i] + k_ * (2 * x[i] - left - right);
    }
  }
  int n_;
  double k_;
  SparsityPattern pattern_;
  Vec root_, b_;
  int evals_ = 0;
};

/// g(x) = atan(x) − c, root tan(c). From |x0 − root| large enough, plain Newton overshoots
/// further each step (for c = 0 it diverges from |x0| > 1.3917452).
class Atan final : public NonlinearSystem {
 public:
  explicit Atan(double c = 0.0) : c_(c), pattern_(SparsityPattern::from_elements(1, {{0}})) {}
  const SparsityPattern& pattern() const override { return pattern_; }
  Status eval(const Vec& x, Vec& g) override {
    g.resize(1);
    g[0] = std::atan(x[0]) - c_;
    return Status::Ok;
  }
  Status eval_jacobian(const Vec& x, PatternMatrix& J) override {
    J.values()[0] = 1.0 / (1.0 + x[0] * x[0]);
    return Status::Ok;
  }

 private:
  double c_;
  SparsityPattern pattern_;
};

/// g(x) = ε (x − 1) with a tiny ε: the residual is below tolerance everywhere near the start,
/// but only x = 1 is the root. A residual-only test would stop at x0.
class TinyLinear final : public NonlinearSystem {
 public:
  const SparsityPattern& pattern() const override { return pattern_; }
  Status eval(const Vec& x, Vec& g) override {
    g.resize(1);
    g[0] = 1e-12 * (x[0] - 1.0);
    return Status::Ok;
  }
  Status eval_jacobian(const Vec&, PatternMatrix& J) override {
    J.values()[0] = 1e-12;
    return Status::Ok;
  }

 private:
  SparsityPattern pattern_ = SparsityPattern::from_elements(1, {{0}});
};

NewtonSolver make_newton(NewtonOptions o = {}, std::string_view linear = "klu") {
  return NewtonSolver(o, make_linear_solver(linear));
}

TEST(Newton, RebindsWhenItsSystemsPatternObjectIsAssignedAnotherStructure) {
  // The pattern object keeps its address and its arrays their buffers: only its identity says
  // the structure changed. Newton analyzes again and solves the recoupled system.
  auto newton = make_newton();
  test::solve_before_and_after_recoupling(newton, 1e-12);
}

TEST(Newton, ConvergesQuadraticallyToTheKnownRoot) {
  CubicChain sys(40, 2.0);
  auto newton = make_newton();
  Vec x = Vec::Zero(40);
  const SolveReport r = newton.solve(sys, x);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_LT((x - sys.root()).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_TRUE(r.note.empty());
  ASSERT_EQ(static_cast<int>(r.residual_history.size()), r.iterations + 1);
  EXPECT_LE(r.residual_history.back(), 1e-8);
  EXPECT_DOUBLE_EQ(r.residual_norm, r.residual_history.back());
  // Quadratic convergence: ‖g_{k+1}‖ ≤ C ‖g_k‖² on the iterations in the asymptotic range and above
  // round-off, with C ≲ |g''| / (2|g'|²) ≲ 1 here, and at least two such iterations (a linear rate
  // ρ passes only if ρ ≤ ‖g_k‖, about 1e-5 on the last pair).
  int checked = 0;
  for (std::size_t k = 0; k + 1 < r.residual_history.size(); ++k) {
    const double gk = r.residual_history[k], gk1 = r.residual_history[k + 1];
    if (gk > 1e-1 || gk1 < 1e-13) continue;
    EXPECT_LE(gk1, 1.0 * gk * gk) << "iteration " << k + 1;
    ++checked;
  }
  EXPECT_GE(checked, 2);
  EXPECT_EQ(r.residual_evals, r.iterations + 1);
  EXPECT_EQ(r.jacobian_evals, r.iterations);
  EXPECT_EQ(r.factorizations, r.iterations);
  EXPECT_EQ(r.linear_iters, 0);  // a direct solver
  EXPECT_GT(r.t_assembly, 0.0);
  EXPECT_GT(r.t_factor, 0.0);
  EXPECT_GT(r.t_solve, 0.0);
}

TEST(Newton, LineSearchConvergesWherePlainNewtonDiverges) {
  Atan sys;
  Vec x(1);
  x[0] = 2.0;
  auto plain = make_newton();
  const SolveReport r0 = plain.solve(sys, x);
  EXPECT_EQ(r0.status, Status::Recoverable);
  EXPECT_FALSE(r0.note.empty());
  EXPECT_GT(std::abs(x[0]), 1e3);  // it ran away from the root

  x[0] = 2.0;
  auto damped = make_newton({.line_search = true});
  const SolveReport r1 = damped.solve(sys, x);
  ASSERT_EQ(r1.status, Status::Ok) << r1.note;
  EXPECT_LT(std::abs(x[0]), 1e-10);
  EXPECT_GT(r1.residual_evals, r1.iterations + 1);  // it did backtrack
}

TEST(Newton, LineSearchThatCannotDecreaseIsRecoverable) {
  Atan sys;
  Vec x(1);
  x[0] = 2.0;
  auto damped = make_newton({.line_search = true, .max_backtracks = 0});  // full steps only
  const SolveReport r = damped.solve(sys, x);
  EXPECT_EQ(r.status, Status::Recoverable);
  EXPECT_NE(r.note.find("line search"), std::string::npos) << r.note;
}

TEST(Newton, UnconvergedSolveIsRecoverableWithANote) {
  CubicChain sys(40, 2.0);
  auto newton = make_newton({.max_iters = 2});
  Vec x = Vec::Constant(40, 30.0);
  const SolveReport r = newton.solve(sys, x);
  EXPECT_EQ(r.status, Status::Recoverable);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_EQ(r.residual_history.size(), 3u);
  EXPECT_NE(r.note.find("no convergence in 2 iterations"), std::string::npos) << r.note;
  EXPECT_GT(r.residual_norm, 1e-8);
}

TEST(Newton, ConvergenceNeedsBothTheResidualAndTheIncrement) {
  TinyLinear sys;
  auto newton = make_newton();
  Vec x = Vec::Zero(1);
  const SolveReport r = newton.solve(sys, x);  // ‖g(x0)‖ = 1e-12 is already below residual_tol
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_NEAR(x[0], 1.0, 1e-10);
  EXPECT_EQ(r.iterations, 2);  // the step to x = 1, then a zero step that confirms it
  EXPECT_LE(r.increment_norm, 1e-10);
}

TEST(Newton, IncrementEstimateSavesTheConfirmingFactorization) {
  {
    TinyLinear sys;  // linear: the estimate with the factors at hand is exactly the next step, 0
    auto newton = make_newton({.increment_estimate = true});
    Vec x = Vec::Zero(1);
    const SolveReport r = newton.solve(sys, x);
    ASSERT_EQ(r.status, Status::Ok) << r.note;
    EXPECT_NEAR(x[0], 1.0, 1e-10);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_EQ(r.factorizations, 1);
    EXPECT_LE(r.increment_norm, 1e-10);
  }
  CubicChain full_sys(40, 2.0), est_sys(40, 2.0);
  auto full = make_newton();
  auto est = make_newton({.increment_estimate = true});
  Vec xf = Vec::Zero(40), xe = Vec::Zero(40);
  const SolveReport rf = full.solve(full_sys, xf);
  const SolveReport re = est.solve(est_sys, xe);
  ASSERT_EQ(rf.status, Status::Ok) << rf.note;
  ASSERT_EQ(re.status, Status::Ok) << re.note;
  // Quadratic convergence: the full solve's last step only confirms; the estimate replaces it.
  EXPECT_EQ(re.iterations, rf.iterations - 1);
  EXPECT_EQ(re.factorizations, re.iterations);
  EXPECT_LE(re.increment_norm, 1e-10 * est_sys.x_scale());
  // The accepted point x_{k+1} − δ is as close to the root as the confirmed one.
  EXPECT_LT((xe - est_sys.root()).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(Newton, RateTestEndsWhenTheRateBoundsTheErrorLeft) {
  // Within a solve: the rate test accepts x_{k+1} once ρ/(1 − ρ)‖Δx_k‖ ≤ tol, which saves the
  // confirming iteration, and the accepted point is within that bound of the root. (tol = 1e-8:
  // from 0 the chain's increments fall 1e-2, 1e-6, 1e-12, so the estimate after the 1e-6 step,
  // 1e-4 · 1e-6, passes 1e-8 where the increment itself does not.)
  CubicChain plain_sys(40, 2.0), rate_sys(40, 2.0);
  constexpr double tol = 1e-8;
  auto plain = make_newton({.increment_tol = tol, .rate_test = false});
  auto rate = make_newton({.increment_tol = tol, .rate_test = true});
  Vec xp = Vec::Zero(40), xr = Vec::Zero(40);
  const SolveReport rp = plain.solve(plain_sys, xp);
  const SolveReport rr = rate.solve(rate_sys, xr);
  ASSERT_EQ(rp.status, Status::Ok) << rp.note;
  ASSERT_EQ(rr.status, Status::Ok) << rr.note;
  EXPECT_EQ(rr.iterations, rp.iterations - 1);
  EXPECT_GT(rr.increment_norm, tol);  // the last increment alone would not have passed
  EXPECT_LT((xr - rate_sys.root()).lpNorm<Eigen::Infinity>(), tol);

  // Across solves of the same system: the first iteration's rate is predicted from the last
  // solve's quadratic constant C (≈ 1e2 here). A root moved by 1e-6 gives ‖Δx_1‖ ≈ 1e-6 and a
  // predicted error C·1e-12 below 1e-8: one factorization, and the point is that close to the root.
  Vec moved = rate_sys.root();
  for (int i = 0; i < moved.size(); ++i) moved[i] += 1e-6 * std::cos(1.3 * i);
  rate_sys.set_root(moved);
  const SolveReport r1 = rate.solve(rate_sys, xr);
  ASSERT_EQ(r1.status, Status::Ok) << r1.note;
  EXPECT_EQ(r1.iterations, 1);
  EXPECT_LT((xr - moved).lpNorm<Eigen::Infinity>(), tol);
  plain_sys.set_root(moved);
  const SolveReport p1 = plain.solve(plain_sys, xp);  // the increment test needs a second one
  EXPECT_EQ(p1.iterations, 2);

  // A root moved by 1e-3: the predicted error C·1e-6 is above the tolerance; no shortcut.
  for (int i = 0; i < moved.size(); ++i) moved[i] += 1e-3 * std::sin(0.9 * i);
  rate_sys.set_root(moved);
  const SolveReport r2 = rate.solve(rate_sys, xr);
  ASSERT_EQ(r2.status, Status::Ok) << r2.note;
  EXPECT_GE(r2.iterations, 2);
  EXPECT_LT((xr - moved).lpNorm<Eigen::Infinity>(), tol);

  // Another system object (here: a fresh chain with the same root) starts without a carried C.
  CubicChain other(40, 2.0);
  other.set_root(moved);
  for (int i = 0; i < moved.size(); ++i) moved[i] += 1e-6 * std::cos(1.7 * i);
  other.set_root(moved);
  const SolveReport r3 = rate.solve(other, xr);
  ASSERT_EQ(r3.status, Status::Ok) << r3.note;
  EXPECT_EQ(r3.iterations, 2);

  // A failed solve forgets C too.
  rate_sys.set_root(moved);
  rate_sys.jacobian_fail = true;
  Vec xf = xr;
  EXPECT_EQ(rate.solve(rate_sys, xf).status, Status::Recoverable);
  rate_sys.jacobian_fail = false;
  for (int i = 0; i < moved.size(); ++i) moved[i] += 1e-6 * std::cos(0.4 * i);
  rate_sys.set_root(moved);
  const SolveReport r4 = rate.solve(rate_sys, xr);
  ASSERT_EQ(r4.status, Status::Ok) << r4.note;
  EXPECT_EQ(r4.iterations, 2);
}

/// g(x) = k (x − target) on x > 0 (Recoverable at x ≤ 0, as an inverted element), J = k, one
/// signature: a solve after k changed starts on factors of the old k.
class Ray final : public NonlinearSystem {
 public:
  double k = 1, target = 1;
  const SparsityPattern& pattern() const override { return pattern_; }
  Status eval(const Vec& x, Vec& g) override {
    g.resize(1);
    if (!(x[0] > 0)) return Status::Recoverable;
    g[0] = k * (x[0] - target);
    return Status::Ok;
  }
  Status eval_jacobian(const Vec&, PatternMatrix& J) override {
    J.values()[0] = k;
    return Status::Ok;
  }
  double jacobian_signature() const override { return 1.0; }

 private:
  SparsityPattern pattern_ = SparsityPattern::from_elements(1, {{0}});
};

TEST(Newton, JacobianLagRetriesAFailureOnKeptFactorsWithFreshOnes) {
  Ray sys;
  auto lag = make_newton({.jacobian_lag = 5});
  Vec x = Vec::Constant(1, 0.5);
  ASSERT_EQ(lag.solve(sys, x).status, Status::Ok);  // factors J = 1, kept
  ASSERT_NEAR(x[0], 1.0, 1e-12);
  // Now J = 4 and the root at 2: the kept J = 1 steps from 1 to 5 (g = −4), then to −7 (g = 12),
  // where the residual is Recoverable; from the same guess with J = 4 it is one step.
  sys.k = 4;
  sys.target = 2;
  x[0] = 1.0;
  const SolveReport r = lag.solve(sys, x);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_NEAR(x[0], 2.0, 1e-12);
  // The failed attempt factored nothing (two steps on the kept J); the retry factors J = 4 at
  // x = 1 and once more for the confirming iteration (the failure dropped the rate test's C).
  EXPECT_EQ(r.factorizations, 2);
  // Both attempts counted: 1 (the second step ended in an unevaluable residual) + 2.
  EXPECT_EQ(r.iterations, 3);
  ASSERT_GE(r.residual_history.size(), 3u);
  EXPECT_EQ(r.residual_history[0], 4.0);   // |g(1)| for the first attempt ...
  EXPECT_EQ(r.residual_history[1], 12.0);  // |g(5)| after its first step on J = 1 ...
  EXPECT_EQ(r.residual_history[2], 4.0);   // ... and |g(1)| again: the retry starts from the same guess
  // A failure that started on fresh factors is not retried: one attempt, one evaluation.
  Ray plain;
  auto fresh = make_newton({.jacobian_lag = 5});
  Vec y = Vec::Constant(1, -1.0);
  const SolveReport f = fresh.solve(plain, y);
  EXPECT_EQ(f.status, Status::Recoverable);
  EXPECT_EQ(f.residual_evals, 1);
  EXPECT_EQ(f.note.find("with fresh factors"), std::string::npos) << f.note;
}

TEST(Newton, JacobianLagCarriesTheLastConvergedSolvesState) {
  Ray sys;
  auto lag = make_newton({.jacobian_lag = 5});
  Vec x = Vec::Constant(1, 0.5);
  ASSERT_EQ(lag.solve(sys, x).status, Status::Ok);
  const std::vector<double> kept = lag.save_state();
  ASSERT_EQ(kept.size(), 4u);  // C, signature, solves since, the 1 × 1 J
  EXPECT_EQ(kept[1], 1.0);
  EXPECT_EQ(kept[3], 1.0);
  // A cancelled solve — not retried — leaves the carried state as the last converged one left it.
  lag.set_cancel([] { return true; });
  sys.k = 4;
  x[0] = 1.0;
  const SolveReport c = lag.solve(sys, x);
  EXPECT_EQ(c.status, Status::Recoverable);
  EXPECT_NE(c.note.find("cancelled"), std::string::npos) << c.note;
  EXPECT_EQ(c.note.find("with fresh factors"), std::string::npos) << c.note;
  EXPECT_EQ(lag.save_state(), kept);
  // A continuation carries it before its first solve too, and then solves as a run that was
  // never interrupted: the same iterations to the same bits.
  auto cont = make_newton({.jacobian_lag = 5});
  cont.load_state(kept);
  EXPECT_EQ(cont.save_state(), kept);
  Ray uninterrupted_sys;
  auto uninterrupted = make_newton({.jacobian_lag = 5});
  Vec xu = Vec::Constant(1, 0.5);
  ASSERT_EQ(uninterrupted.solve(uninterrupted_sys, xu).status, Status::Ok);
  ASSERT_EQ(uninterrupted.save_state(), kept);
  uninterrupted_sys.k = 4;
  uninterrupted_sys.target = 2;
  Ray continued_sys = uninterrupted_sys;
  xu[0] = 1.0;
  Vec xc = xu;
  const SolveReport ru = uninterrupted.solve(uninterrupted_sys, xu), rc = cont.solve(continued_sys, xc);
  ASSERT_EQ(ru.status, Status::Ok) << ru.note;
  ASSERT_EQ(rc.status, Status::Ok) << rc.note;
  EXPECT_EQ(xu, xc);
  EXPECT_EQ(ru.iterations, rc.iterations);
  EXPECT_EQ(ru.factorizations, rc.factorizations);
  EXPECT_EQ(ru.residual_history, rc.residual_history);
  EXPECT_GE(ru.iterations, 3);  // it did start on the kept J = 1 (and retried)
  // Malformed states are refused, naming what.
  auto fresh = make_newton({.jacobian_lag = 5});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fresh.load_state({1.0, nan, 0, 1}), InputError);
  EXPECT_THROW(fresh.load_state({1.0, 1.0, 5, 1}), InputError);  // solves ≥ jacobian_lag
  EXPECT_THROW(fresh.load_state({1.0, 1.0, 0}), InputError);
  EXPECT_THROW(lag.load_state({1.0, 1.0, 0, 1, 2}), InputError);  // 2 values, the pattern 1 nonzero
}

TEST(Newton, JacobianLagKeepsTheFactorsWhileTheyContractAndTheSignatureHolds) {
  CubicChain sys(40, 2.0);
  sys.signature = 1.0;
  auto lag = make_newton({.jacobian_lag = 3});
  Vec x = Vec::Zero(40);
  const SolveReport r0 = lag.solve(sys, x);
  ASSERT_EQ(r0.status, Status::Ok) << r0.note;
  EXPECT_EQ(r0.factorizations, r0.iterations);  // nothing to keep yet: full Newton
  Vec root = sys.root();
  auto move = [&](double by, double w) {
    for (int i = 0; i < root.size(); ++i) root[i] += by * std::cos(w * i);
    sys.set_root(root);
  };
  // Small moves: the kept factors (J at the last iterate of the solve before) contract fast
  // enough; no factorization, more (cheap) iterations, the same root to the tolerance.
  for (int k = 1; k <= 3; ++k) {
    move(1e-4, 0.3 * k);
    const SolveReport r = lag.solve(sys, x);
    ASSERT_EQ(r.status, Status::Ok) << r.note;
    EXPECT_EQ(r.factorizations, 0) << "solve " << k;
    EXPECT_GE(r.iterations, 2) << "solve " << k;  // linear convergence: never accepted at once
    EXPECT_LT((x - root).lpNorm<Eigen::Infinity>(), 1e-9) << "solve " << k;
  }
  // At most jacobian_lag = 3 solves on one factorization: the fourth factors.
  move(1e-4, 1.3);
  SolveReport r = lag.solve(sys, x);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_GE(r.factorizations, 1);
  // A changed signature (another step size) factors at once.
  move(1e-4, 1.7);
  sys.signature = 2.0;
  r = lag.solve(sys, x);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_GE(r.factorizations, 1);
  // A large move: the old factors contract too slowly (or too long) and the solve refactors
  // mid-way, then converges quadratically.
  move(1e-4, 2.1);
  r = lag.solve(sys, x);  // on the fresh factors of the last solve: none
  EXPECT_EQ(r.factorizations, 0);
  move(0.3, 0.5);
  r = lag.solve(sys, x);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_GE(r.factorizations, 1);
  EXPECT_LT(r.factorizations, r.iterations);
  EXPECT_LT((x - root).lpNorm<Eigen::Infinity>(), 1e-9);
  // No signature (NaN, the default): every solve factors.
  CubicChain plain(40, 2.0);
  Vec y = Vec::Zero(40);
  ASSERT_EQ(lag.solve(plain, y).status, Status::Ok);
  const Vec moved = plain.root() + Vec::Constant(40, 1e-4);
  plain.set_root(moved);
  const SolveReport rp = lag.solve(plain, y);
  EXPECT_EQ(rp.factorizations, rp.iterations);
}

/// Forwards to a CubicChain and counts which evaluations Newton asks for.
class CountingChain final : public NonlinearSystem {
 public:
  explicit CountingChain(CubicChain& c) : c_(c) {}
  const SparsityPattern& pattern() const override { return c_.pattern(); }
  Status eval(const Vec& x, Vec& g) override {
    ++evals;
    return c_.eval(x, g);
  }
  Status eval_jacobian(const Vec& x, PatternMatrix& J) override {
    ++jacobians;
    return c_.eval_jacobian(x, J);
  }
  EvalStatus eval_with_jacobian(const Vec& x, Vec& g, PatternMatrix& J) override {
    ++both;
    return NonlinearSystem::eval_with_jacobian(x, g, J);  // counts one of each too
  }
  double jacobian_signature() const override { return c_.jacobian_signature(); }
  int evals = 0, jacobians = 0, both = 0;

 private:
  CubicChain& c_;
};

TEST(Newton, AsksForTheResidualAndJacobianTogetherWhenItNeedsBoth) {
  CubicChain chain(40, 2.0);
  chain.signature = 1.0;
  CountingChain sys(chain);
  // Full Newton: g(x₀) and J(x₀) in one request, and g(x_k) with J(x_k) in one request after
  // every iteration whose increment cannot pass the increment test (the next one needs J(x_k));
  // g alone only where the solve may end, here the last iterate.
  auto full = make_newton();
  const Vec x0 = 0.7 * chain.root();
  Vec x = x0;
  const SolveReport r = full.solve(sys, x);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  ASSERT_GE(r.iterations, 4);
  EXPECT_EQ(sys.both, r.iterations);
  EXPECT_EQ(sys.jacobians, r.jacobian_evals);  // the ones inside `both` included
  EXPECT_EQ(sys.evals, r.residual_evals);
  EXPECT_EQ(sys.evals - sys.both, 1);  // g alone: the last iterate's
  EXPECT_EQ(r.jacobian_evals, r.iterations);
  // The same iterates as separate requests give: the line search asks for g alone at every
  // trial point, and takes the full step here at every iteration.
  CountingChain separate_sys(chain);
  auto separate = make_newton({.line_search = true});
  Vec xs = x0;
  const SolveReport rs = separate.solve(separate_sys, xs);
  ASSERT_EQ(rs.status, Status::Ok) << rs.note;
  EXPECT_EQ(rs.residual_evals, rs.iterations + 1);  // no backtracking
  EXPECT_EQ(separate_sys.both, 1);
  EXPECT_EQ(rs.iterations, r.iterations);
  EXPECT_EQ(rs.residual_history, r.residual_history);
  EXPECT_EQ(xs, x);
  // An iteration whose increment passes while its residual does not asks for g alone, and the
  // next one assembles J afresh: again the iterates of separate requests.
  const NewtonOptions loose{.residual_tol = 1e-8, .increment_tol = 1e-3, .rate_test = false};
  CountingChain sys_loose(chain), separate_loose(chain);
  auto fused = make_newton(loose);
  auto apart =
      make_newton({.residual_tol = 1e-8, .increment_tol = 1e-3, .line_search = true, .rate_test = false});
  Vec xl = x0, xa = x0;
  const SolveReport rloose = fused.solve(sys_loose, xl), ra = apart.solve(separate_loose, xa);
  ASSERT_EQ(rloose.status, Status::Ok) << rloose.note;
  ASSERT_EQ(ra.status, Status::Ok) << ra.note;
  EXPECT_GE(sys_loose.evals - sys_loose.both, 2);  // g alone before the last iterate too
  EXPECT_EQ(sys_loose.jacobians, rloose.iterations);
  EXPECT_EQ(ra.residual_history, rloose.residual_history);
  EXPECT_EQ(xa, xl);
  // With lag_gmres every iteration evaluates J(x_k): one pass each, g alone at the last iterate.
  CountingChain sys_gmres(chain);
  auto gmres = make_newton({.jacobian_lag = 5, .lag_gmres = true});
  Vec xg = x0;
  const SolveReport rg = gmres.solve(sys_gmres, xg);
  ASSERT_EQ(rg.status, Status::Ok) << rg.note;
  EXPECT_GT(rg.linear_iters, 0);  // GMRES on the first iteration's factors
  EXPECT_EQ(sys_gmres.both, rg.iterations);
  EXPECT_EQ(sys_gmres.evals - sys_gmres.both, 1);
  // On kept factors (the chord lag) the first iteration needs no J: g(x₀) alone.
  auto lag = make_newton({.jacobian_lag = 5});
  Vec y = Vec::Zero(40);
  ASSERT_EQ(lag.solve(sys, y).status, Status::Ok);
  Vec root = chain.root();
  root.array() += 1e-5;
  chain.set_root(root);
  sys.both = sys.jacobians = sys.evals = 0;
  const SolveReport rl = lag.solve(sys, y);
  ASSERT_EQ(rl.status, Status::Ok) << rl.note;
  EXPECT_EQ(rl.factorizations, 0);
  EXPECT_EQ(sys.both, 0);
  EXPECT_EQ(sys.jacobians, 0);
  // Moved far, the kept factors contract too slowly and the solve refactors part-way: whether it
  // will is known from the increment before g(x_k), so that J(x_k) comes with g(x_k) too — every
  // J of the solve in a pass with its residual.
  root.array() += 0.3;
  chain.set_root(root);
  sys.both = sys.jacobians = sys.evals = 0;
  const SolveReport rr = lag.solve(sys, y);
  ASSERT_EQ(rr.status, Status::Ok) << rr.note;
  ASSERT_GE(rr.factorizations, 1);
  EXPECT_EQ(rr.residual_history.size(),
            static_cast<std::size_t>(rr.iterations) + 1);  // one attempt, no retry
  EXPECT_GE(rr.iterations, 3);                             // chord iterations before the refactor
  EXPECT_EQ(sys.jacobians, rr.jacobian_evals);
  EXPECT_EQ(sys.both, sys.jacobians);
  EXPECT_LT((y - chain.root()).lpNorm<Eigen::Infinity>(), 1e-8);
}

TEST(Newton, LagGmresIteratesAsFullNewtonWithoutFactoringOnEveryIteration) {
  // The same sequence of solves (the root moved a little each time, then once far) with full
  // Newton and with the kept factors preconditioning GMRES: the same iteration counts and roots
  // (GMRES to 1e-12 makes each iteration Newton's), far fewer factorizations.
  CubicChain full_sys(40, 2.0), gmres_sys(40, 2.0);
  full_sys.signature = gmres_sys.signature = 1.0;
  auto full = make_newton();
  auto gmres =
      make_newton({.jacobian_lag = 1000, .lag_gmres = true, .lag_gmres_tol = 1e-12, .lag_gmres_iters = 30});
  Vec xf = Vec::Zero(40), xg = Vec::Zero(40);
  Vec root = full_sys.root();
  int full_factorizations = 0, full_iterations = 0, gmres_factorizations = 0;
  for (int k = 0; k < 8; ++k) {
    if (k > 0) {
      const double by = k == 7 ? 0.3 : 1e-3;
      for (int i = 0; i < root.size(); ++i) root[i] += by * std::cos(0.3 * k * i);
      full_sys.set_root(root);
      gmres_sys.set_root(root);
    }
    if (k == 4) gmres_sys.signature = full_sys.signature = 2.0;  // another step size: still kept
    const SolveReport rf = full.solve(full_sys, xf), rg = gmres.solve(gmres_sys, xg);
    ASSERT_EQ(rf.status, Status::Ok) << rf.note;
    ASSERT_EQ(rg.status, Status::Ok) << rg.note;
    EXPECT_EQ(rg.iterations, rf.iterations) << "solve " << k;
    EXPECT_LT((xg - root).lpNorm<Eigen::Infinity>(), 1e-10) << "solve " << k;
    EXPECT_LT((xg - xf).lpNorm<Eigen::Infinity>(), 1e-10) << "solve " << k;
    if (k > 0) {
      EXPECT_GT(rg.linear_iters, 0) << "solve " << k;
    }
    if (k > 0 && k < 7) {
      EXPECT_EQ(rg.factorizations, 0) << "solve " << k;
    }
    full_factorizations += rf.factorizations;
    full_iterations += rf.iterations;
    gmres_factorizations += rg.factorizations;
  }
  EXPECT_LE(gmres_factorizations, 3);
  EXPECT_EQ(full_factorizations, full_iterations);  // every full-Newton iteration factors
}

TEST(Newton, LagGmresFactorsWhereGmresDoesNotConvergeInItsVectors) {
  // One Krylov vector is not enough once J has moved: each iteration then factors J(x_k) and
  // solves directly, i.e. full Newton, with the same iterates.
  CubicChain sys(40, 2.0), ref_sys(40, 2.0);
  sys.signature = ref_sys.signature = 1.0;
  auto gmres =
      make_newton({.jacobian_lag = 1000, .lag_gmres = true, .lag_gmres_tol = 1e-12, .lag_gmres_iters = 1});
  auto full = make_newton();
  Vec x = Vec::Zero(40), xr = Vec::Zero(40);
  ASSERT_EQ(gmres.solve(sys, x).status, Status::Ok);
  ASSERT_EQ(full.solve(ref_sys, xr).status, Status::Ok);
  Vec root = sys.root();
  for (int i = 0; i < root.size(); ++i) root[i] += 0.2 * std::cos(0.5 * i);
  sys.set_root(root);
  ref_sys.set_root(root);
  const SolveReport r = gmres.solve(sys, x), rr = full.solve(ref_sys, xr);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_EQ(r.iterations, rr.iterations);
  // The first iteration's J is the kept factors' but for one iterate of the solve before: one
  // vector does. The second's has moved with the root: GMRES fails, J is factored, and after a
  // failure the rest of the solve factors directly.
  // A third iteration must exist for "the rest factors directly" to be exercised: it factors
  // without trying GMRES (linear_iters stays 2).
  ASSERT_GE(r.iterations, 3);
  EXPECT_EQ(r.factorizations, r.iterations - 1);
  EXPECT_EQ(r.linear_iters, 2);
  EXPECT_LT((x - root).lpNorm<Eigen::Infinity>(), 1e-10);
}

TEST(Newton, LagGmresContinuesBitForBitFromItsSavedState) {
  auto opts = NewtonOptions{.jacobian_lag = 20, .lag_gmres = true};
  CubicChain a(40, 2.0), b(40, 2.0);
  a.signature = b.signature = 1.0;
  auto whole = make_newton(opts);
  Vec xw = Vec::Zero(40);
  ASSERT_EQ(whole.solve(a, xw).status, Status::Ok);
  const std::vector<double> saved = whole.save_state();
  ASSERT_EQ(saved.size(), 3u + a.pattern().nnz());  // C, signature, solves since, the factored J
  auto cont = make_newton(opts);
  cont.load_state(saved);
  Vec xc = xw;
  Vec root = a.root();
  for (int k = 1; k <= 4; ++k) {
    for (int i = 0; i < root.size(); ++i) root[i] += 1e-3 * std::sin(0.4 * k * i);
    a.set_root(root);
    b.set_root(root);
    const SolveReport rw = whole.solve(a, xw), rc = cont.solve(b, xc);
    ASSERT_EQ(rw.status, Status::Ok) << rw.note;
    ASSERT_EQ(rc.status, Status::Ok) << rc.note;
    EXPECT_EQ(xw, xc) << "solve " << k;
    EXPECT_EQ(rw.linear_iters, rc.linear_iters) << "solve " << k;
    EXPECT_EQ(rw.factorizations, rc.factorizations) << "solve " << k;
    EXPECT_EQ(whole.save_state(), cont.save_state()) << "solve " << k;
  }
}

TEST(Newton, AnUnevaluableInitialGuessKeepsTheKeptFactorsAndIsNotRetried) {
  // A step whose predictor cannot be evaluated is cut by its caller; the factors kept from the
  // solves before and the rate test's constant stay for the next attempt (as when the step's own
  // set-up found the guess unevaluable), in both lag modes.
  for (const bool gmres : {false, true}) {
    Ray sys;
    auto lag = make_newton({.jacobian_lag = 5, .lag_gmres = gmres});
    Vec x = Vec::Constant(1, 0.5);
    ASSERT_EQ(lag.solve(sys, x).status, Status::Ok);
    const std::vector<double> kept = lag.save_state();
    ASSERT_EQ(kept.size(), 4u) << gmres;
    Vec bad = Vec::Constant(1, -1.0);  // Ray's residual is Recoverable for x <= 0
    const SolveReport f = lag.solve(sys, bad);
    EXPECT_EQ(f.status, Status::Recoverable) << gmres;
    EXPECT_NE(f.note.find("could not be evaluated at the initial guess"), std::string::npos) << f.note;
    EXPECT_EQ(f.note.find("with fresh factors"), std::string::npos) << f.note;  // no retry
    EXPECT_EQ(lag.save_state(), kept) << gmres;
    // The next solve starts on the kept factors: none factored.
    x[0] = 0.9;
    const SolveReport r = lag.solve(sys, x);
    ASSERT_EQ(r.status, Status::Ok) << r.note;
    EXPECT_EQ(r.factorizations, 0) << gmres;
  }
}

TEST(Newton, LagGmresCarriesTheMatrixItFactoredNotTheLastJacobian) {
  // The first solve factors J(x₀) and then solves its later iterations by GMRES on those
  // factors (J has moved little): the checkpoint must hold J(x₀), the matrix factored, not the
  // last J evaluated.
  CubicChain sys(40, 2.0);
  sys.signature = 1.0;
  auto gmres = make_newton({.jacobian_lag = 5, .lag_gmres = true});
  const Vec x0 = sys.root() + Vec::Constant(40, 1e-3);
  Vec x = x0;
  const SolveReport r = gmres.solve(sys, x);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  ASSERT_EQ(r.factorizations, 1);
  ASSERT_GE(r.iterations, 2);
  ASSERT_GT(r.linear_iters, 0);
  PatternMatrix J0(sys.pattern());
  ASSERT_EQ(sys.eval_jacobian(x0, J0), Status::Ok);
  const std::vector<double> saved = gmres.save_state();
  ASSERT_EQ(saved.size(), 3u + J0.values().size());
  EXPECT_TRUE(std::equal(J0.values().begin(), J0.values().end(), saved.begin() + 3));
}

TEST(Newton, LagGmresKeepsNoFactorsForASystemWithoutASignature) {
  // jacobian_signature() NaN: never kept (a checkpoint could not carry them), so every solve
  // factors at its first iteration, as without the lag.
  CubicChain sys(40, 2.0);  // signature NaN by default
  auto gmres = make_newton({.jacobian_lag = 5, .lag_gmres = true});
  Vec x = Vec::Zero(40);
  ASSERT_EQ(gmres.solve(sys, x).status, Status::Ok);
  sys.set_root(sys.root() + Vec::Constant(40, 1e-4));
  const SolveReport r = gmres.solve(sys, x);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_GE(r.factorizations, 1);
  EXPECT_EQ(gmres.save_state().size(), 1u);
}

TEST(Newton, LagGmresOptionsAreChecked) {
  EXPECT_THROW(make_newton({.jacobian_lag = 5, .lag_gmres = true, .lag_gmres_tol = 0}), InputError);
  EXPECT_THROW(make_newton({.jacobian_lag = 5, .lag_gmres = true, .lag_gmres_tol = 1}), InputError);
  EXPECT_THROW(make_newton({.jacobian_lag = 5, .lag_gmres = true, .lag_gmres_iters = 0}), InputError);
  EXPECT_THROW(make_newton({.lag_gmres = true}), InputError);  // nothing kept to precondition with
  EXPECT_THROW(make_newton({.jacobian_lag = -1}), InputError);
  EXPECT_THROW(make_newton({.reuse_jacobian = true, .jacobian_lag = 5, .lag_gmres = true}), InputError);
  EXPECT_THROW(make_newton({.increment_estimate = true, .jacobian_lag = 5, .lag_gmres = true}), InputError);
  EXPECT_THROW(make_newton({.jacobian_lag = 5, .lag_gmres_iters = 3}), InputError);  // without lag_gmres
}

TEST(Newton, RecoverableEvaluationMakesTheSolveRecoverable) {
  {
    CubicChain sys(20, 1.0);
    sys.fail_at = 3;  // the residual after the second Newton step
    auto newton = make_newton();
    Vec x = Vec::Zero(20);
    const SolveReport r = newton.solve(sys, x);
    EXPECT_EQ(r.status, Status::Recoverable);
    EXPECT_NE(r.note.find("residual evaluation in iteration 2"), std::string::npos) << r.note;
  }
  {
    CubicChain sys(20, 1.0);
    sys.fail_at = 1;  // the initial guess
    auto newton = make_newton();
    Vec x = Vec::Zero(20);
    const SolveReport r = newton.solve(sys, x);
    EXPECT_EQ(r.status, Status::Recoverable);
    EXPECT_NE(r.note.find("initial guess"), std::string::npos) << r.note;
  }
  {
    CubicChain sys(20, 1.0);
    sys.jacobian_fail = true;
    auto newton = make_newton();
    Vec x = Vec::Zero(20);
    const SolveReport r = newton.solve(sys, x);
    EXPECT_EQ(r.status, Status::Recoverable);
    EXPECT_NE(r.note.find("Jacobian"), std::string::npos) << r.note;
  }
}

TEST(Newton, FatalEvaluationMakesTheSolveFatal) {
  for (bool line_search : {false, true}) {
    CubicChain sys(20, 1.0);
    sys.fail_at = 2;
    sys.fail_status = Status::Fatal;
    auto newton = make_newton({.line_search = line_search});
    Vec x = Vec::Zero(20);
    EXPECT_EQ(newton.solve(sys, x).status, Status::Fatal);
  }
}

TEST(Newton, NonFiniteResidualIsRecoverable) {
  Atan sys;
  Vec x(1);
  x[0] = std::numeric_limits<double>::quiet_NaN();
  auto newton = make_newton();
  const SolveReport r = newton.solve(sys, x);
  EXPECT_EQ(r.status, Status::Recoverable);
  EXPECT_NE(r.note.find("non-finite"), std::string::npos) << r.note;
}

TEST(Newton, SingularJacobianIsRecoverable) {
  // g = x² − 1 from x = 0, where J = 2x is exactly zero.
  class Parabola final : public NonlinearSystem {
   public:
    const SparsityPattern& pattern() const override { return p_; }
    Status eval(const Vec& x, Vec& g) override {
      g.resize(1);
      g[0] = x[0] * x[0] - 1.0;
      return Status::Ok;
    }
    Status eval_jacobian(const Vec& x, PatternMatrix& J) override {
      J.values()[0] = 2.0 * x[0];
      return Status::Ok;
    }
    SparsityPattern p_ = SparsityPattern::from_elements(1, {{0}});
  } sys;
  Vec x = Vec::Zero(1);
  auto newton = make_newton();
  const SolveReport r = newton.solve(sys, x);
  EXPECT_EQ(r.status, Status::Recoverable);
  EXPECT_NE(r.note.find("factorization failed in iteration 1"), std::string::npos) << r.note;
  EXPECT_NE(r.note.find("singular"), std::string::npos) << r.note;
}

TEST(Newton, ModifiedNewtonFactorsOncePerSolve) {
  CubicChain sys(40, 2.0);
  // Start near the root, where modified Newton contracts (its rate is ~‖I − J(x0)⁻¹J(x*)‖).
  Vec x0 = sys.root();
  for (int i = 0; i < 40; ++i) x0[i] += 0.1 * std::cos(1.3 * i);
  auto full = make_newton();
  Vec x_full = x0;
  const SolveReport rf = full.solve(sys, x_full);
  ASSERT_EQ(rf.status, Status::Ok) << rf.note;

  auto modified = make_newton({.max_iters = 100, .reuse_jacobian = true});
  Vec x = x0;
  const SolveReport r = modified.solve(sys, x);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_LT((x - sys.root()).lpNorm<Eigen::Infinity>(), 1e-10);
  EXPECT_EQ(r.factorizations, 1);
  EXPECT_EQ(r.jacobian_evals, 1);
  EXPECT_EQ(modified.linear_solver().stats().factorizations, 1);
  EXPECT_GT(r.iterations, rf.iterations);  // linear instead of quadratic convergence
}

TEST(Newton, AnalyzesOncePerPatternAndAgainForANewOne) {
  CubicChain a(30, 1.0), b(50, 1.0);
  auto newton = make_newton();
  for (int rep = 0; rep < 3; ++rep) {
    Vec x = Vec::Zero(30);
    ASSERT_EQ(newton.solve(a, x).status, Status::Ok);
  }
  EXPECT_EQ(newton.linear_solver().stats().analyses, 1);
  Vec y = Vec::Zero(50);
  const SolveReport r = newton.solve(b, y);
  ASSERT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_LT((y - b.root()).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_EQ(newton.linear_solver().stats().analyses, 2);
  Vec z(7);
  EXPECT_EQ(newton.solve(a, z).status, Status::Fatal);  // wrong size: a programming error
  EXPECT_EQ(newton.linear_solver().stats().analyses, 3);
}

TEST(Newton, SymmetricAndIterativeSolversReachTheKluRoot) {
  CubicChain sys(60, 3.0);
  auto klu = make_newton({}, "klu");
  Vec x_klu = Vec::Zero(60);
  const SolveReport rk = klu.solve(sys, x_klu);
  ASSERT_EQ(rk.status, Status::Ok) << rk.note;
  EXPECT_LT((x_klu - sys.root()).lpNorm<Eigen::Infinity>(), 1e-12);
  for (std::string_view name : {"symmetric", "iterative"}) {
    auto newton = make_newton({}, name);
    Vec x = Vec::Zero(60);
    const SolveReport r = newton.solve(sys, x);
    ASSERT_EQ(r.status, Status::Ok) << name << ": " << r.note;
    EXPECT_LT((x - x_klu).lpNorm<Eigen::Infinity>(), 1e-11) << name;
    EXPECT_LT((x - sys.root()).lpNorm<Eigen::Infinity>(), 1e-11) << name;
    if (name == "iterative") {
      EXPECT_GT(r.linear_iters, 0);
    }
    EXPECT_EQ(r.linear_iters, newton.linear_solver().stats().iterations);
  }
}

TEST(Newton, RejectsBadOptions) {
  EXPECT_THROW(NewtonSolver({.max_iters = 0}, make_linear_solver("klu")), InputError);
  EXPECT_THROW(NewtonSolver({.residual_tol = -1}, make_linear_solver("klu")), InputError);
  EXPECT_THROW(NewtonSolver({}, nullptr), InputError);
}

}  // namespace
}  // namespace para
