#include "para/solve/umfpack_solver.hpp"

#include <umfpack.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "para/solve/matrix_checks.hpp"

namespace para {

using solver_detail::non_finite_entry;
using solver_detail::sci;

struct UmfpackSolver::Umf {
  std::array<double, UMFPACK_CONTROL> control{};
  std::array<double, UMFPACK_INFO> info{};
  void* symbolic = nullptr;
  void* numeric = nullptr;

  Umf() { umfpack_di_defaults(control.data()); }
  ~Umf() {
    free_numeric();
    if (symbolic) umfpack_di_free_symbolic(&symbolic);
  }
  Umf(const Umf&) = delete;
  Umf& operator=(const Umf&) = delete;
  void free_numeric() {
    if (numeric) umfpack_di_free_numeric(&numeric);
    numeric = nullptr;
  }
};

UmfpackSolver::UmfpackSolver() : UmfpackSolver(Options{}) {}

UmfpackSolver::UmfpackSolver(Options o) : opt_(o), umf_(std::make_unique<Umf>()) {
  if (!(opt_.sym_pivot_tol >= 0 && opt_.sym_pivot_tol <= 1))
    throw InputError("UmfpackSolver: sym_pivot_tol = " + sci(opt_.sym_pivot_tol) + " outside [0, 1]");
  if (!(opt_.rcond_tol >= 0 && opt_.rcond_tol <= 1))
    throw InputError("UmfpackSolver: rcond_tol = " + sci(opt_.rcond_tol) + " outside [0, 1]");
  if (!(opt_.singular_condest > 1))
    throw InputError("UmfpackSolver: singular_condest = " + sci(opt_.singular_condest) + " must be > 1");
  auto& c = umf_->control;
  c[UMFPACK_STRATEGY] = UMFPACK_STRATEGY_SYMMETRIC;
  c[UMFPACK_ORDERING] = opt_.ordering;
  c[UMFPACK_SYM_PIVOT_TOLERANCE] = opt_.sym_pivot_tol;
  c[UMFPACK_IRSTEP] = 0;  // no iterative refinement: two triangular solves, as KLU
}

UmfpackSolver::~UmfpackSolver() = default;

Status UmfpackSolver::fail(Status s, std::string msg) {
  error_ = "UMFPACK: " + std::move(msg);
  return s;
}

Status UmfpackSolver::analyze(const SparsityPattern& p) {
  error_.clear();
  umf_->free_numeric();
  if (umf_->symbolic) umfpack_di_free_symbolic(&umf_->symbolic);
  n_ = p.n();
  // Pattern-only analysis (Ax = null): the ordering does not depend on the values.
  const int status = umfpack_di_symbolic(n_, n_, p.col_ptr().data(), p.row_idx().data(), nullptr,
                                         &umf_->symbolic, umf_->control.data(), umf_->info.data());
  ++stats_.analyses;
  if (status != UMFPACK_OK)
    return fail(Status::Fatal, "umfpack_di_symbolic failed (status " + std::to_string(status) + ", n = " +
                                   std::to_string(n_) + ", nnz = " + std::to_string(p.nnz()) + ")");
  structure_.record(p);
  return Status::Ok;
}

Status UmfpackSolver::factor(const PatternMatrix& A) {
  error_.clear();
  rcond_ = std::numeric_limits<double>::quiet_NaN();
  umf_->free_numeric();  // never solve with a stale or partial factorization
  if (!umf_->symbolic) return fail(Status::Fatal, "factor() before a successful analyze()");
  const SparsityPattern& p = A.pattern();
  if (const auto bad = structure_.mismatch(p)) return fail(Status::Fatal, *bad);
  if (const auto bad = non_finite_entry(A)) return fail(Status::Recoverable, *bad);
  ++stats_.factorizations;
  ++stats_.full_factorizations;  // UMFPACK pivots anew in every numeric factorization
  const int status =
      umfpack_di_numeric(p.col_ptr().data(), p.row_idx().data(), A.values().data(), umf_->symbolic,
                         &umf_->numeric, umf_->control.data(), umf_->info.data());
  rcond_ = umf_->info[UMFPACK_RCOND];
  flops_ = umf_->info[UMFPACK_FLOPS];
  lu_nnz_ = umf_->info[UMFPACK_LNZ] + umf_->info[UMFPACK_UNZ];
  if (status == UMFPACK_WARNING_singular_matrix) {
    umf_->free_numeric();
    return fail(Status::Recoverable, "singular matrix (exact zero pivot; n = " + std::to_string(n_) + ")");
  }
  if (status != UMFPACK_OK) {
    umf_->free_numeric();
    return fail(Status::Recoverable, "umfpack_di_numeric failed (status " + std::to_string(status) + ")");
  }
  condest_ = std::numeric_limits<double>::quiet_NaN();
  if (rcond_ > opt_.rcond_tol) return Status::Ok;  // the common, cheap exit
  condest_ = solver_detail::norm1(A) * inverse_norm1_estimate();
  if (condest_ <= opt_.singular_condest) return Status::Ok;
  umf_->free_numeric();
  return fail(Status::Recoverable, "numerically singular matrix (condition estimate " + sci(condest_) +
                                       " > " + sci(opt_.singular_condest) + ", pivot ratio " + sci(rcond_) +
                                       ")");
}

double UmfpackSolver::inverse_norm1_estimate() {
  return solver_detail::inverse_norm1_estimate(n_, [&](bool transposed, const Vec& b, Vec& out) {
    return umfpack_di_solve(transposed ? UMFPACK_At : UMFPACK_A, nullptr, nullptr, nullptr, out.data(),
                            b.data(), umf_->numeric, umf_->control.data(), umf_->info.data()) == UMFPACK_OK;
  });
}

Status UmfpackSolver::solve(const Vec& b, Vec& x) {
  error_.clear();
  if (!umf_->numeric) return fail(Status::Fatal, "solve() without a successful factor()");
  if (b.size() != n_)
    return fail(Status::Fatal, "solve(): right-hand side has size " + std::to_string(b.size()) + ", matrix " +
                                   std::to_string(n_));
  if (x.size() != n_) x.resize(n_);
  ++stats_.solves;
  // UMFPACK reads Ap/Ai/Ax only for iterative refinement, which is off (IRSTEP = 0).
  const int status = umfpack_di_solve(UMFPACK_A, nullptr, nullptr, nullptr, x.data(), b.data(), umf_->numeric,
                                      umf_->control.data(), umf_->info.data());
  if (status != UMFPACK_OK)
    return fail(Status::Recoverable, "umfpack_di_solve failed (status " + std::to_string(status) + ")");
  return Status::Ok;
}

}  // namespace para
