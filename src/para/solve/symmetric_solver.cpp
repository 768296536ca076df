#include "para/solve/symmetric_solver.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cmath>

#include "para/solve/matrix_checks.hpp"

namespace para {

using solver_detail::non_finite_entry;
using solver_detail::sci;

struct SymmetricSolver::Chol {
  cholmod_common c{};
  cholmod_factor* L = nullptr;
  cholmod_dense* X = nullptr;  ///< solve work arrays (cholmod_solve2), allocated on the first solve
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;

  explicit Chol(Kind kind) {
    cholmod_start(&c);
    c.print = 0;  // report through Status and last_error(), never on stdout
    c.error_handler = nullptr;
    if (kind == Kind::Ldlt) {
      c.supernodal = CHOLMOD_SIMPLICIAL;
      c.final_ll = 0;
    } else {
      c.supernodal = CHOLMOD_SUPERNODAL;
      c.final_ll = 1;
    }
  }
  ~Chol() {
    free_factor();
    if (X) cholmod_free_dense(&X, &c);
    if (Y) cholmod_free_dense(&Y, &c);
    if (E) cholmod_free_dense(&E, &c);
    cholmod_finish(&c);
  }
  Chol(const Chol&) = delete;
  Chol& operator=(const Chol&) = delete;
  void free_factor() {
    if (L) cholmod_free_factor(&L, &c);
    L = nullptr;
  }
};

namespace {

/// A CHOLMOD header over the pattern's arrays (and values, if given): no copy. Lower triangle.
cholmod_sparse lower_view(const SparsityPattern& p, const double* values) {
  cholmod_sparse A{};
  A.nrow = A.ncol = static_cast<size_t>(p.n());
  A.nzmax = static_cast<size_t>(p.nnz());
  A.p = const_cast<int*>(p.col_ptr().data());  // CHOLMOD does not modify its input
  A.i = const_cast<int*>(p.row_idx().data());
  A.x = const_cast<double*>(values);
  A.stype = -1;
  A.itype = CHOLMOD_INT;
  A.xtype = values ? CHOLMOD_REAL : CHOLMOD_PATTERN;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  return A;
}

}  // namespace

SymmetricSolver::SymmetricSolver() : SymmetricSolver(Options{}) {}

SymmetricSolver::SymmetricSolver(Options o) : opt_(o), chol_(std::make_unique<Chol>(o.kind)) {}

SymmetricSolver::~SymmetricSolver() = default;

Status SymmetricSolver::fail(Status s, std::string msg) {
  error_ = "CHOLMOD " + std::string(opt_.kind == Kind::Ldlt ? "LDLt" : "LLt") + ": " + std::move(msg);
  return s;
}

Status SymmetricSolver::analyze(const SparsityPattern& p) {
  error_.clear();
  factored_ = false;
  chol_->free_factor();
  n_ = p.n();
  cholmod_sparse A = lower_view(p, nullptr);
  chol_->L = cholmod_analyze(&A, &chol_->c);
  ++stats_.analyses;
  if (!chol_->L)
    return fail(Status::Fatal, "cholmod_analyze failed (status " + std::to_string(chol_->c.status) +
                                   ", n = " + std::to_string(n_) + ", nnz = " + std::to_string(p.nnz()) +
                                   ")");
  structure_.record(p);
  return Status::Ok;
}

Status SymmetricSolver::factor(const PatternMatrix& A) {
  factored_ = false;
  const Status s = factor_impl(A);
  factored_ = s == Status::Ok;
  return s;
}

Status SymmetricSolver::factor_impl(const PatternMatrix& A) {
  error_.clear();
  pivot_ratio_ = std::numeric_limits<double>::quiet_NaN();
  negative_pivots_ = 0;
  if (!chol_->L) return fail(Status::Fatal, "factor() before a successful analyze()");
  const SparsityPattern& p = A.pattern();
  if (const auto bad = structure_.mismatch(p)) return fail(Status::Fatal, *bad);
  const auto val = A.values();
  if (const auto bad = non_finite_entry(A, /*lower_only=*/true)) return fail(Status::Recoverable, *bad);
  ++stats_.factorizations;
  cholmod_sparse As = lower_view(p, val.data());
  const int ok = cholmod_factorize(&As, chol_->L, &chol_->c);
  const int status = chol_->c.status;
  if (!ok || status < CHOLMOD_OK)
    return fail(Status::Recoverable, "cholmod_factorize failed (status " + std::to_string(status) + ")");
  if (status == CHOLMOD_NOT_POSDEF || chol_->L->minor < chol_->L->n) {
    const auto minor = static_cast<int>(chol_->L->minor);  // a column of P A Pᵀ; report A's
    const int col = minor < n_ ? static_cast<const int*>(chol_->L->Perm)[minor] : minor;
    const std::string where = std::to_string(col) + " of " + std::to_string(n_);
    return fail(Status::Recoverable, opt_.kind == Kind::Llt
                                         ? "matrix not positive definite (failed at column " + where + ")"
                                         : "zero or NaN pivot at column " + where + " (singular matrix)");
  }
  return check_pivots();
}

Status SymmetricSolver::check_pivots() {
  const cholmod_factor& L = *chol_->L;
  const auto* x = static_cast<const double*>(L.x);
  double dmin = std::numeric_limits<double>::infinity(), dmax = 0;
  int kmin = 0;
  auto visit = [&](int k, double diag) {
    const double d = L.is_ll ? diag * diag : diag;
    if (std::isnan(d)) dmin = std::numeric_limits<double>::quiet_NaN();  // fails the test below
    if (d < 0) ++negative_pivots_;
    const double a = std::abs(d);
    dmax = std::max(dmax, a);
    if (a < dmin) {
      dmin = a;
      kmin = k;
    }
  };
  if (L.is_super) {
    const auto* super = static_cast<const int*>(L.super);
    const auto* pi = static_cast<const int*>(L.pi);
    const auto* px = static_cast<const int*>(L.px);
    for (size_t s = 0; s < L.nsuper; ++s) {
      const int k1 = super[s], k2 = super[s + 1], nsrow = pi[s + 1] - pi[s];
      for (int j = k1; j < k2; ++j) visit(j, x[px[s] + (j - k1) * (nsrow + 1)]);
    }
  } else {
    const auto* lp = static_cast<const int*>(L.p);  // the diagonal is the first entry of each column
    for (int j = 0; j < n_; ++j) visit(j, x[lp[j]]);
  }
  pivot_ratio_ = dmax > 0 ? dmin / dmax : 0.0;
  if (std::isnan(dmin)) return fail(Status::Recoverable, "NaN pivot (non-finite factorization)");
  if (n_ > 0 && !(pivot_ratio_ > opt_.pivot_tol)) {
    const int col = static_cast<const int*>(L.Perm)[kmin];
    return fail(Status::Recoverable,
                "zero pivot (singular matrix): |pivot| / max |pivot| = " + sci(pivot_ratio_) +
                    " <= " + sci(opt_.pivot_tol) + " at column " + std::to_string(col));
  }
  return Status::Ok;
}

Status SymmetricSolver::solve(const Vec& b, Vec& x) {
  error_.clear();
  if (!factored_) return fail(Status::Fatal, "solve() without a successful factor()");
  if (b.size() != n_)
    return fail(Status::Fatal, "solve(): right-hand side has size " + std::to_string(b.size()) + ", matrix " +
                                   std::to_string(n_));
  cholmod_dense B{};
  B.nrow = B.d = B.nzmax = static_cast<size_t>(n_);
  B.ncol = 1;
  B.x = const_cast<double*>(b.data());  // read only
  B.xtype = CHOLMOD_REAL;
  B.dtype = CHOLMOD_DOUBLE;
  ++stats_.solves;
  if (!cholmod_solve2(CHOLMOD_A, chol_->L, &B, nullptr, &chol_->X, nullptr, &chol_->Y, &chol_->E, &chol_->c))
    return fail(Status::Recoverable,
                "cholmod_solve2 failed (status " + std::to_string(chol_->c.status) + ")");
  if (x.size() != n_) x.resize(n_);
  x = Eigen::Map<const Vec>(static_cast<const double*>(chol_->X->x), n_);
  return Status::Ok;
}

}  // namespace para
