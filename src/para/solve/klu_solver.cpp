#include "para/solve/klu_solver.hpp"

#include <klu.h>

#include <algorithm>
#include <cmath>

#include "para/solve/matrix_checks.hpp"

namespace para {

using solver_detail::non_finite_entry;
using solver_detail::sci;

struct KluSolver::Klu {
  klu_common common{};
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;

  Klu() { klu_defaults(&common); }
  ~Klu() {
    free_numeric();
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }
  Klu(const Klu&) = delete;
  Klu& operator=(const Klu&) = delete;
  void free_numeric() {
    if (numeric) klu_free_numeric(&numeric, &common);
    numeric = nullptr;
  }
};

double KluSolver::Options::default_rcond_tol() {
  return std::pow(std::numeric_limits<double>::epsilon(), 2.0 / 3.0);
}
double KluSolver::Options::default_rgrowth_tol() {
  return std::cbrt(std::numeric_limits<double>::epsilon());
}

void KluSolver::Options::validate() const {
  if (scale < 0 || scale > 2)
    throw InputError("KluSolver: scale = " + std::to_string(scale) +
                     " is not 0 (none), 1 (row sums) or 2 (row maxima)");
}

KluSolver::KluSolver() : KluSolver(Options{}) {}

KluSolver::KluSolver(Options o) : opt_(o), klu_(std::make_unique<Klu>()) {
  opt_.validate();
  klu_->common.tol = opt_.pivot_tol;
  klu_->common.ordering = opt_.ordering;
  klu_->common.scale = opt_.scale;
  klu_->common.halt_if_singular = 1;  // KLU's default; stated because the singular path relies on it
}

KluSolver::~KluSolver() = default;

Status KluSolver::fail(Status s, std::string msg) {
  error_ = "KLU: " + std::move(msg);
  return s;
}

Status KluSolver::analyze(const SparsityPattern& p) {
  error_.clear();
  klu_->free_numeric();
  if (klu_->symbolic) klu_free_symbolic(&klu_->symbolic, &klu_->common);
  est_flops_ = est_lu_nnz_ = std::numeric_limits<double>::quiet_NaN();
  n_ = p.n();
  // KLU takes non-const pointers but does not modify the pattern.
  klu_->symbolic = klu_analyze(n_, const_cast<int*>(p.col_ptr().data()), const_cast<int*>(p.row_idx().data()),
                               &klu_->common);
  ++stats_.analyses;
  if (!klu_->symbolic)
    return fail(Status::Fatal, "klu_analyze failed (status " + std::to_string(klu_->common.status) +
                                   ", n = " + std::to_string(n_) + ", nnz = " + std::to_string(p.nnz()) +
                                   ")");
  est_flops_ = klu_->symbolic->est_flops;
  est_lu_nnz_ = klu_->symbolic->lnz + klu_->symbolic->unz;
  structure_.record(p);
  return Status::Ok;
}

Status KluSolver::factor(const PatternMatrix& A) {
  const Status s = factor_impl(A);
  if (s != Status::Ok) klu_->free_numeric();  // never solve with a stale or partial factorization
  return s;
}

Status KluSolver::factor_impl(const PatternMatrix& A) {
  error_.clear();
  rcond_ = condest_ = std::numeric_limits<double>::quiet_NaN();
  if (!klu_->symbolic) return fail(Status::Fatal, "factor() before a successful analyze()");
  const SparsityPattern& p = A.pattern();
  if (const auto bad = structure_.mismatch(p)) return fail(Status::Fatal, *bad);
  if (const auto bad = non_finite_entry(A)) return fail(Status::Recoverable, *bad);
  int* ap = const_cast<int*>(p.col_ptr().data());
  int* ai = const_cast<int*>(p.row_idx().data());
  double* ax = const_cast<double*>(A.values().data());  // read only
  ++stats_.factorizations;

  if (klu_->numeric && opt_.reuse_pivots) {
    const int ok = klu_refactor(ap, ai, ax, klu_->symbolic, klu_->numeric, &klu_->common);
    const bool zero_pivot = !ok && klu_->common.status == KLU_SINGULAR;
    if (!ok && !zero_pivot)
      return fail(Status::Recoverable,
                  "klu_refactor failed (status " + std::to_string(klu_->common.status) + ")");
    if (!zero_pivot && !refactor_degraded(ap, ai, ax)) return check_conditioning(ap, ax);
    ++pivot_recoveries_;
  }
  const Status s = full_factor(ap, ai, ax);
  return s == Status::Ok ? check_conditioning(ap, ax) : s;
}

Status KluSolver::full_factor(int* ap, int* ai, double* ax) {
  klu_->free_numeric();
  klu_->numeric = klu_factor(ap, ai, ax, klu_->symbolic, &klu_->common);
  ++stats_.full_factorizations;
  if (klu_->numeric) {
    rcond_ = condest_ = std::numeric_limits<double>::quiet_NaN();
    return Status::Ok;
  }
  if (klu_->common.status == KLU_SINGULAR)
    return fail(Status::Recoverable, "singular matrix (exact zero pivot in column " +
                                         std::to_string(klu_->common.singular_col) + " of " +
                                         std::to_string(n_) + ")");
  return fail(Status::Recoverable, "klu_factor failed (status " + std::to_string(klu_->common.status) + ")");
}

bool KluSolver::refactor_degraded(int* ap, int* ai, double* ax) {
  if (!klu_rcond(klu_->symbolic, klu_->numeric, &klu_->common)) return true;
  rcond_ = klu_->common.rcond;
  if (!(rcond_ < opt_.rcond_tol)) return std::isnan(rcond_);  // the common, cheap exit
  if (!klu_condest(ap, ax, klu_->symbolic, klu_->numeric, &klu_->common)) return true;
  condest_ = klu_->common.condest;
  if (!(condest_ <= 1.0 / opt_.rcond_tol)) return true;  // ill-conditioned with the old pivots
  if (!klu_rgrowth(ap, ai, ax, klu_->symbolic, klu_->numeric, &klu_->common)) return true;
  return !(klu_->common.rgrowth >= opt_.rgrowth_tol);  // tiny old pivots: element growth
}

Status KluSolver::check_conditioning(int* ap, double* ax) {
  if (std::isnan(rcond_)) {
    if (!klu_rcond(klu_->symbolic, klu_->numeric, &klu_->common))
      return fail(Status::Recoverable,
                  "klu_rcond failed (status " + std::to_string(klu_->common.status) + ")");
    rcond_ = klu_->common.rcond;
  }
  if (rcond_ >= opt_.rcond_tol) return Status::Ok;
  if (std::isnan(condest_)) {
    if (!klu_condest(ap, ax, klu_->symbolic, klu_->numeric, &klu_->common))
      return fail(Status::Recoverable,
                  "klu_condest failed (status " + std::to_string(klu_->common.status) + ")");
    condest_ = klu_->common.condest;
  }
  if (condest_ <= opt_.singular_condest) return Status::Ok;
  return fail(Status::Recoverable, "numerically singular matrix (condition estimate " + sci(condest_) +
                                       " > " + sci(opt_.singular_condest) + ", rcond " + sci(rcond_) + ")");
}

Status KluSolver::solve(const Vec& b, Vec& x) {
  error_.clear();
  if (!klu_->numeric) return fail(Status::Fatal, "solve() without a successful factor()");
  if (b.size() != n_)
    return fail(Status::Fatal, "solve(): right-hand side has size " + std::to_string(b.size()) + ", matrix " +
                                   std::to_string(n_));
  if (x.size() != n_) x.resize(n_);
  x = b;
  ++stats_.solves;
  if (!klu_solve(klu_->symbolic, klu_->numeric, n_, 1, x.data(), &klu_->common))
    return fail(Status::Recoverable, "klu_solve failed (status " + std::to_string(klu_->common.status) + ")");
  return Status::Ok;
}

}  // namespace para
