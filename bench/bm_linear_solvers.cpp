// Sparse linear solvers on the matrix an implicit step factors: J = ∂r/∂u + 200 ∂r/∂v + 4e4 M of
// the demo scene (Newmark β = ¼, γ = ½ at Δt = 0.01 s), at small random u and v. KLU's phases
// are timed separately (analyze, full factor, refactor, solve); the symmetric (CHOLMOD) and
// iterative (BiCGSTAB/GMRES + ILUT) solvers as factor + solve. The symmetric solver gets J without
// the follower-pressure load stiffness (JacobianCoeffs::load_stiffness = false), as in a run.
// At random u the flat membrane has compressed elements, whose negative geometric stiffness
// outweighs 4e4 M out of plane: J is indefinite, so LLᵀ runs on J at u = 0 (SPD) instead. Its cost
// does not depend on the values (no pivoting), so the LDLᵀ and LLᵀ times compare.
// Counters: dofs, nnz; rel_residual = ‖J x − b‖₂/‖b‖₂ of the last solve where J is the matrix
// the solver was given (for the symmetric solver: its symmetric lower-triangle matrix).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>

#include "demo_scene.hpp"
#include "para/fe/structural_model.hpp"
#include "para/solve/iterative_solver.hpp"
#include "para/solve/klu_solver.hpp"
#include "para/solve/symmetric_solver.hpp"

namespace para {
namespace {

struct Fixture {
  StructuralModel model;
  PatternMatrix J;      ///< full Jacobian (nonsymmetric)
  PatternMatrix J_sym;  ///< without the load stiffness, for the symmetric solver
  PatternMatrix J_spd;  ///< J_sym at u = 0: symmetric positive definite, for LLᵀ
  Vec b;

  explicit Fixture(int cells)
      : model(demo_scene({.cells = cells})),
        J(model.pattern()),
        J_sym(model.pattern()),
        J_spd(model.pattern()) {
    const int n = model.n_dofs();
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    Vec u(n), v(n), a = Vec::Zero(n);
    for (int i = 0; i < n; ++i) {
      u[i] = 1e-4 * unit(rng);  // m (elements are 0.05 m at 40 cells)
      v[i] = 1e-2 * unit(rng);  // m/s
    }
    const JacobianCoeffs c{1.0, 200.0, 4e4};
    if (model.jacobian(0.4, u, v, a, c, J) != Status::Ok) throw std::runtime_error("bench: jacobian failed");
    JacobianCoeffs cs = c;
    cs.load_stiffness = false;
    if (model.jacobian(0.4, u, v, a, cs, J_sym) != Status::Ok ||
        model.jacobian(0.4, Vec::Zero(n), v, a, cs, J_spd) != Status::Ok)
      throw std::runtime_error("bench: jacobian failed");
    b.resize(n);
    for (int i = 0; i < n; ++i) b[i] = unit(rng);  // N
  }
};

/// Built once per size, outside every timed loop.
Fixture& fixture(int cells) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& f = cache[cells];
  if (!f) f = std::make_unique<Fixture>(cells);
  return *f;
}

void counters(benchmark::State& st, const Fixture& f) {
  st.counters["dofs"] = f.model.n_dofs();
  st.counters["nnz"] = f.model.pattern().nnz();
}

double rel_residual(const PatternMatrix& A, const Vec& x, const Vec& b) {
  Vec y;
  A.multiply(x, y);
  return (y - b).norm() / b.norm();
}

/// The symmetric matrix the symmetric solver sees: A's lower triangle mirrored.
PatternMatrix lower_symmetrized(const PatternMatrix& A) {
  PatternMatrix S(A.pattern());
  const auto& p = A.pattern();
  for (int c = 0; c < p.n(); ++c)
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k) {
      const int r = p.row_idx()[k];
      const double v = r >= c ? A.values()[k] : A.values()[p.slot(c, r)];
      S.values()[k] = v;
    }
  return S;
}

void BM_KluAnalyze(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    KluSolver klu;
    benchmark::DoNotOptimize(klu.analyze(f.model.pattern()));
  }
  counters(st, f);
}

void BM_KluFactor(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  KluSolver klu({.reuse_pivots = false});
  klu.analyze(f.model.pattern());
  for (auto _ : st) {
    if (klu.factor(f.J) != Status::Ok) st.SkipWithError(klu.last_error().c_str());
  }
  counters(st, f);
  st.counters["rcond"] = klu.last_rcond();
}

void BM_KluRefactor(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  KluSolver klu;
  klu.analyze(f.model.pattern());
  klu.factor(f.J);
  for (auto _ : st) {
    if (klu.factor(f.J) != Status::Ok) st.SkipWithError(klu.last_error().c_str());
  }
  counters(st, f);
  st.counters["rcond"] = klu.last_rcond();
  st.counters["full_factorizations"] = klu.stats().full_factorizations;
}

void BM_KluSolve(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  KluSolver klu;
  klu.analyze(f.model.pattern());
  klu.factor(f.J);
  Vec x(f.model.n_dofs());
  for (auto _ : st) {
    benchmark::DoNotOptimize(klu.solve(f.b, x));
    benchmark::ClobberMemory();
  }
  counters(st, f);
  st.counters["rel_residual"] = rel_residual(f.J, x, f.b);
}

template <SymmetricSolver::Kind kind>
void BM_SymmetricFactorSolve(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  const PatternMatrix& A = kind == SymmetricSolver::Kind::Llt ? f.J_spd : f.J_sym;
  SymmetricSolver chol({.kind = kind});
  chol.analyze(f.model.pattern());
  Vec x(f.model.n_dofs());
  for (auto _ : st) {
    if (chol.factor(A) != Status::Ok || chol.solve(f.b, x) != Status::Ok) {
      st.SkipWithError(chol.last_error().c_str());
      break;
    }
  }
  counters(st, f);
  st.counters["negative_pivots"] = chol.last_negative_pivots();
  st.counters["rel_residual"] = rel_residual(lower_symmetrized(A), x, f.b);
}

template <IterativeSolver::Method method>
void BM_IterativeFactorSolve(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  IterativeSolver it({.method = method});
  it.analyze(f.model.pattern());
  Vec x(f.model.n_dofs());
  for (auto _ : st) {
    if (it.factor(f.J) != Status::Ok || it.solve(f.b, x) != Status::Ok) {
      st.SkipWithError(it.last_error().c_str());
      break;
    }
  }
  counters(st, f);
  st.counters["krylov_iters"] = it.last_iterations();
  st.counters["rel_residual"] = it.last_residual();
}

// 20 cells: ~1300 DOFs; 40 cells: ~5000 DOFs.
#define PARA_SIZES ->Arg(20)->Arg(40)->ArgName("cells")->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_KluAnalyze) PARA_SIZES;
BENCHMARK(BM_KluFactor) PARA_SIZES;
BENCHMARK(BM_KluRefactor) PARA_SIZES;
BENCHMARK(BM_KluSolve) PARA_SIZES;
BENCHMARK(BM_SymmetricFactorSolve<SymmetricSolver::Kind::Ldlt>) PARA_SIZES;
BENCHMARK(BM_SymmetricFactorSolve<SymmetricSolver::Kind::Llt>) PARA_SIZES;
BENCHMARK(BM_IterativeFactorSolve<IterativeSolver::Method::BiCGSTAB>) PARA_SIZES;
BENCHMARK(BM_IterativeFactorSolve<IterativeSolver::Method::GMRES>) PARA_SIZES;
#undef PARA_SIZES

}  // namespace
}  // namespace para
