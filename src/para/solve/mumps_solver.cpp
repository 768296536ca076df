#include "para/solve/mumps_solver.hpp"

#include <dmumps_c.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "para/solve/matrix_checks.hpp"

namespace para {

using solver_detail::non_finite_entry;
using solver_detail::sci;

namespace {
constexpr int kUseCommWorld = -987654;  // MUMPS' Fortran communicator code (ignored by the sequential build)

/// INFOG(1) codes of a workspace that the analysis estimated too small (MUMPS 5.5 Users' guide,
/// §8): more workspace (ICNTL(14)) would let the factorization succeed.
bool workspace_too_small(int info) {
  return info == -8 || info == -9 || info == -11 || info == -12 || info == -14 || info == -15 ||
         info == -17 || info == -20;
}
}  // namespace

struct MumpsSolver::Instance {
  DMUMPS_STRUC_C id{};
  std::vector<int> irn, jcn;  // 1-based coordinates of the pattern's entries, column by column
  std::vector<double> a;      // the values MUMPS reads (a copy: its interface takes a non-const pointer)
  bool initialised = false;

  Instance() {
    id.job = -1;
    id.par = 1;  // the host works
    id.sym = 0;  // unsymmetric
    id.comm_fortran = kUseCommWorld;
    dmumps_c(&id);
    initialised = id.infog[0] >= 0;
    quiet();
  }
  ~Instance() {
    if (!initialised) return;
    id.job = -2;
    dmumps_c(&id);
  }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  void quiet() {
    id.icntl[0] = id.icntl[1] = id.icntl[2] = -1;  // ICNTL(1–3): no error, diagnostic or global output
    id.icntl[3] = 0;                               // ICNTL(4): print level
  }
  int& icntl(int i) { return id.icntl[i - 1]; }
  double& cntl(int i) { return id.cntl[i - 1]; }
  int infog(int i) const { return id.infog[i - 1]; }
};

MumpsSolver::MumpsSolver() : MumpsSolver(Options{}) {}

MumpsSolver::MumpsSolver(Options o) : opt_(o) {
  if (!(opt_.pivot_tol >= 0 && opt_.pivot_tol <= 1))
    throw InputError("MumpsSolver: pivot_tol = " + sci(opt_.pivot_tol) + " outside [0, 1]");
  if (!(opt_.rcond_tol > 0 && opt_.rcond_tol < 1))
    throw InputError("MumpsSolver: rcond_tol = " + sci(opt_.rcond_tol) + " outside (0, 1)");
  if (!(opt_.singular_condest > 1))
    throw InputError("MumpsSolver: singular_condest = " + sci(opt_.singular_condest) + " must be > 1");
  if (!(opt_.ordering == 0 || opt_.ordering == 2 || opt_.ordering == 4 || opt_.ordering == 6 ||
        opt_.ordering == 7))
    throw InputError("MumpsSolver: ordering = " + std::to_string(opt_.ordering) +
                     " is not one of 0 (AMD), 2 (AMF), 4 (PORD), 6 (QAMD), 7 (automatic)");
  if (!(opt_.workspace_percent >= 0 && opt_.workspace_percent <= 10000))
    throw InputError("MumpsSolver: workspace_percent = " + std::to_string(opt_.workspace_percent) +
                     " outside [0, 10000]");
  m_ = std::make_unique<Instance>();
  if (!m_->initialised)
    throw std::runtime_error(
        "MumpsSolver: MUMPS initialisation failed (INFOG(1) = " + std::to_string(m_->infog(1)) + ")");
}

MumpsSolver::~MumpsSolver() = default;

Status MumpsSolver::fail(Status s, std::string msg) {
  error_ = "MUMPS: " + std::move(msg);
  return s;
}

Status MumpsSolver::analyze(const SparsityPattern& p) {
  error_.clear();
  factored_ = false;
  pattern_ = nullptr;
  n_ = p.n();
  nnz_ = p.nnz();
  Instance& m = *m_;
  m.irn.resize(static_cast<std::size_t>(nnz_));
  m.jcn.resize(static_cast<std::size_t>(nnz_));
  m.a.assign(static_cast<std::size_t>(nnz_), 0.0);
  for (int c = 0; c < n_; ++c)
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k) {
      m.irn[static_cast<std::size_t>(k)] = p.row_idx()[k] + 1;
      m.jcn[static_cast<std::size_t>(k)] = c + 1;
    }
  m.id.n = n_;
  m.id.nnz = nnz_;
  m.id.irn = m.irn.data();
  m.id.jcn = m.jcn.data();
  m.id.a = m.a.data();
  m.icntl(6) = 0;  // no column matching: the analysis reads the pattern only
  m.icntl(7) = opt_.ordering;
  m.icntl(14) = opt_.workspace_percent;
  m.icntl(24) = 1;  // null-pivot detection: the trigger of the condition estimate
  m.cntl(1) = opt_.pivot_tol;
  m.cntl(3) = opt_.rcond_tol;  // > 0: relative to ‖A_pre‖
  m.id.job = 1;
  dmumps_c(&m.id);
  ++stats_.analyses;
  if (m.infog(1) < 0)
    return fail(Status::Fatal, "analysis failed (INFOG(1) = " + std::to_string(m.infog(1)) +
                                   ", INFOG(2) = " + std::to_string(m.infog(2)) +
                                   ", n = " + std::to_string(n_) + ", nnz = " + std::to_string(nnz_) + ")");
  pattern_ = &p;
  structure_.record(p);
  return Status::Ok;
}

int MumpsSolver::factor_numeric() {
  m_->id.job = 2;
  dmumps_c(&m_->id);
  return m_->infog(1);
}

Status MumpsSolver::factor(const PatternMatrix& A) {
  error_.clear();
  factored_ = false;
  condest_ = std::numeric_limits<double>::quiet_NaN();
  if (!pattern_) return fail(Status::Fatal, "factor() before a successful analyze()");
  const SparsityPattern& p = A.pattern();
  // MUMPS factors the coordinates it was given at analyze(): another structure of the same size
  // would be factored silently wrong.
  if (const auto bad = structure_.mismatch(p)) return fail(Status::Fatal, *bad);
  Instance& m = *m_;
  if (const auto bad = non_finite_entry(A)) return fail(Status::Recoverable, *bad);
  ++stats_.factorizations;
  ++stats_.full_factorizations;  // MUMPS pivots anew in every numeric factorization
  std::copy(A.values().begin(), A.values().end(), m.a.begin());
  int info = factor_numeric();
  auto record_size = [&] {
    flops_ = m.id.rinfog[2];
    const int entries = m.infog(29);  // negative: millions of entries
    lu_nnz_ = entries >= 0 ? static_cast<double>(entries) : -1e6 * entries;
  };
  record_size();
  auto failed = [&](int code) {
    if (code == -10) return fail(Status::Recoverable, "singular matrix (n = " + std::to_string(n_) + ")");
    if (workspace_too_small(code))
      return fail(Status::Recoverable, "workspace too small (INFOG(1) = " + std::to_string(code) +
                                           ", INFOG(2) = " + std::to_string(m.infog(2)) +
                                           "; workspace_percent = " + std::to_string(opt_.workspace_percent) +
                                           ")");
    return fail(Status::Recoverable, "factorization failed (INFOG(1) = " + std::to_string(code) +
                                         ", INFOG(2) = " + std::to_string(m.infog(2)) + ")");
  };
  if (info < 0) return failed(info);
  const int null_pivots = m.infog(28);
  if (null_pivots == 0 && !opt_.always_estimate) {  // the common, cheap exit
    factored_ = true;
    return Status::Ok;
  }
  if (null_pivots > 0) {  // factors without the replaced pivots, for the estimate (and the solves)
    m.icntl(24) = 0;
    info = factor_numeric();
    m.icntl(24) = 1;
    record_size();
    if (info < 0) return failed(info);
  }
  factored_ = true;
  condest_ = solver_detail::norm1(A) *
             solver_detail::inverse_norm1_estimate(
                 n_, [&](bool transposed, const Vec& b, Vec& x) { return solve_with(transposed, b, x); });
  if (condest_ <= opt_.singular_condest) return Status::Ok;
  factored_ = false;
  return fail(Status::Recoverable, "numerically singular matrix (condition estimate " + sci(condest_) +
                                       " > " + sci(opt_.singular_condest) + ", " +
                                       std::to_string(null_pivots) + " pivot(s) below " +
                                       sci(opt_.rcond_tol) + " ‖A‖)");
}

bool MumpsSolver::solve_with(bool transposed, const Vec& b, Vec& x) {
  Instance& m = *m_;
  x = b;  // MUMPS solves in place
  m.id.rhs = x.data();
  m.id.nrhs = 1;
  m.id.lrhs = n_;
  m.icntl(9) = transposed ? 0 : 1;  // ICNTL(9) = 1: A x = b, otherwise Aᵀ x = b
  m.id.job = 3;
  dmumps_c(&m.id);
  m.icntl(9) = 1;
  return m.infog(1) >= 0;
}

Status MumpsSolver::solve(const Vec& b, Vec& x) {
  error_.clear();
  if (!factored_) return fail(Status::Fatal, "solve() without a successful factor()");
  if (b.size() != n_)
    return fail(Status::Fatal, "solve(): right-hand side has size " + std::to_string(b.size()) + ", matrix " +
                                   std::to_string(n_));
  ++stats_.solves;
  if (!solve_with(false, b, x))
    return fail(Status::Recoverable, "solve failed (INFOG(1) = " + std::to_string(m_->infog(1)) + ")");
  return Status::Ok;
}

}  // namespace para
