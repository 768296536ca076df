// PreconditionedGmres against closed forms: GMRES is exact after as many iterations as A M⁻¹ has
// distinct eigenvalues (the degree of its minimal polynomial), one iteration with M = A, and its
// residual bound is checked on the true residual b − A x computed here.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "para/solve/klu_solver.hpp"
#include "para/solve/preconditioned_gmres.hpp"

namespace para {
namespace {

/// A banded nonsymmetric (convection–diffusion-like) pattern of n unknowns: tridiagonal plus a
/// coupling of i to i ± 7; values set by the caller.
SparsityPattern banded_pattern(int n) {
  std::vector<ElementDofs> blocks;
  for (int i = 0; i + 1 < n; ++i) blocks.push_back({i, i + 1});
  for (int i = 0; i + 7 < n; ++i) blocks.push_back({i, i + 7});
  return SparsityPattern::from_elements(n, blocks);
}

void fill_nonsymmetric(PatternMatrix& A, double perturbation) {
  const auto& p = A.pattern();
  const auto cp = p.col_ptr();
  const auto ri = p.row_idx();
  auto v = A.values();
  for (int c = 0; c < p.n(); ++c)
    for (int k = cp[c]; k < cp[c + 1]; ++k) {
      const int r = ri[k];
      const double base = r == c ? 4.0 + 0.01 * r : (r < c ? -1.3 : -0.6) / (1 + std::abs(r - c) / 7);
      v[k] = base * (1 + perturbation * std::sin(0.37 * r + 1.1 * c));
    }
}

double true_relative_residual(const PatternMatrix& A, const Vec& b, const Vec& x) {
  Vec Ax;
  A.multiply(x, Ax);
  return (b - Ax).norm() / b.norm();
}

/// KLU factors of A (the preconditioner M).
std::unique_ptr<KluSolver> factors_of(const PatternMatrix& A) {
  auto M = std::make_unique<KluSolver>();
  EXPECT_EQ(M->analyze(A.pattern()), Status::Ok);
  EXPECT_EQ(M->factor(A), Status::Ok);
  return M;
}

Vec rhs(int n) {
  Vec b(n);
  for (int i = 0; i < n; ++i) b[i] = std::cos(0.21 * i) + 0.1 * i / n;
  return b;
}

TEST(PreconditionedGmres, WithTheExactFactorsItIsOneIteration) {
  const int n = 120;
  const SparsityPattern p = banded_pattern(n);
  PatternMatrix A(p);
  fill_nonsymmetric(A, 0.0);
  const auto M = factors_of(A);
  PreconditionedGmres gmres;
  const Vec b = rhs(n);
  Vec x, direct;
  const auto r = gmres.solve(A, *M, b, x, 1e-12, 10);
  ASSERT_TRUE(r.converged) << r.error;
  EXPECT_EQ(r.iterations, 1);
  ASSERT_EQ(M->solve(b, direct), Status::Ok);
  EXPECT_LT((x - direct).norm(), 1e-13 * direct.norm());
}

TEST(PreconditionedGmres, OnOldFactorsItMeetsItsBoundOnTheTrueResidual) {
  const int n = 300;
  const SparsityPattern p = banded_pattern(n);
  PatternMatrix A(p), A_old(p);
  fill_nonsymmetric(A, 0.05);     // the matrix of the solve ...
  fill_nonsymmetric(A_old, 0.0);  // ... and the one the factors are of (5 % away)
  const auto M = factors_of(A_old);
  PreconditionedGmres gmres;
  const Vec b = rhs(n);
  Vec x;
  for (const double tol : {1e-4, 1e-8, 1e-12}) {
    const auto r = gmres.solve(A, *M, b, x, tol, 60);
    ASSERT_TRUE(r.converged) << r.error << " tol " << tol;
    EXPECT_GT(r.iterations, 1) << tol;
    EXPECT_LE(r.relative_residual, tol);
    // The rotated residual is the true one (to round-off relative to ‖b‖).
    EXPECT_LE(true_relative_residual(A, b, x), tol * 1.01 + 1e-14) << tol;
  }
  // Too few vectors: not converged, the achieved residual reported above the tolerance.
  const auto short_run = gmres.solve(A, *M, b, x, 1e-12, 2);
  EXPECT_FALSE(short_run.converged);
  EXPECT_EQ(short_run.iterations, 2);
  EXPECT_GT(short_run.relative_residual, 1e-12);
}

TEST(PreconditionedGmres, IsExactAfterAsManyIterationsAsAMinvHasEigenvalues) {
  // A = diag(d) with d from {1, 2.5, 4} and M = I: the minimal polynomial of A M⁻¹ has degree 3,
  // so GMRES's third iterate is A⁻¹ b (the residual at round-off) and its second is not.
  const int n = 60;
  const SparsityPattern p = SparsityPattern::from_elements(n, {});
  PatternMatrix A(p), I(p);
  const double d[3] = {1.0, 2.5, 4.0};
  for (int i = 0; i < n; ++i) {
    A.values()[p.slot(i, i)] = d[i % 3];
    I.values()[p.slot(i, i)] = 1.0;
  }
  const auto M = factors_of(I);
  PreconditionedGmres gmres;
  const Vec b = rhs(n);
  Vec x;
  const auto two = gmres.solve(A, *M, b, x, 1e-13, 2);
  EXPECT_FALSE(two.converged);
  EXPECT_GT(two.relative_residual, 1e-3);
  const auto r = gmres.solve(A, *M, b, x, 1e-13, 10);
  ASSERT_TRUE(r.converged) << r.error;
  EXPECT_EQ(r.iterations, 3);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], b[i] / d[i % 3], 1e-13) << i;
}

TEST(PreconditionedGmres, AZeroRightHandSideIsZeroAndANonFiniteOneIsRefused) {
  const int n = 10;
  const SparsityPattern p = banded_pattern(n);
  PatternMatrix A(p);
  fill_nonsymmetric(A, 0.0);
  const auto M = factors_of(A);
  PreconditionedGmres gmres;
  Vec x = Vec::Ones(n);
  const auto zero = gmres.solve(A, *M, Vec::Zero(n), x, 1e-10, 5);
  EXPECT_TRUE(zero.converged);
  EXPECT_EQ(zero.iterations, 0);
  EXPECT_EQ(x, Vec::Zero(n));
  Vec b = rhs(n);
  b[3] = std::nan("");
  const auto bad = gmres.solve(A, *M, b, x, 1e-10, 5);
  EXPECT_FALSE(bad.converged);
  EXPECT_NE(bad.error.find("non-finite"), std::string::npos) << bad.error;
}

TEST(PreconditionedGmres, ABreakdownAndNoVectorsAreReportedNotConverged) {
  // A = 0 with M = I: A M⁻¹ b = 0, the first Hessenberg column vanishes: a breakdown, named.
  const int n = 8;
  const SparsityPattern p = SparsityPattern::from_elements(n, {});
  PatternMatrix zero(p), I(p);
  for (int i = 0; i < n; ++i) I.values()[p.slot(i, i)] = 1.0;
  const auto M = factors_of(I);
  PreconditionedGmres gmres;
  Vec x;
  const auto broken = gmres.solve(zero, *M, rhs(n), x, 1e-10, 5);
  EXPECT_FALSE(broken.converged);
  EXPECT_NE(broken.error.find("breakdown"), std::string::npos) << broken.error;
  const auto none = gmres.solve(I, *M, rhs(n), x, 0.5, 0);
  EXPECT_FALSE(none.converged);
  EXPECT_NE(none.error.find("max_iters"), std::string::npos) << none.error;
}

}  // namespace
}  // namespace para
