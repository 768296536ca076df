#include "para/solve/auto_solver.hpp"

#include <cmath>
#include <limits>

#include "para/solve/matrix_checks.hpp"

namespace para {

AutoLinearSolver::AutoLinearSolver() : AutoLinearSolver(Options{}) {}

AutoLinearSolver::AutoLinearSolver(Options o)
    : opt_(o), est_flops_(std::numeric_limits<double>::quiet_NaN()), est_density_(est_flops_) {
  if (!(opt_.mumps_flops >= 0) || !(opt_.mumps_density >= 0))
    throw InputError("AutoLinearSolver: mumps_flops = " + solver_detail::sci(opt_.mumps_flops) +
                     " and mumps_density = " + solver_detail::sci(opt_.mumps_density) + " must be >= 0");
}

Status AutoLinearSolver::analyze(const SparsityPattern& p) {
  error_.clear();
  active_ = nullptr;
  mumps_.reset();
  klu_ = std::make_unique<KluSolver>();
  const Status s = klu_->analyze(p);
  if (s != Status::Ok) {
    error_ = klu_->last_error();
    klu_.reset();
    return s;
  }
  est_flops_ = klu_->estimated_flops();
  est_density_ = est_flops_ / klu_->estimated_lu_nnz();
  if (!(est_flops_ >= opt_.mumps_flops && est_density_ >= opt_.mumps_density)) {
    active_ = klu_.get();
    return Status::Ok;
  }
  klu_.reset();
  mumps_ = std::make_unique<MumpsSolver>();
  const Status sm = mumps_->analyze(p);
  if (sm != Status::Ok) {
    error_ = mumps_->last_error();
    mumps_.reset();
    return sm;
  }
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
