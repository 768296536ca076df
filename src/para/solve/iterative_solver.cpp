#include "para/solve/iterative_solver.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unsupported/Eigen/IterativeSolvers>

#include "para/solve/matrix_checks.hpp"

namespace para {

namespace {

using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using Ilut = Eigen::IncompleteLUT<double, int>;
using solver_detail::non_finite_entry;
using solver_detail::sci;

}  // namespace

struct IterativeSolver::Krylov {
  Eigen::BiCGSTAB<SpMat, Ilut> bicgstab;
  Eigen::GMRES<SpMat, Ilut> gmres;
};

IterativeSolver::IterativeSolver() : IterativeSolver(Options{}) {}

IterativeSolver::IterativeSolver(Options o) : opt_(o), krylov_(std::make_unique<Krylov>()) {
  auto setup = [&](auto& s) {
    s.setTolerance(opt_.rel_tol);
    s.setMaxIterations(opt_.max_iters);
    s.preconditioner().setDroptol(opt_.drop_tol);
    s.preconditioner().setFillfactor(opt_.fill_factor);
  };
  setup(krylov_->bicgstab);
  setup(krylov_->gmres);
  krylov_->gmres.set_restart(opt_.restart);
}

IterativeSolver::~IterativeSolver() = default;

Status IterativeSolver::fail(Status s, std::string msg) {
  error_ = std::string(opt_.method == Method::GMRES ? "GMRES" : "BiCGSTAB") + "+ILUT: " + std::move(msg);
  return s;
}

Status IterativeSolver::analyze(const SparsityPattern& p) {
  error_.clear();
  factored_ = false;
  n_ = p.n();
  nnz_ = p.nnz();
  values_.assign(nnz_, 0.0);
  r_.resize(n_);
  const Eigen::Map<const SpMat> A(n_, n_, nnz_, p.col_ptr().data(), p.row_idx().data(), values_.data());
  if (opt_.method == Method::GMRES)
    krylov_->gmres.analyzePattern(A);
  else
    krylov_->bicgstab.analyzePattern(A);
  ++stats_.analyses;
  pattern_ = &p;
  return Status::Ok;
}

Status IterativeSolver::factor(const PatternMatrix& A) {
  error_.clear();
  factored_ = false;
  if (!pattern_) return fail(Status::Fatal, "factor() before analyze()");
  const SparsityPattern& p = A.pattern();
  if (&p != pattern_ && (p.n() != n_ || p.nnz() != nnz_))
    return fail(Status::Fatal, "factor(): matrix pattern (n = " + std::to_string(p.n()) +
                                   ", nnz = " + std::to_string(p.nnz()) +
                                   ") differs from the analyzed one (n = " + std::to_string(n_) +
                                   ", nnz = " + std::to_string(nnz_) + ")");
  pattern_ = &p;
  if (const auto bad = non_finite_entry(A)) return fail(Status::Recoverable, *bad);
  const auto v = A.values();
  std::copy(v.begin(), v.end(), values_.begin());
  ++stats_.factorizations;
  const Eigen::Map<const SpMat> Ac(n_, n_, nnz_, p.col_ptr().data(), p.row_idx().data(), values_.data());
  const Eigen::ComputationInfo info = opt_.method == Method::GMRES ? krylov_->gmres.factorize(Ac).info()
                                                                   : krylov_->bicgstab.factorize(Ac).info();
  if (info != Eigen::Success) return fail(Status::Recoverable, "ILUT failed (a zero row: singular matrix)");
  factored_ = true;
  return Status::Ok;
}

Status IterativeSolver::solve(const Vec& b, Vec& x) {
  error_.clear();
  if (!factored_) return fail(Status::Fatal, "solve() without a successful factor()");
  if (b.size() != n_)
    return fail(Status::Fatal, "solve(): right-hand side has size " + std::to_string(b.size()) + ", matrix " +
                                   std::to_string(n_));
  if (x.size() != n_) x.resize(n_);
  x.setZero();
  const Eigen::Map<const SpMat> A(n_, n_, nnz_, pattern_->col_ptr().data(), pattern_->row_idx().data(),
                                  values_.data());
  const double bnorm = b.norm();
  auto true_residual = [&] {
    r_ = b;
    r_.noalias() -= A * x;
    return bnorm > 0 ? r_.norm() / bnorm : r_.norm();
  };
  // Eigen stops on its own residual estimate: BiCGSTAB's recursively updated residual, GMRES's
  // left-preconditioned one (‖M⁻¹ r‖ / ‖M⁻¹ b‖). Both can sit above the true residual's target, so
  // the true residual is checked and, while iterations remain, the method continues from x with
  // its own tolerance tightened by the observed ratio. BiCGSTAB gets at most 4 such rounds; GMRES
  // is run one restart cycle at a time, so the true residual is checked at every restart.
  constexpr int max_bicgstab_rounds = 4;
  constexpr double tol_floor = 10 * std::numeric_limits<double>::epsilon();
  const bool gmres = opt_.method == Method::GMRES;
  int iters = 0, rounds = 0;
  double inner_tol = opt_.rel_tol;
  last_residual_ = std::numeric_limits<double>::infinity();
  while (iters < opt_.max_iters) {
    const int budget = gmres ? std::min(opt_.restart, opt_.max_iters - iters) : opt_.max_iters - iters;
    int it = 0;
    if (gmres) {
      auto& s = krylov_->gmres;
      s.setTolerance(inner_tol).setMaxIterations(budget);
      x = s.solveWithGuess(b, x);
      it = static_cast<int>(s.iterations());
    } else {
      auto& s = krylov_->bicgstab;
      s.setTolerance(inner_tol).setMaxIterations(budget);
      x = s.solveWithGuess(b, x);
      it = static_cast<int>(s.iterations());
    }
    iters += it;
    ++rounds;
    last_residual_ = true_residual();
    if (!(last_residual_ > opt_.rel_tol) || !std::isfinite(last_residual_)) break;  // converged, or hopeless
    if (!gmres && rounds >= max_bicgstab_rounds) break;
    if (it == 0 && inner_tol <= tol_floor) break;  // no progress possible
    inner_tol = std::max(inner_tol * 0.5 * opt_.rel_tol / last_residual_, tol_floor);
  }
  ++stats_.solves;
  stats_.iterations += iters;
  last_iterations_ = iters;
  if (last_residual_ <= opt_.rel_tol) return Status::Ok;  // false for NaN
  return fail(Status::Recoverable, "no convergence: relative residual " + sci(last_residual_) + " > " +
                                       sci(opt_.rel_tol) + " after " + std::to_string(iters) + " iterations");
}

}  // namespace para
