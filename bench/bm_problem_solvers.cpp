// The sparse linear solvers on the three parachute problems' own Jacobians, the matrices their
// implicit runs factor: J = ∂r/∂u + c_v ∂r/∂v + c_a M with Newmark's c_v = γ/(βΔt),
// c_a = 1/(βΔt²) (γ = ½, β = ¼) at the problem's step, at the initial state (u = 0, the problem's
// v, a = 0). The values hardly matter to the cost (the mass term dominates the diagonal, so no
// solver pivots off it); the pattern does. Per matrix: KLU refactor (the pivot order kept, what a
// run does after its first step), KLU full factor, UMFPACK numeric on a kept analysis, CHOLMOD
// supernodal LLᵀ on J without the load stiffness (what the symmetric solver would factor; SPD at
// this state), MUMPS numeric on a kept analysis, and each one's solve; for comparison SuperLU
// (comparison_solvers.hpp); the SuperLU and MUMPS factorizations checked by their solve's
// backward error. Counters: dofs, nnz, flops (the
// solver's own count), lu_nnz. Which BLAS UMFPACK, CHOLMOD and MUMPS get is the system's
// (scripts/setup.sh installs the serial OpenBLAS). The process keeps large blocks in its heap, as
// parabench does (src/app/parabench.cpp): the solvers that allocate their factors anew each time
// are timed as a run sees them.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "comparison_solvers.hpp"
#include "para/fe/structural_model.hpp"
#include "para/solve/klu_solver.hpp"
#include "para/solve/mumps_solver.hpp"
#include "para/solve/symmetric_solver.hpp"
#include "para/solve/umfpack_solver.hpp"
#include "problem_registry.hpp"

namespace para {
namespace {

struct ProblemMatrix {
  std::unique_ptr<Model> model;
  PatternMatrix J, J_sym;
  Vec b;
};

/// name: a problem ("ringslot", "cross", "parafoil": the defaults), with "_smoke" its smoke variant,
/// with "@H" its mesh_size H (m).
ProblemMatrix& problem_matrix(const std::string& name) {
  static std::map<std::string, std::unique_ptr<ProblemMatrix>> cache;
  auto& pm = cache[name];
  if (pm) return *pm;
  ParamSet given;
  std::string problem = name;
  if (name.ends_with("_smoke")) {
    problem = name.substr(0, name.size() - 6);
    given["smoke"] = "true";
  } else if (const auto at = name.find('@'); at != std::string::npos) {
    problem = name.substr(0, at);
    given["mesh_size"] = name.substr(at + 1);
  }
  const auto p = problems().make(problem, given);
  pm = std::make_unique<ProblemMatrix>();
  pm->model = p->make_model();
  const Model& m = *pm->model;
  const State s0 = p->initial_state(m);
  const double h = p->time_span().dt, beta = 0.25, gamma = 0.5;
  const JacobianCoeffs c{1.0, gamma / (beta * h), 1.0 / (beta * h * h)};
  pm->J = PatternMatrix(m.pattern());
  pm->J_sym = PatternMatrix(m.pattern());
  const Vec a = Vec::Zero(m.n_dofs());
  JacobianCoeffs cs = c;
  cs.load_stiffness = false;
  if (m.jacobian(s0.t, s0.u, s0.v, a, c, pm->J) != Status::Ok ||
      m.jacobian(s0.t, s0.u, s0.v, a, cs, pm->J_sym) != Status::Ok)
    throw std::runtime_error("bench: jacobian of " + name + " failed");
  pm->b = Vec::LinSpaced(m.n_dofs(), -1.0, 1.0);  // N
  return *pm;
}

const char* const matrices[] = {"cross_smoke",  "cross",        "cross@0.05",    "parafoil",
                                "parafoil@0.2", "parafoil@0.1", "parafoil@0.07", "ringslot_smoke",
                                "ringslot",     "ringslot@0.05"};

[[maybe_unused]] const bool heap_kept = [] {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  return true;
}();

/// x = J⁻¹ b with the factors at hand (true on success).
bool solved(bench::SuperLu& s, const Vec& b, Vec& x) {
  return s.solve(b, x);
}
bool solved(LinearSolver& s, const Vec& b, Vec& x) {
  return s.solve(b, x) == Status::Ok;
}

/// A factorization checked by its solve: the normwise backward error
/// ‖J x − b‖∞ / (‖ |J| |x| ‖∞ + ‖b‖∞) ≤ 1e-12 (false with the value in error).
template <class Solver>
bool solves_accurately(Solver& solver, const ProblemMatrix& pm, std::string& error) {
  Vec x;
  if (!solved(solver, pm.b, x)) {
    error = "solve failed";
    return false;
  }
  const SparsityPattern& p = pm.model->pattern();
  const auto v = pm.J.values();
  Vec r = -pm.b, scale = Vec::Zero(p.n());
  for (int c = 0; c < p.n(); ++c)
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k) {
      r[p.row_idx()[k]] += v[k] * x[c];
      scale[p.row_idx()[k]] += std::abs(v[k] * x[c]);
    }
  const double eta =
      r.lpNorm<Eigen::Infinity>() / (scale.lpNorm<Eigen::Infinity>() + pm.b.lpNorm<Eigen::Infinity>());
  if (eta <= 1e-12) return true;
  error = "backward error " + std::to_string(eta);
  return false;
}

void counters(benchmark::State& st, const ProblemMatrix& pm) {
  st.counters["dofs"] = pm.model->n_dofs();
  st.counters["nnz"] = pm.model->pattern().nnz();
  st.SetLabel(matrices[st.range(0)]);
}

void BM_ProblemKluRefactor(benchmark::State& st) {
  ProblemMatrix& pm = problem_matrix(matrices[st.range(0)]);
  KluSolver klu;
  klu.analyze(pm.model->pattern());
  klu.factor(pm.J);
  for (auto _ : st)
    if (klu.factor(pm.J) != Status::Ok) st.SkipWithError(klu.last_error().c_str());
  counters(st, pm);
  st.counters["est_flops"] = klu.estimated_flops();
  st.counters["est_flops_per_lu"] = klu.estimated_flops() / klu.estimated_lu_nnz();
}

void BM_ProblemKluFactor(benchmark::State& st) {
  ProblemMatrix& pm = problem_matrix(matrices[st.range(0)]);
  KluSolver klu({.reuse_pivots = false});
  klu.analyze(pm.model->pattern());
  for (auto _ : st)
    if (klu.factor(pm.J) != Status::Ok) st.SkipWithError(klu.last_error().c_str());
  counters(st, pm);
}

template <int ordering>
void BM_ProblemUmfpackFactor(benchmark::State& st) {
  ProblemMatrix& pm = problem_matrix(matrices[st.range(0)]);
  UmfpackSolver umf({.ordering = ordering});
  umf.analyze(pm.model->pattern());
  for (auto _ : st)
    if (umf.factor(pm.J) != Status::Ok) st.SkipWithError(umf.last_error().c_str());
  counters(st, pm);
  st.counters["flops"] = umf.last_flops();
  st.counters["lu_nnz"] = umf.last_lu_nnz();
}

void BM_ProblemCholmodLltFactor(benchmark::State& st) {
  ProblemMatrix& pm = problem_matrix(matrices[st.range(0)]);
  SymmetricSolver chol({.kind = SymmetricSolver::Kind::Llt});
  chol.analyze(pm.model->pattern());
  for (auto _ : st)
    if (chol.factor(pm.J_sym) != Status::Ok) {
      st.SkipWithError(chol.last_error().c_str());
      break;
    }
  counters(st, pm);
}

/// SuperLU with the given column ordering; after the first factorization either pivoting anew
/// (SamePattern) or keeping its row order (SamePattern_SameRowPerm). Diagonal pivot threshold
/// 0.001, KLU's default tolerance.
template <colperm_t ordering, fact_t refactor>
void BM_ProblemSuperluFactor(benchmark::State& st) {
  ProblemMatrix& pm = problem_matrix(matrices[st.range(0)]);
  bench::SuperLu slu(pm.model->pattern(), ordering, refactor, 1e-3);
  std::string error;
  if (!slu.factor(pm.J.values(), error) || !solves_accurately(slu, pm, error)) {
    st.SkipWithError(error.c_str());
    return;
  }
  for (auto _ : st)
    if (!slu.factor(pm.J.values(), error)) {
      st.SkipWithError(error.c_str());
      break;
    }
  if (!solves_accurately(slu, pm, error)) st.SkipWithError(error.c_str());
  counters(st, pm);
  st.counters["flops"] = slu.flops();
  st.counters["lu_nnz"] = slu.lu_nnz();
}

/// The solve loop on factors already computed (KLU, UMFPACK, MUMPS or SuperLU: solve(b, x)).
template <class Factors>
void time_solves(benchmark::State& st, ProblemMatrix& pm, Factors& factors) {
  Vec x;
  for (auto _ : st) benchmark::DoNotOptimize(factors.solve(pm.b, x));
  counters(st, pm);
}

void BM_ProblemSuperluSolve(benchmark::State& st) {
  ProblemMatrix& pm = problem_matrix(matrices[st.range(0)]);
  bench::SuperLu slu(pm.model->pattern(), MMD_AT_PLUS_A, SamePattern_SameRowPerm, 1e-3);
  std::string error;
  if (!slu.factor(pm.J.values(), error)) {
    st.SkipWithError(error.c_str());
    return;
  }
  time_solves(st, pm, slu);
}

/// A solve with the factors of the problem's matrix (KLU, UMFPACK or MUMPS).
template <class Solver>
void BM_ProblemSolve(benchmark::State& st) {
  ProblemMatrix& pm = problem_matrix(matrices[st.range(0)]);
  Solver solver;
  solver.analyze(pm.model->pattern());
  if (solver.factor(pm.J) != Status::Ok) {
    st.SkipWithError(solver.last_error().c_str());
    return;
  }
  time_solves(st, pm, solver);
}

/// MUMPS' numeric factorization on a kept analysis, with ICNTL(7) = ordering.
template <int ordering>
void BM_ProblemMumpsFactor(benchmark::State& st) {
  ProblemMatrix& pm = problem_matrix(matrices[st.range(0)]);
  MumpsSolver mumps({.ordering = ordering});
  if (mumps.analyze(pm.model->pattern()) != Status::Ok) {
    st.SkipWithError(mumps.last_error().c_str());
    return;
  }
  for (auto _ : st)
    if (mumps.factor(pm.J) != Status::Ok) {
      st.SkipWithError(mumps.last_error().c_str());
      break;
    }
  std::string error;
  if (!solves_accurately(mumps, pm, error)) st.SkipWithError(error.c_str());
  counters(st, pm);
  st.counters["flops"] = mumps.last_flops();
  st.counters["lu_nnz"] = mumps.last_lu_nnz();
}

#define PARA_MATRICES ->DenseRange(0, 9)->ArgName("matrix")->Unit(benchmark::kMillisecond)
BENCHMARK(BM_ProblemKluRefactor) PARA_MATRICES;
BENCHMARK(BM_ProblemKluFactor) PARA_MATRICES;
BENCHMARK(BM_ProblemSolve<KluSolver>) PARA_MATRICES;
BENCHMARK(BM_ProblemUmfpackFactor<1>) PARA_MATRICES;
BENCHMARK(BM_ProblemUmfpackFactor<3>) PARA_MATRICES;
BENCHMARK(BM_ProblemSolve<UmfpackSolver>) PARA_MATRICES;
BENCHMARK(BM_ProblemCholmodLltFactor) PARA_MATRICES;
BENCHMARK(BM_ProblemSuperluFactor<MMD_AT_PLUS_A, SamePattern_SameRowPerm>) PARA_MATRICES;
BENCHMARK(BM_ProblemSuperluFactor<MMD_AT_PLUS_A, SamePattern>) PARA_MATRICES;
BENCHMARK(BM_ProblemSuperluFactor<COLAMD, SamePattern>) PARA_MATRICES;
BENCHMARK(BM_ProblemSuperluSolve) PARA_MATRICES;
BENCHMARK(BM_ProblemMumpsFactor<0>) PARA_MATRICES;
BENCHMARK(BM_ProblemMumpsFactor<7>) PARA_MATRICES;
BENCHMARK(BM_ProblemSolve<MumpsSolver>) PARA_MATRICES;
#undef PARA_MATRICES

}  // namespace
}  // namespace para
