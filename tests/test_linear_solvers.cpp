// The sparse linear solvers (KLU, UMFPACK, the auto choice between them, CHOLMOD LDLᵀ/LLᵀ,
// BiCGSTAB/GMRES + ILUT) against dense Eigen solves of the same matrices, plus the refactor,
// pivot-degradation and failure paths.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/IterativeLinearSolvers>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <unsupported/Eigen/IterativeSolvers>

#include "para/solve/auto_solver.hpp"
#include "para/solve/iterative_solver.hpp"
#include "para/solve/klu_solver.hpp"
#include "para/solve/make_linear_solver.hpp"
#include "para/solve/mumps_solver.hpp"
#include "para/solve/symmetric_solver.hpp"
#include "para/solve/umfpack_solver.hpp"

namespace para {
namespace {

/// A random structural-like pattern: `nodes` nodes with 2 DOFs each, a chain of 2-node elements
/// through all nodes (so every node is used and the graph is connected), then `n_elements`
/// elements joining 2–4 random distinct nodes, a few with a constrained (-1) component. Both DOFs
/// of a node always appear together, so the two rows of a node have the same pattern.
struct RandomPattern {
  std::vector<ElementDofs> elements;
  SparsityPattern pattern;

  RandomPattern(int nodes, int n_elements, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> node(0, nodes - 1), size(2, 4);
    for (int a = 0; a + 1 < nodes; ++a) elements.push_back({2 * a, 2 * a + 1, 2 * a + 2, 2 * a + 3});
    for (int e = 0; e < n_elements; ++e) {
      std::vector<int> ns;
      const int m = size(rng);
      while (static_cast<int>(ns.size()) < m) {
        const int a = node(rng);
        if (std::find(ns.begin(), ns.end(), a) == ns.end()) ns.push_back(a);
      }
      ElementDofs d;
      for (int a : ns) {
        d.push_back(2 * a);
        d.push_back(2 * a + 1);
      }
      if (e % 7 == 3) d.push_back(-1);  // a constrained component, skipped by the pattern
      elements.push_back(d);
    }
    pattern = SparsityPattern::from_elements(2 * nodes, elements);
  }
};

double max_rel_error(const Vec& x, const Vec& ref) {
  return (x - ref).lpNorm<Eigen::Infinity>() / ref.lpNorm<Eigen::Infinity>();
}

Vec random_vector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec b(n);
  for (int i = 0; i < n; ++i) b[i] = u(rng);
  return b;
}

/// Random values in [-1, 1], then every diagonal entry set to (row's off-diagonal |sum|)·dominance
/// + 1, with a random sign if `signed_diagonal`: strictly diagonally dominant, nonsymmetric.
void fill_nonsymmetric(PatternMatrix& A, unsigned seed, double dominance = 1.5,
                       bool signed_diagonal = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto& p = A.pattern();
  auto v = A.values();
  Vec row_sum = Vec::Zero(p.n());
  for (int c = 0; c < p.n(); ++c)
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k) {
      v[k] = u(rng);
      if (p.row_idx()[k] != c) row_sum[p.row_idx()[k]] += std::abs(v[k]);
    }
  for (int i = 0; i < p.n(); ++i) {
    const double sign = signed_diagonal && u(rng) < 0 ? -1.0 : 1.0;
    v[p.slot(i, i)] = sign * (dominance * row_sum[i] + 1.0);
  }
}

/// Symmetric random values in [-1, 1] with diagonal = off-diagonal row |sum| + 1 (times ±1 per
/// `sign(i)`): SPD if all signs are +1.
template <class Sign>
void fill_symmetric(PatternMatrix& A, unsigned seed, Sign sign) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto& p = A.pattern();
  auto v = A.values();
  Vec row_sum = Vec::Zero(p.n());
  for (int c = 0; c < p.n(); ++c)
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k) {
      const int r = p.row_idx()[k];
      if (r <= c) continue;
      const double a = u(rng);
      v[k] = a;
      v[p.slot(c, r)] = a;
      row_sum[r] += std::abs(a);
      row_sum[c] += std::abs(a);
    }
  for (int i = 0; i < p.n(); ++i) v[p.slot(i, i)] = sign(i) * (row_sum[i] + 1.0);
}
void fill_spd(PatternMatrix& A, unsigned seed) {
  fill_symmetric(A, seed, [](int) { return 1.0; });
}

Vec dense_solve(const PatternMatrix& A, const Vec& b) {
  return A.to_dense().fullPivLu().solve(b);
}

/// Row 9 = row 8 / 3 (rows of one node: identical patterns), the entry in column 8 times
/// (1 + off): rank deficient for off = 0, ill-conditioned otherwise.
void make_row_9_a_third_of_row_8(PatternMatrix& A, double off = 0.0) {
  const SparsityPattern& p = A.pattern();
  for (int c = 0; c < p.n(); ++c) {
    const int s0 = p.slot(8, c), s1 = p.slot(9, c);
    if (s0 >= 0) A.values()[s1] = A.values()[s0] / 3.0 * (c == 8 ? 1 + off : 1.0);
  }
}

/// κ₁ = ‖A‖₁ ‖A⁻¹‖₁ of the dense matrix.
double dense_kappa1(const MatX& d) {
  return d.inverse().cwiseAbs().colwise().sum().maxCoeff() * d.cwiseAbs().colwise().sum().maxCoeff();
}

/// The normwise backward error ‖A x − b‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞).
double backward_error(const MatX& d, const Vec& x, const Vec& b) {
  return (d * x - b).lpNorm<Eigen::Infinity>() /
         (d.cwiseAbs().rowwise().sum().maxCoeff() * x.lpNorm<Eigen::Infinity>() +
          b.lpNorm<Eigen::Infinity>());
}

// ---------------------------------------------------------------------------------------------
// KLU

TEST(KluSolver, SolvesRandomNonsymmetricSystemsLikeDenseLU) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const RandomPattern rp(150, 200, seed);
    PatternMatrix A(rp.pattern);
    fill_nonsymmetric(A, 100 + seed, 1.2, /*signed_diagonal=*/true);
    const Vec b = random_vector(rp.pattern.n(), 200 + seed);
    KluSolver klu;
    ASSERT_EQ(klu.analyze(rp.pattern), Status::Ok);
    ASSERT_EQ(klu.factor(A), Status::Ok) << klu.last_error();
    Vec x;
    ASSERT_EQ(klu.solve(b, x), Status::Ok);
    // Diagonally dominant: κ∞ ≤ ~10, so both solves agree to ~1e-14.
    EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12) << "seed " << seed;
    EXPECT_LT((A.to_dense() * x - b).lpNorm<Eigen::Infinity>(), 1e-12 * b.lpNorm<Eigen::Infinity>());
  }
}

TEST(KluSolver, RefactorKeepsTheAnalysisAndStaysAccurate) {
  const RandomPattern rp(120, 150, 7);
  PatternMatrix A(rp.pattern);
  KluSolver klu;
  ASSERT_EQ(klu.analyze(rp.pattern), Status::Ok);
  Vec x;
  for (unsigned round = 0; round < 3; ++round) {
    fill_nonsymmetric(A, 300 + round);
    const Vec b = random_vector(rp.pattern.n(), 400 + round);
    ASSERT_EQ(klu.factor(A), Status::Ok) << klu.last_error();
    ASSERT_EQ(klu.solve(b, x), Status::Ok);
    EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12) << "round " << round;
  }
  EXPECT_EQ(klu.stats().analyses, 1);
  EXPECT_EQ(klu.stats().factorizations, 3);
  EXPECT_EQ(klu.stats().full_factorizations, 1);  // the later two reused the pivot order
  EXPECT_EQ(klu.stats().solves, 3);
  EXPECT_EQ(klu.pivot_recoveries(), 0);
}

/// Rows of A scaled by 10^(span·(2i/n − 1)) (defined with the iterative solvers' tests below).
PatternMatrix row_scaled(const PatternMatrix& A, double span);

TEST(KluSolver, RowsSpanningTwelveDecadesSolveToRoundOffWithRowScaling) {
  // Rows spanning 10^±6, scaled so that the large rows' off-diagonal entries dominate the columns
  // of the small ones: with KLU's row scaling (sums or maxima; maxima is the default) the
  // threshold pivoting compares like with like, and every row is satisfied to round-off on the
  // first factor and on a refactor. Without it (scale = 0) the same systems lose digits.
  const RandomPattern rp(150, 200, 23);
  PatternMatrix A0(rp.pattern);
  EXPECT_EQ(KluSolver::Options{}.scale, 2);
  struct Outcome {
    double worst_backward = 0, worst_forward = 0;
    int full_factorizations = 0;
  };
  auto solve_rounds = [&](int scale) {
    KluSolver klu({.scale = scale});
    Outcome o;
    EXPECT_EQ(klu.analyze(rp.pattern), Status::Ok);
    for (unsigned round = 0; round < 2; ++round) {
      fill_nonsymmetric(A0, 500 + round, 1.2, /*signed_diagonal=*/true);
      const PatternMatrix A = row_scaled(A0, 6.0);
      const Vec b = random_vector(rp.pattern.n(), 600 + round);
      EXPECT_EQ(klu.factor(A), Status::Ok) << klu.last_error();
      Vec x;
      EXPECT_EQ(klu.solve(b, x), Status::Ok);
      // Componentwise backward error max_i |A x − b|_i / (|A| |x| + |b|)_i: every row, small or
      // large (the normwise one would only see the largest rows).
      const MatX d = A.to_dense();
      const Vec row_bound = d.cwiseAbs() * x.cwiseAbs() + b.cwiseAbs();
      o.worst_backward =
          std::max(o.worst_backward, (d * x - b).cwiseAbs().cwiseQuotient(row_bound).maxCoeff());
      o.worst_forward = std::max(o.worst_forward, max_rel_error(x, dense_solve(A, b)));
    }
    o.full_factorizations = klu.stats().full_factorizations;
    return o;
  };
  for (int scale : {1, 2}) {
    const Outcome o = solve_rounds(scale);
    EXPECT_LT(o.worst_backward, 1e-14) << "scale " << scale;
    // Row scaling leaves the solution's conditioning (that of A0, diagonally dominant) alone.
    EXPECT_LT(o.worst_forward, 1e-12) << "scale " << scale;
    EXPECT_EQ(o.full_factorizations, 1) << "scale " << scale;  // the refactor kept its pivots
  }
  // The control (and the proof that the option reaches KLU): unscaled, the pivots chosen from the
  // large rows leave backward errors of ~1e-10 (docs/performance.md §2).
  EXPECT_GT(solve_rounds(0).worst_backward, 1e-12);
  EXPECT_THROW(KluSolver({.scale = 3}), InputError);
  EXPECT_THROW(KluSolver({.scale = -1}), InputError);
  EXPECT_THROW(AutoLinearSolver({.klu = {.scale = 3}}), InputError);
}

/// A1: diagonally dominant (KLU pivots on the diagonal). A2 = A1 with the two rows of every node
/// swapped and the in-node coupling made tiny: as well conditioned as A1 (same singular values up
/// to the tiny coupling), but the old diagonal pivots are now ~1e-12 of their column.
void fill_swapped(PatternMatrix& A, unsigned seed, double tiny) {
  fill_nonsymmetric(A, seed);
  const auto& p = A.pattern();
  auto v = A.values();
  for (int k = 0; 2 * k + 1 < p.n(); ++k) {
    v[p.slot(2 * k + 1, 2 * k)] = tiny;  // in-node off-diagonal, becomes the diagonal after the swap
    v[p.slot(2 * k, 2 * k + 1)] = -tiny;
  }
  // Swap rows 2k and 2k+1 (same pattern: both DOFs of a node appear in the same elements).
  for (int c = 0; c < p.n(); ++c)
    for (int k = 0; 2 * k + 1 < p.n(); ++k)
      if (const int s0 = p.slot(2 * k, c); s0 >= 0) std::swap(v[s0], v[p.slot(2 * k + 1, c)]);
}

TEST(KluSolver, DegradedPivotsAfterRefactorTriggerAFullFactorization) {
  const RandomPattern rp(100, 130, 11);
  PatternMatrix A1(rp.pattern), A2(rp.pattern);
  fill_nonsymmetric(A1, 500);
  fill_swapped(A2, 501, 1e-12);
  const Vec b = random_vector(rp.pattern.n(), 502);
  const Vec x_ref = dense_solve(A2, b);
  {
    const MatX d = A2.to_dense();
    const double cond = d.lpNorm<Eigen::Infinity>() * d.inverse().lpNorm<Eigen::Infinity>();
    ASSERT_LT(cond, 1e3);  // A2 itself is well conditioned: only the old pivot order is bad
  }
  KluSolver klu;
  ASSERT_EQ(klu.analyze(rp.pattern), Status::Ok);
  ASSERT_EQ(klu.factor(A1), Status::Ok);
  ASSERT_EQ(klu.factor(A2), Status::Ok) << klu.last_error();
  EXPECT_EQ(klu.stats().factorizations, 2);
  EXPECT_EQ(klu.stats().full_factorizations, 2);
  EXPECT_EQ(klu.pivot_recoveries(), 1);
  EXPECT_EQ(klu.stats().analyses, 1);
  Vec x;
  ASSERT_EQ(klu.solve(b, x), Status::Ok);
  EXPECT_LT(max_rel_error(x, x_ref), 1e-12);

  // Controls: with the check off, and with SUNDIALS' rule alone (rcond, then condest; no pivot
  // growth test), the refactor is kept and its solve has lost many digits. This is what makes the
  // case above a real test of the check.
  KluSolver::Options off, sundials;
  off.rcond_tol = 0.0;
  sundials.rgrowth_tol = 0.0;
  for (const auto& o : {off, sundials}) {
    KluSolver unchecked(o);
    ASSERT_EQ(unchecked.analyze(rp.pattern), Status::Ok);
    ASSERT_EQ(unchecked.factor(A1), Status::Ok);
    ASSERT_EQ(unchecked.factor(A2), Status::Ok);
    EXPECT_EQ(unchecked.stats().full_factorizations, 1);
    EXPECT_LT(unchecked.last_rcond(), 1e-20);
    ASSERT_EQ(unchecked.solve(b, x), Status::Ok);
    EXPECT_GT(max_rel_error(x, x_ref), 1e-6);
  }
}

TEST(KluSolver, ExactZeroOldPivotFallsBackToAFullFactorization) {
  const RandomPattern rp(80, 100, 13);
  PatternMatrix A1(rp.pattern), A2(rp.pattern);
  fill_nonsymmetric(A1, 600);
  fill_swapped(A2, 601, 0.0);  // the old pivots are exactly zero; A2 is still nonsingular
  const Vec b = random_vector(rp.pattern.n(), 602);
  KluSolver klu;
  ASSERT_EQ(klu.analyze(rp.pattern), Status::Ok);
  ASSERT_EQ(klu.factor(A1), Status::Ok);
  ASSERT_EQ(klu.factor(A2), Status::Ok) << klu.last_error();
  EXPECT_EQ(klu.stats().full_factorizations, 2);
  Vec x;
  ASSERT_EQ(klu.solve(b, x), Status::Ok);
  EXPECT_LT(max_rel_error(x, dense_solve(A2, b)), 1e-12);
}

TEST(KluSolver, SingularMatrixIsRecoverableAndTheSolverRecovers) {
  const RandomPattern rp(60, 80, 17);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 700);
  const auto& p = rp.pattern;
  for (int k = p.col_ptr()[5]; k < p.col_ptr()[6]; ++k) A.values()[k] = 0.0;  // column 5 is zero
  KluSolver klu;
  ASSERT_EQ(klu.analyze(p), Status::Ok);
  EXPECT_EQ(klu.factor(A), Status::Recoverable);
  EXPECT_NE(klu.last_error().find("singular"), std::string::npos) << klu.last_error();
  Vec x;
  EXPECT_NE(klu.solve(random_vector(p.n(), 1), x), Status::Ok);  // no stale factorization is used

  fill_nonsymmetric(A, 701);
  ASSERT_EQ(klu.factor(A), Status::Ok) << klu.last_error();
  const Vec b = random_vector(p.n(), 702);
  ASSERT_EQ(klu.solve(b, x), Status::Ok);
  EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12);
}

TEST(KluSolver, NumericallySingularMatrixIsRecoverable) {
  // Row 2k+1 = row 2k / 3 for one node (identical patterns): rank deficient, but elimination leaves
  // a round-off pivot rather than an exact zero.
  const RandomPattern rp(60, 80, 19);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 800);
  const auto& p = rp.pattern;
  make_row_9_a_third_of_row_8(A);
  ASSERT_LT(A.to_dense().jacobiSvd().singularValues().minCoeff(), 1e-13);
  KluSolver klu;
  ASSERT_EQ(klu.analyze(p), Status::Ok);
  EXPECT_EQ(klu.factor(A), Status::Recoverable);
  EXPECT_NE(klu.last_error().find("singular"), std::string::npos) << klu.last_error();
}

TEST(KluSolver, NonFiniteEntryIsRecoverable) {
  const RandomPattern rp(20, 20, 23);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 900);
  A.values()[3] = std::numeric_limits<double>::quiet_NaN();
  KluSolver klu;
  ASSERT_EQ(klu.analyze(rp.pattern), Status::Ok);
  EXPECT_EQ(klu.factor(A), Status::Recoverable);
  EXPECT_NE(klu.last_error().find("non-finite"), std::string::npos) << klu.last_error();
}

// ---------------------------------------------------------------------------------------------
// UMFPACK

// ---------------------------------------------------------------------------------------------
// The multifrontal LUs (UMFPACK, MUMPS): numeric factorizations that pivot anew on a kept analysis

template <class Solver>
class MultifrontalLu : public ::testing::Test {};
using MultifrontalSolvers = ::testing::Types<UmfpackSolver, MumpsSolver>;
TYPED_TEST_SUITE(MultifrontalLu, MultifrontalSolvers);

TYPED_TEST(MultifrontalLu, SolvesRandomNonsymmetricSystemsLikeDenseLU) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const RandomPattern rp(150, 200, seed);
    PatternMatrix A(rp.pattern);
    fill_nonsymmetric(A, 100 + seed, 1.2, /*signed_diagonal=*/true);
    const Vec b = random_vector(rp.pattern.n(), 200 + seed);
    TypeParam lu;
    ASSERT_EQ(lu.analyze(rp.pattern), Status::Ok) << lu.last_error();
    ASSERT_EQ(lu.factor(A), Status::Ok) << lu.last_error();
    Vec x;
    ASSERT_EQ(lu.solve(b, x), Status::Ok);
    EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12) << "seed " << seed;
    EXPECT_GT(lu.last_flops(), 0);
    EXPECT_GT(lu.last_lu_nnz(), rp.pattern.n());
    EXPECT_TRUE(std::isnan(lu.last_condest()));  // a healthy matrix skips the condition estimate
  }
}

TYPED_TEST(MultifrontalLu, PivotsOffTheDiagonalWhereItIsZero) {
  // Zero diagonal entries in every fifth column: no diagonal pivot exists there, so the
  // factorization must pivot off the diagonal (the threshold test rejects a zero pivot; MUMPS
  // delays those pivots to a parent front, beyond what its analysis of the pattern planned).
  const RandomPattern rp(80, 120, 31);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 3100);
  const auto& p = rp.pattern;
  for (int i = 0; i < p.n(); i += 5) A.values()[p.slot(i, i)] = 0.0;
  ASSERT_GT(A.to_dense().jacobiSvd().singularValues().minCoeff(), 1e-3);  // still regular
  const Vec b = random_vector(p.n(), 3101);
  TypeParam lu;
  ASSERT_EQ(lu.analyze(p), Status::Ok);
  ASSERT_EQ(lu.factor(A), Status::Ok) << lu.last_error();
  Vec x;
  ASSERT_EQ(lu.solve(b, x), Status::Ok);
  EXPECT_LT((A.to_dense() * x - b).lpNorm<Eigen::Infinity>(), 1e-11 * b.lpNorm<Eigen::Infinity>());
}

TYPED_TEST(MultifrontalLu, NewValuesOnTheKeptAnalysis) {
  const RandomPattern rp(120, 150, 37);
  PatternMatrix A(rp.pattern);
  TypeParam lu;
  ASSERT_EQ(lu.analyze(rp.pattern), Status::Ok);
  for (unsigned k = 0; k < 4; ++k) {
    fill_nonsymmetric(A, 3700 + k, 1.1, /*signed_diagonal=*/true);
    const Vec b = random_vector(rp.pattern.n(), 3710 + k);
    ASSERT_EQ(lu.factor(A), Status::Ok) << lu.last_error();
    Vec x;
    ASSERT_EQ(lu.solve(b, x), Status::Ok);
    EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12) << "values " << k;
  }
  EXPECT_EQ(lu.stats().analyses, 1);
  EXPECT_EQ(lu.stats().factorizations, 4);
  EXPECT_EQ(lu.stats().full_factorizations, 4);  // every numeric factorization pivots anew
}

TYPED_TEST(MultifrontalLu, SingularMatrixIsRecoverableAndTheSolverRecovers) {
  const RandomPattern rp(60, 80, 17);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 700);
  const auto& p = rp.pattern;
  for (int k = p.col_ptr()[5]; k < p.col_ptr()[6]; ++k) A.values()[k] = 0.0;  // column 5 is zero
  TypeParam lu;
  ASSERT_EQ(lu.analyze(p), Status::Ok);
  EXPECT_EQ(lu.factor(A), Status::Recoverable);
  EXPECT_NE(lu.last_error().find("singular"), std::string::npos) << lu.last_error();
  Vec x;
  EXPECT_NE(lu.solve(random_vector(p.n(), 1), x), Status::Ok);  // no stale factorization is used

  fill_nonsymmetric(A, 701);
  ASSERT_EQ(lu.factor(A), Status::Ok) << lu.last_error();
  const Vec b = random_vector(p.n(), 702);
  ASSERT_EQ(lu.solve(b, x), Status::Ok);
  EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12);
}

/// A solver that estimates the condition after every factorization.
template <class Solver>
Solver always_estimating();
template <>
UmfpackSolver always_estimating() {
  return UmfpackSolver({.rcond_tol = 1});
}
template <>
MumpsSolver always_estimating() {
  return MumpsSolver({.always_estimate = true});
}

TYPED_TEST(MultifrontalLu, NumericallySingularMatrixIsRecoverable) {
  // Row 9 = row 8 / 3 (identical patterns): rank deficient, with a round-off pivot.
  const RandomPattern rp(60, 80, 19);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 800);
  const auto& p = rp.pattern;
  make_row_9_a_third_of_row_8(A);
  TypeParam lu;
  ASSERT_EQ(lu.analyze(p), Status::Ok);
  EXPECT_EQ(lu.factor(A), Status::Recoverable);
  EXPECT_NE(lu.last_error().find("numerically singular"), std::string::npos) << lu.last_error();
  EXPECT_GT(lu.last_condest(), 1e16);
  Vec x;
  EXPECT_NE(lu.solve(random_vector(p.n(), 3), x), Status::Ok);  // the rejected factors are not used
  // Healthy matrices skip the estimate, and the same instance still finds the singular one after.
  const PatternMatrix singular = A;
  fill_nonsymmetric(A, 801);
  ASSERT_EQ(lu.factor(A), Status::Ok) << lu.last_error();
  EXPECT_TRUE(std::isnan(lu.last_condest()));
  EXPECT_EQ(lu.factor(singular), Status::Recoverable);
  EXPECT_NE(lu.last_error().find("numerically singular"), std::string::npos) << lu.last_error();
  // Forced, the estimate meets the exact κ₁ of a regular, ill-conditioned matrix (row 9 = row 8 /
  // 3 but for one entry off by 1e-9).
  make_row_9_a_third_of_row_8(A, 1e-9);
  TypeParam always = always_estimating<TypeParam>();
  ASSERT_EQ(always.analyze(p), Status::Ok);
  ASSERT_EQ(always.factor(A), Status::Ok) << always.last_error();
  const double kappa = dense_kappa1(A.to_dense());
  ASSERT_GT(kappa, 1e9);
  EXPECT_GT(always.last_condest(), kappa / 10);  // Higham's estimate: a lower bound, rarely far off
  EXPECT_LE(always.last_condest(), kappa * (1 + 1e-6));
}

TYPED_TEST(MultifrontalLu, TheConditionEstimateSolvesWithTheTranspose) {
  // A = I − β u e_jᵀ (u alternating ±1, u_j = 0): A⁻¹ = I + β u e_jᵀ, whose column j alone is
  // large, κ₁ = (1 + β (n − 1))². From x = e/n, Higham's estimate finds column j only through
  // z = A⁻ᵀ sign(A⁻¹ x) (z_j = β (n − 1) ± 1); z computed with A instead of Aᵀ points elsewhere and
  // leaves the estimate some 40× short.
  const int n = 40, j = 17;
  const double beta = 1e3;
  std::vector<ElementDofs> pairs;
  for (int i = 0; i < n; ++i)
    if (i != j) pairs.push_back({i, j});
  const SparsityPattern p = SparsityPattern::from_elements(n, pairs);
  PatternMatrix A(p);
  for (int i = 0; i < n; ++i) {
    A.values()[p.slot(i, i)] = 1.0;
    if (i != j) A.values()[p.slot(i, j)] = -beta * (i % 2 ? -1.0 : 1.0);
  }
  TypeParam always = always_estimating<TypeParam>();
  ASSERT_EQ(always.analyze(p), Status::Ok);
  ASSERT_EQ(always.factor(A), Status::Ok) << always.last_error();
  const double kappa = std::pow(1 + beta * (n - 1), 2);
  const MatX d = A.to_dense();
  ASSERT_NEAR(dense_kappa1(d), kappa, 1e-6 * kappa);
  EXPECT_GT(always.last_condest(), kappa / 3);
  EXPECT_LE(always.last_condest(), kappa * (1 + 1e-9));
  Vec x;
  const Vec b = random_vector(n, 901);
  ASSERT_EQ(always.solve(b, x), Status::Ok);  // and a plain solve still solves A x = b
  EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12);
}

TEST(UmfpackSolver, RejectsBadOptionsAndAMismatchedPattern) {
  EXPECT_THROW(UmfpackSolver({.sym_pivot_tol = 1.5}), InputError);
  EXPECT_THROW(UmfpackSolver({.rcond_tol = -1}), InputError);
  EXPECT_THROW(UmfpackSolver({.singular_condest = 0.5}), InputError);
  const RandomPattern small(20, 20, 3), other(30, 20, 3);
  PatternMatrix A(other.pattern);
  fill_nonsymmetric(A, 5);
  UmfpackSolver umf;
  EXPECT_EQ(umf.factor(A), Status::Fatal);  // before analyze()
  ASSERT_EQ(umf.analyze(small.pattern), Status::Ok);
  EXPECT_EQ(umf.factor(A), Status::Fatal);
  EXPECT_NE(umf.last_error().find("differs from the analyzed one"), std::string::npos) << umf.last_error();
}

TEST(MumpsSolver, ANearlySingularRowTriggersTheEstimateAndTheFactorsWithoutItAreKept) {
  // Row 9 = row 8 / 3 but for one entry off by 1e-11: a null pivot row for MUMPS' detection
  // (below ε^{2/3} ‖A‖), yet κ₁ ≈ 2e14 < 1/ε, so the matrix is regular. The verdict is Ok, the
  // estimate is near κ₁, and the solves use the factors without the replaced pivot (which would
  // put the solution far off).
  const RandomPattern rp(60, 80, 19);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 802);
  const auto& p = rp.pattern;
  make_row_9_a_third_of_row_8(A, 1e-11);
  const MatX d = A.to_dense();
  const double kappa = dense_kappa1(d);
  ASSERT_GT(kappa, 1e11);
  ASSERT_LT(kappa, 1e15);
  MumpsSolver mumps;
  ASSERT_EQ(mumps.analyze(p), Status::Ok);
  ASSERT_EQ(mumps.factor(A), Status::Ok) << mumps.last_error();
  ASSERT_FALSE(std::isnan(mumps.last_condest())) << "the null pivot row did not trigger the estimate";
  EXPECT_GT(mumps.last_condest(), kappa / 10);
  EXPECT_LE(mumps.last_condest(), kappa * (1 + 1e-3));
  const Vec b = random_vector(p.n(), 803);
  Vec x;
  ASSERT_EQ(mumps.solve(b, x), Status::Ok);
  EXPECT_LT(backward_error(d, x, b), 1e-13);
}

TEST(MumpsSolver, AnalyzesAnotherPattern) {
  MumpsSolver mumps;
  const RandomPattern first(30, 40, 5), second(90, 120, 6);
  for (const RandomPattern* rp : {&first, &second}) {  // a larger pattern: the coordinates grow
    PatternMatrix A(rp->pattern);
    fill_nonsymmetric(A, 610);
    ASSERT_EQ(mumps.analyze(rp->pattern), Status::Ok);
    ASSERT_EQ(mumps.factor(A), Status::Ok) << mumps.last_error();
    const Vec b = random_vector(rp->pattern.n(), 611);
    Vec x;
    ASSERT_EQ(mumps.solve(b, x), Status::Ok);
    EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12);
  }
  EXPECT_EQ(mumps.stats().analyses, 2);
  // A foreign pattern of the analyzed size: LinearSolverConformance.AForeignPattern… (every solver).
}

TEST(MumpsSolver, FactorsDelayedPivotsWithNoWorkspaceReserve) {
  // Every third diagonal entry zero: those pivots are delayed to parent fronts, and the
  // factorization finds the room for them with no workspace beyond the analysis' estimate.
  const RandomPattern rp(200, 300, 33);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 3300);
  const auto& p = rp.pattern;
  for (int i = 0; i < p.n(); i += 3) A.values()[p.slot(i, i)] = 0.0;
  ASSERT_GT(A.to_dense().jacobiSvd().singularValues().minCoeff(), 1e-3);  // still regular
  const Vec b = random_vector(p.n(), 3301);
  MumpsSolver lean({.workspace_percent = 0});
  ASSERT_EQ(lean.analyze(p), Status::Ok);
  ASSERT_EQ(lean.factor(A), Status::Ok) << lean.last_error();
  Vec x;
  ASSERT_EQ(lean.solve(b, x), Status::Ok);
  // Backward stable: the normwise backward error ‖A x − b‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞) at round-off.
  const MatX d = A.to_dense();
  EXPECT_LT(backward_error(d, x, b), 1e-13);  // 5e-15 here
}

TEST(MumpsSolver, RejectsBadOptionsAndAMismatchedPattern) {
  EXPECT_THROW(MumpsSolver({.pivot_tol = 1.5}), InputError);
  EXPECT_THROW(MumpsSolver({.rcond_tol = 0}), InputError);
  EXPECT_THROW(MumpsSolver({.singular_condest = 0.5}), InputError);
  EXPECT_THROW(MumpsSolver({.ordering = 5}), InputError);  // METIS: not in the sequential build's list
  EXPECT_THROW(MumpsSolver({.workspace_percent = -1}), InputError);
  const RandomPattern small(20, 20, 3), other(30, 20, 3);
  PatternMatrix A(other.pattern);
  fill_nonsymmetric(A, 5);
  MumpsSolver mumps;
  EXPECT_EQ(mumps.factor(A), Status::Fatal);  // before analyze()
  ASSERT_EQ(mumps.analyze(small.pattern), Status::Ok);
  EXPECT_EQ(mumps.factor(A), Status::Fatal);
  EXPECT_NE(mumps.last_error().find("differs from the analyzed one"), std::string::npos)
      << mumps.last_error();
}

// ---------------------------------------------------------------------------------------------
// linear_solver = auto

TEST(AutoLinearSolver, ChoosesByTheFactorizationsSizeAndSolvesEitherWay) {
  const RandomPattern rp(150, 200, 41);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 4100, 1.2, /*signed_diagonal=*/true);
  const Vec b = random_vector(rp.pattern.n(), 4101);
  const Vec ref = dense_solve(A, b);
  KluSolver klu;
  ASSERT_EQ(klu.analyze(rp.pattern), Status::Ok);
  const double flops = klu.estimated_flops(), density = flops / klu.estimated_lu_nnz();
  ASSERT_TRUE(flops > 0 && density > 1) << flops << " " << density;

  struct Case {
    AutoLinearSolver::Options o;
    std::string_view expect;
  };
  const Case cases[] = {
      {{}, "klu"},  // 300 DOFs: far below 1e7 flops
      {{.mumps_flops = 0, .mumps_density = 0}, "mumps"},
      {{.mumps_flops = flops, .mumps_density = density}, "mumps"},   // both thresholds met
      {{.mumps_flops = flops * 1.01, .mumps_density = 0}, "klu"},    // too little work
      {{.mumps_flops = 0, .mumps_density = density * 1.01}, "klu"},  // fronts too small
  };
  for (const auto& c : cases) {
    AutoLinearSolver s(c.o);
    EXPECT_EQ(s.name(), "auto");
    ASSERT_EQ(s.analyze(rp.pattern), Status::Ok);
    EXPECT_EQ(s.name(), c.expect) << c.o.mumps_flops << " " << c.o.mumps_density;
    EXPECT_DOUBLE_EQ(s.estimated_flops(), flops);
    ASSERT_EQ(s.factor(A), Status::Ok) << s.last_error();
    Vec x;
    ASSERT_EQ(s.solve(b, x), Status::Ok);
    EXPECT_LT(max_rel_error(x, ref), 1e-12);
    EXPECT_EQ(s.stats().factorizations, 1);
  }
  EXPECT_THROW(AutoLinearSolver({.mumps_flops = -1}), InputError);
}

// ---------------------------------------------------------------------------------------------
// CHOLMOD

TEST(SymmetricSolver, SolvesRandomSpdSystemsLikeDenseCholesky) {
  for (auto kind : {SymmetricSolver::Kind::Ldlt, SymmetricSolver::Kind::Llt})
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const RandomPattern rp(150, 200, 30 + seed);
      PatternMatrix A(rp.pattern);
      fill_spd(A, 1000 + seed);
      const Vec b = random_vector(rp.pattern.n(), 1100 + seed);
      SymmetricSolver chol({.kind = kind});
      ASSERT_TRUE(chol.symmetric());
      ASSERT_EQ(chol.analyze(rp.pattern), Status::Ok);
      ASSERT_EQ(chol.factor(A), Status::Ok) << chol.last_error();
      Vec x;
      ASSERT_EQ(chol.solve(b, x), Status::Ok);
      const Vec x_ref = A.to_dense().llt().solve(b);
      EXPECT_LT(max_rel_error(x, x_ref), 1e-12) << "seed " << seed;
      EXPECT_EQ(chol.last_negative_pivots(), 0);
    }
}

TEST(SymmetricSolver, ReadsOnlyTheLowerTriangle) {
  const RandomPattern rp(100, 130, 41);
  PatternMatrix A(rp.pattern);
  fill_spd(A, 1200);
  const MatX lower = A.to_dense().triangularView<Eigen::Lower>();
  const MatX S = lower + lower.transpose() - MatX(lower.diagonal().asDiagonal());  // symmetric from the lower
  // Overwrite the strict upper triangle with garbage the solver must ignore.
  const auto& p = rp.pattern;
  for (int c = 0; c < p.n(); ++c)
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k)
      if (p.row_idx()[k] < c) A.values()[k] = 1e3 * std::sin(1.0 + k);
  const Vec b = random_vector(p.n(), 1201);
  SymmetricSolver chol;
  ASSERT_EQ(chol.analyze(p), Status::Ok);
  ASSERT_EQ(chol.factor(A), Status::Ok) << chol.last_error();
  Vec x;
  ASSERT_EQ(chol.solve(b, x), Status::Ok);
  EXPECT_LT(max_rel_error(x, S.llt().solve(b)), 1e-12);
}

TEST(SymmetricSolver, IndefiniteMatrixLdltSolvesLltIsRecoverable) {
  const RandomPattern rp(100, 130, 43);
  PatternMatrix A(rp.pattern);
  fill_symmetric(A, 1300, [](int i) { return i % 3 == 0 ? -1.0 : 1.0; });  // dominant, mixed-sign diagonal
  const MatX d = A.to_dense();
  const Eigen::SelfAdjointEigenSolver<MatX> eig(d);
  const int negative = static_cast<int>((eig.eigenvalues().array() < 0).count());
  ASSERT_GT(negative, 0);
  const Vec b = random_vector(rp.pattern.n(), 1301);

  SymmetricSolver ldlt;
  ASSERT_EQ(ldlt.analyze(rp.pattern), Status::Ok);
  ASSERT_EQ(ldlt.factor(A), Status::Ok) << ldlt.last_error();
  EXPECT_EQ(ldlt.last_negative_pivots(), negative);  // Sylvester's law of inertia
  Vec x;
  ASSERT_EQ(ldlt.solve(b, x), Status::Ok);
  EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12);

  SymmetricSolver llt({.kind = SymmetricSolver::Kind::Llt});
  ASSERT_EQ(llt.analyze(rp.pattern), Status::Ok);
  EXPECT_EQ(llt.factor(A), Status::Recoverable);
  EXPECT_NE(llt.last_error().find("not positive definite"), std::string::npos) << llt.last_error();
}

TEST(SymmetricSolver, SingularMatrixIsRecoverable) {
  // A weighted graph Laplacian of the element graph: symmetric positive semidefinite, singular
  // (constant vectors per connected component are in its null space).
  const RandomPattern rp(80, 120, 47);
  const auto& p = rp.pattern;
  PatternMatrix A(p);
  std::mt19937 rng(1400);
  std::uniform_real_distribution<double> w(0.5, 2.0);
  for (int c = 0; c < p.n(); ++c)
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k) {
      const int r = p.row_idx()[k];
      if (r <= c) continue;
      const double a = w(rng);
      A.values()[k] -= a;
      A.values()[p.slot(c, r)] -= a;
      A.values()[p.slot(r, r)] += a;
      A.values()[p.slot(c, c)] += a;
    }
  for (auto kind : {SymmetricSolver::Kind::Ldlt, SymmetricSolver::Kind::Llt}) {
    SymmetricSolver chol({.kind = kind});
    ASSERT_EQ(chol.analyze(p), Status::Ok);
    EXPECT_EQ(chol.factor(A), Status::Recoverable);
    EXPECT_FALSE(chol.last_error().empty());
    Vec x;
    EXPECT_NE(chol.solve(random_vector(p.n(), 2), x), Status::Ok);
  }
  // An exactly zero row and column 3: the LDLᵀ pivot is exactly zero; the message names column 3
  // of A (not of the permuted matrix).
  PatternMatrix Z(p);
  fill_spd(Z, 1401);
  for (int c = 0; c < p.n(); ++c)
    if (const int s = p.slot(3, c); s >= 0) Z.values()[s] = Z.values()[p.slot(c, 3)] = 0.0;
  SymmetricSolver ldlt;
  ASSERT_EQ(ldlt.analyze(p), Status::Ok);
  EXPECT_EQ(ldlt.factor(Z), Status::Recoverable);
  EXPECT_NE(ldlt.last_error().find("column 3 "), std::string::npos) << ldlt.last_error();
}

TEST(SymmetricSolver, RefactorKeepsTheAnalysis) {
  const RandomPattern rp(100, 130, 53);
  PatternMatrix A(rp.pattern);
  SymmetricSolver chol;
  ASSERT_EQ(chol.analyze(rp.pattern), Status::Ok);
  Vec x;
  for (unsigned round = 0; round < 3; ++round) {
    fill_spd(A, 1500 + round);
    const Vec b = random_vector(rp.pattern.n(), 1600 + round);
    ASSERT_EQ(chol.factor(A), Status::Ok) << chol.last_error();
    ASSERT_EQ(chol.solve(b, x), Status::Ok);
    EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-12);
  }
  EXPECT_EQ(chol.stats().analyses, 1);
  EXPECT_EQ(chol.stats().factorizations, 3);
  EXPECT_EQ(chol.stats().solves, 3);
}

// ---------------------------------------------------------------------------------------------
// Krylov + ILUT

TEST(IterativeSolver, BiCGStabAndGmresMatchDenseLU) {
  for (auto method : {IterativeSolver::Method::BiCGSTAB, IterativeSolver::Method::GMRES}) {
    const RandomPattern rp(150, 200, 61);
    PatternMatrix A(rp.pattern);
    fill_nonsymmetric(A, 1700, 1.2, /*signed_diagonal=*/true);
    const Vec b = random_vector(rp.pattern.n(), 1701);
    IterativeSolver it({.method = method, .rel_tol = 1e-12});
    ASSERT_EQ(it.analyze(rp.pattern), Status::Ok);
    ASSERT_EQ(it.factor(A), Status::Ok) << it.last_error();
    Vec x;
    ASSERT_EQ(it.solve(b, x), Status::Ok) << it.last_error();
    const MatX d = A.to_dense();
    EXPECT_LT((b - d * x).norm(), 1e-12 * b.norm());        // the stated tolerance, checked independently
    EXPECT_LT(max_rel_error(x, dense_solve(A, b)), 1e-10);  // κ ≲ 10 times the tolerance, with margin
    EXPECT_GT(it.stats().iterations, 0);
    EXPECT_EQ(it.stats().iterations, it.last_iterations());
  }
}

TEST(IterativeSolver, SolvesWithTheMatrixOfTheLastFactor) {
  const RandomPattern rp(100, 130, 67);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 1800);
  const PatternMatrix A0 = A;
  IterativeSolver it;
  ASSERT_EQ(it.analyze(rp.pattern), Status::Ok);
  ASSERT_EQ(it.factor(A), Status::Ok);
  fill_nonsymmetric(A, 1801);  // changing A after factor() must not change the operator
  const Vec b = random_vector(rp.pattern.n(), 1802);
  Vec x;
  ASSERT_EQ(it.solve(b, x), Status::Ok) << it.last_error();
  EXPECT_LT(max_rel_error(x, dense_solve(A0, b)), 1e-8);
}

/// Rows of A scaled by 10^(span·(2i/n − 1)): the ILUT factors inherit the scaling, so a
/// left-preconditioned residual ‖M⁻¹ r‖ says little about ‖r‖.
PatternMatrix row_scaled(const PatternMatrix& A, double span) {
  PatternMatrix B = A;
  const auto& p = A.pattern();
  for (int c = 0; c < p.n(); ++c)
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k)
      B.values()[k] *= std::pow(10.0, span * (2.0 * p.row_idx()[k] / p.n() - 1.0));
  return B;
}

TEST(IterativeSolver, ConvergesOnTheTrueResidualNotOnEigensEstimate) {
  const RandomPattern rp(150, 200, 61);
  PatternMatrix A0(rp.pattern);
  fill_nonsymmetric(A0, 1700, 1.2, /*signed_diagonal=*/true);
  const PatternMatrix A = row_scaled(A0, 3.0);  // rows from 1e-3 to 1e3
  const Vec b = random_vector(rp.pattern.n(), 5);
  const MatX d = A.to_dense();
  const IterativeSolver::Options o{
      .method = IterativeSolver::Method::GMRES, .rel_tol = 1e-10, .fill_factor = 20, .drop_tol = 1e-2};
  // Control: Eigen's GMRES alone reports success on its preconditioned residual, far from 1e-10.
  const Eigen::SparseMatrix<double> S = A.view();
  Eigen::GMRES<Eigen::SparseMatrix<double>, Eigen::IncompleteLUT<double>> raw;
  raw.preconditioner().setDroptol(o.drop_tol);
  raw.preconditioner().setFillfactor(o.fill_factor);
  raw.setTolerance(o.rel_tol);
  raw.set_restart(o.restart);
  raw.compute(S);
  const Vec x_raw = raw.solve(b);
  ASSERT_EQ(raw.info(), Eigen::Success);
  ASSERT_GT((b - d * x_raw).norm() / b.norm(), 1e-8);

  IterativeSolver it(o);
  ASSERT_EQ(it.analyze(rp.pattern), Status::Ok);
  ASSERT_EQ(it.factor(A), Status::Ok);
  Vec x;
  ASSERT_EQ(it.solve(b, x), Status::Ok) << it.last_error();
  EXPECT_LE((b - d * x).norm() / b.norm(), 1e-10);

  // Rows from 1e-6 to 1e6: the tolerance is out of reach, and that is reported, not hidden.
  const PatternMatrix A6 = row_scaled(A0, 6.0);
  ASSERT_EQ(it.factor(A6), Status::Ok);
  EXPECT_EQ(it.solve(b, x), Status::Recoverable);
  EXPECT_GT((b - A6.to_dense() * x).norm() / b.norm(), 1e-10);
}

TEST(IterativeSolver, NoConvergenceInOneIterationIsRecoverable) {
  const RandomPattern rp(150, 250, 71);
  PatternMatrix A(rp.pattern);
  fill_nonsymmetric(A, 1900, 0.3, /*signed_diagonal=*/true);  // weakly dominant
  const Vec b = random_vector(rp.pattern.n(), 1901);
  for (auto method : {IterativeSolver::Method::BiCGSTAB, IterativeSolver::Method::GMRES}) {
    // A crude preconditioner (most fill dropped) and a single iteration.
    IterativeSolver it(
        {.method = method, .rel_tol = 1e-10, .max_iters = 1, .fill_factor = 1, .drop_tol = 0.5});
    ASSERT_EQ(it.analyze(rp.pattern), Status::Ok);
    ASSERT_EQ(it.factor(A), Status::Ok);
    Vec x;
    EXPECT_EQ(it.solve(b, x), Status::Recoverable);
    EXPECT_NE(it.last_error().find("residual"), std::string::npos) << it.last_error();
    EXPECT_GT(it.last_residual(), 1e-10);
    EXPECT_NEAR(it.last_residual(), (b - A.to_dense() * x).norm() / b.norm(), 1e-12);
    EXPECT_LE(it.stats().iterations, 1);
  }
}

// ---------------------------------------------------------------------------------------------
// All solvers through the factory

class LinearSolverConformance : public ::testing::TestWithParam<std::string_view> {};

TEST_P(LinearSolverConformance, SolvesSpdSystemAndCounts) {
  const RandomPattern rp(120, 160, 79);
  PatternMatrix A(rp.pattern);
  fill_spd(A, 2000);
  const Vec b = random_vector(rp.pattern.n(), 2001);
  auto s = make_linear_solver(GetParam());
  EXPECT_EQ(s->name(), GetParam());
  Vec x;
  EXPECT_NE(s->solve(b, x), Status::Ok);  // nothing factored yet
  ASSERT_EQ(s->analyze(rp.pattern), Status::Ok);
  ASSERT_EQ(s->factor(A), Status::Ok) << s->last_error();
  ASSERT_EQ(s->solve(b, x), Status::Ok) << s->last_error();
  ASSERT_EQ(s->solve(2.0 * b, x), Status::Ok) << s->last_error();
  EXPECT_LT(max_rel_error(x, 2.0 * dense_solve(A, b)), 1e-8);
  EXPECT_EQ(s->stats().analyses, 1);
  EXPECT_EQ(s->stats().factorizations, 1);
  EXPECT_EQ(s->stats().solves, 2);
  EXPECT_EQ(s->symmetric(), GetParam() == "symmetric");
}

TEST_P(LinearSolverConformance, NonFiniteEntryIsRecoverableAndNamed) {
  const RandomPattern rp(60, 80, 81);
  const SparsityPattern& p = rp.pattern;
  PatternMatrix A(p);
  fill_spd(A, 2100);
  // A lower-triangle entry (the symmetric solver reads only those): the first one below the
  // diagonal in a column past the first.
  int row = -1, col = -1;
  for (int c = 1; c < p.n() && row < 0; ++c)
    for (int r = c + 1; r < p.n(); ++r)
      if (p.slot(r, c) >= 0) {
        row = r, col = c;
        break;
      }
  ASSERT_GE(row, 0);
  const double good = A.values()[p.slot(row, col)];
  A.values()[p.slot(row, col)] = std::numeric_limits<double>::infinity();
  auto s = make_linear_solver(GetParam());
  ASSERT_EQ(s->analyze(p), Status::Ok);
  EXPECT_EQ(s->factor(A), Status::Recoverable);
  const std::string at = "at (" + std::to_string(row) + ", " + std::to_string(col) + ")";
  EXPECT_NE(s->last_error().find("non-finite matrix entry"), std::string::npos) << s->last_error();
  EXPECT_NE(s->last_error().find(at), std::string::npos) << s->last_error() << " (expected " << at << ")";
  Vec x;
  EXPECT_NE(s->solve(random_vector(p.n(), 2101), x), Status::Ok);  // no factorization to solve with
  A.values()[p.slot(row, col)] = good;                             // and it recovers
  EXPECT_EQ(s->factor(A), Status::Ok) << s->last_error();
}

TEST_P(LinearSolverConformance, AForeignPatternOfTheAnalyzedSizeIsRefusedAndACopyAccepted) {
  // Two 4-DOF patterns with 8 entries each, coupling (0, 1), (2, 3) and (0, 2), (1, 3), and a
  // second object with a's structure. A direct solver's analysis holds for a's structure only; the
  // iterative solver builds its preconditioner from each matrix and takes any pattern.
  const SparsityPattern a = SparsityPattern::from_elements(4, {{0, 1}, {2, 3}});
  const SparsityPattern b = SparsityPattern::from_elements(4, {{0, 2}, {1, 3}});
  const SparsityPattern a_copy = SparsityPattern::from_elements(4, {{2, 3}, {0, 1}});
  // (0, 1), (0, 2): 8 entries too, but 3, 2, 2, 1 per column against a's 2 in each.
  const SparsityPattern c = SparsityPattern::from_elements(4, {{0, 1}, {0, 2}});
  ASSERT_EQ(a.nnz(), b.nnz());
  ASSERT_EQ(a.nnz(), c.nnz());
  auto diagonally_dominant = [](const SparsityPattern& p) {
    PatternMatrix M(p);
    for (int c = 0; c < p.n(); ++c)
      for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k)
        M.values()[k] = p.row_idx()[k] == c ? 4.0 : -1.0;
    return M;
  };
  const PatternMatrix B = diagonally_dominant(b), C = diagonally_dominant(c),
                      A_copy = diagonally_dominant(a_copy);
  auto s = make_linear_solver(GetParam());
  ASSERT_EQ(s->analyze(a), Status::Ok);
  const Vec rhs = random_vector(4, 2200);
  Vec x;
  ASSERT_EQ(s->factor(A_copy), Status::Ok) << s->last_error();
  ASSERT_EQ(s->solve(rhs, x), Status::Ok) << s->last_error();
  EXPECT_LT(max_rel_error(x, dense_solve(A_copy, rhs)), 1e-8);
  if (GetParam() == "iterative") {
    ASSERT_EQ(s->factor(B), Status::Ok) << s->last_error();
    ASSERT_EQ(s->solve(rhs, x), Status::Ok) << s->last_error();
    EXPECT_LT(max_rel_error(x, dense_solve(B, rhs)), 1e-8);
  } else {
    EXPECT_EQ(s->factor(B), Status::Fatal);
    // The first entry of b's column 0 below the diagonal is (2, 0), a's (1, 0).
    EXPECT_NE(s->last_error().find("entry (2, 0) where the analyzed one"), std::string::npos)
        << s->last_error();
    EXPECT_NE(s->solve(rhs, x), Status::Ok);  // nothing factored to solve with
    EXPECT_EQ(s->factor(C), Status::Fatal);
    EXPECT_NE(s->last_error().find("3 entries in column 0 where the analyzed one"), std::string::npos)
        << s->last_error();
    // The analyzed object itself, assigned another structure of its size (its arrays keep their
    // buffers, so neither the object's nor the arrays' addresses tell): refused too.
    SparsityPattern reused = a;
    ASSERT_EQ(s->analyze(reused), Status::Ok);
    ASSERT_EQ(s->factor(A_copy), Status::Ok) << s->last_error();
    const int* buffer = reused.row_idx().data();
    reused = b;
    ASSERT_EQ(reused.row_idx().data(), buffer);
    EXPECT_EQ(s->factor(diagonally_dominant(reused)), Status::Fatal);
    EXPECT_NE(s->last_error().find("entry (2, 0) where the analyzed one"), std::string::npos)
        << s->last_error();
  }
}

INSTANTIATE_TEST_SUITE_P(LinearSolvers, LinearSolverConformance, ::testing::ValuesIn(linear_solver_names),
                         [](const auto& info) { return std::string(info.param); });

TEST(LinearSolverFactory, RejectsAnUnknownNameNamingTheChoices) {
  try {
    make_linear_solver("superlu");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'superlu'"), std::string::npos) << what;
    for (auto n : linear_solver_names) EXPECT_NE(what.find(n), std::string::npos) << what;
  }
  EXPECT_THROW(make_linear_solver(""), InputError);
  EXPECT_THROW(make_linear_solver("KLU"), InputError);  // names are case-sensitive
}

}  // namespace
}  // namespace para
