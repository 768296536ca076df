#include "para/solve/auto_solver.hpp"

#include <cmath>
#include <limits>
#include <type_traits>

#include "para/solve/matrix_checks.hpp"

namespace para {

AutoLinearSolver::AutoLinearSolver() : AutoLinearSolver(Options{}) {}

AutoLinearSolver::AutoLinearSolver(Options o)
    : opt_(o), est_flops_(std::numeric_limits<double>::quiet_NaN()), est_density_(est_flops_) {
  if (!(opt_.mumps_flops >= 0) || !(opt_.mumps_density >= 0))
    throw InputError("AutoLinearSolver: mumps_flops = " + solver_detail::sci(opt_.mumps_flops) +
                     " and mumps_density = " + solver_detail::sci(opt_.mumps_density) + " must be >= 0");
  opt_.klu.validate();
}

Status AutoLinearSolver::analyze(const SparsityPattern& p) {
  error_.clear();
  active_ = nullptr;
  mumps_.reset();
  // A new solver analyzes p; on failure its error is kept and the solver dropped.
  auto analyzed = [&]<class Solver>(std::unique_ptr<Solver>& solver) {
    if constexpr (std::is_same_v<Solver, KluSolver>)
      solver = std::make_unique<KluSolver>(opt_.klu);
    else
      solver = std::make_unique<Solver>();
    const Status s = solver->analyze(p);
    if (s != Status::Ok) {
      error_ = solver->last_error();
      solver.reset();
    }
    return s;
  };
  if (const Status s = analyzed(klu_); s != Status::Ok) return s;
  est_flops_ = klu_->estimated_flops();
  est_density_ = est_flops_ / klu_->estimated_lu_nnz();
  if (!(est_flops_ >= opt_.mumps_flops && est_density_ >= opt_.mumps_density)) {
    active_ = klu_.get();
    return Status::Ok;
  }
  klu_.reset();
  if (const Status s = analyzed(mumps_); s != Status::Ok) return s;
  active_ = mumps_.get();
  return Status::Ok;
}

Status AutoLinearSolver::factor(const PatternMatrix& A) {
  if (!active_) {
    error_ = "auto linear solver: factor() before a successful analyze()";
    return Status::Fatal;
  }
  return active_->factor(A);
}

Status AutoLinearSolver::solve(const Vec& b, Vec& x) {
  if (!active_) {
    error_ = "auto linear solver: solve() before a successful analyze()";
    return Status::Fatal;
  }
  return active_->solve(b, x);
}

const LinearSolverStats& AutoLinearSolver::stats() const {
  return active_ ? active_->stats() : stats_;
}

std::string AutoLinearSolver::last_error() const {
  return active_ && error_.empty() ? active_->last_error() : error_;
}

}  // namespace para
