#include "sundials/kinsol_solver.hpp"

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>

namespace para {

namespace {

int kin_eval(N_Vector x, N_Vector g, void* user) {
  return static_cast<KinsolSolver*>(user)->eval_cb(N_VGetArrayPointer(x), N_VGetArrayPointer(g));
}

int kin_jacobian(N_Vector x, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector) {
  return static_cast<KinsolSolver*>(user)->jacobian_cb(N_VGetArrayPointer(x), J);
}

std::string flag_name(int flag) {
  char* s = KINGetReturnFlagName(flag);
  std::string out = s ? s : "unknown";
  std::free(s);
  return out;
}

void check(int flag, const char* what) {
  if (flag < 0) throw InputError(std::string("KINSOL: ") + what + " failed: " + flag_name(flag));
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

KinsolSolver::KinsolSolver(KinsolOptions o) : opt_(o) {
  auto bad = [](const std::string& what) { throw InputError("nonlinear solver kinsol: " + what); };
  if (opt_.max_iters < 1) bad("max_iters must be >= 1");
  if (!(opt_.residual_tol > 0)) bad("residual_tol must be > 0");
  if (!(opt_.increment_tol > 0)) bad("increment_tol must be > 0");
}

KinsolSolver::~KinsolSolver() {
  if (mem_) KINFree(&mem_);
}

void KinsolSolver::bind(NonlinearSystem& sys) {
  const SparsityPattern& p = sys.pattern();
  if (mem_ && pattern_ == &p && pattern_identity_ == p.identity()) return;  // the same structure
  if (mem_) KINFree(&mem_);
  ls_.reset();
  J_.reset();
  x_.reset();
  uscale_.reset();
  fscale_.reset();
  ctx_ = sundials::make_context();
  pattern_ = &p;
  pattern_identity_ = p.identity();
  n_ = p.n();
  x_.reset(N_VNew_Serial(n_, ctx_.get()));
  uscale_.reset(N_VNew_Serial(n_, ctx_.get()));
  fscale_.reset(N_VNew_Serial(n_, ctx_.get()));
  colptr_.assign(p.col_ptr().begin(), p.col_ptr().end());
  rowval_.assign(p.row_idx().begin(), p.row_idx().end());
  J_.reset(SUNSparseMatrix(n_, n_, p.nnz(), CSC_MAT, ctx_.get()));
  Jp_ = PatternMatrix(p);
  xv_.resize(n_);
  gv_.resize(n_);
  mem_ = KINCreate(ctx_.get());
  if (!mem_) throw InputError("KINSOL: KINCreate failed");
  check(KINInit(mem_, kin_eval, x_.get()), "KINInit");
  check(KINSetUserData(mem_, this), "KINSetUserData");
  ls_.reset(SUNLinSol_KLU(x_.get(), J_.get(), ctx_.get()));
  if (!ls_) throw InputError("KINSOL: SUNLinSol_KLU failed");
  check(KINSetLinearSolver(mem_, ls_.get(), J_.get()), "KINSetLinearSolver");
  check(KINSetJacFn(mem_, kin_jacobian), "KINSetJacFn");
  check(KINSetMaxSetupCalls(mem_, opt_.modified_newton ? 10 : 1), "KINSetMaxSetupCalls");
  check(KINSetNumMaxIters(mem_, opt_.max_iters), "KINSetNumMaxIters");
  check(KINSetFuncNormTol(mem_, opt_.residual_tol), "KINSetFuncNormTol");
  check(KINSetScaledStepTol(mem_, opt_.increment_tol), "KINSetScaledStepTol");
  check(KINSetPrintLevel(mem_, 0), "KINSetPrintLevel");
  // KINSOL caps a Newton step at 1000 ‖uscale·x₀‖ by default, which stalls a solve from x₀ = 0
  // whose answer is far in scaled units (a consistent acceleration); the scaling is ours, so no cap.
  check(KINSetMaxNewtonStep(mem_, 1e100), "KINSetMaxNewtonStep");
  check(KINSetErrHandlerFn(mem_, sundials::keep_message, &message_), "KINSetErrHandlerFn");
}

int KinsolSolver::eval_cb(const double* x, double* g) {
  return sundials::guarded(parked_, [&] {
    const auto t0 = std::chrono::steady_clock::now();
    xv_ = Eigen::Map<const Vec>(x, n_);
    last_eval_ = sys_->eval(xv_, gv_);
    Eigen::Map<Vec>(g, n_) = gv_;
    t_assembly_ += seconds_since(t0);
    return last_eval_;
  });
}

int KinsolSolver::jacobian_cb(const double* x, SUNMatrix J) {
  return sundials::guarded(parked_, [&] {
    const auto t0 = std::chrono::steady_clock::now();
    xv_ = Eigen::Map<const Vec>(x, n_);
    const Status st = sys_->eval_jacobian(xv_, Jp_);
    if (st != Status::Ok) return st;
    // KINSOL zeroes the matrix, index arrays included, before each call: copy them back.
    std::copy(colptr_.begin(), colptr_.end(), SUNSparseMatrix_IndexPointers(J));
    std::copy(rowval_.begin(), rowval_.end(), SUNSparseMatrix_IndexValues(J));
    const auto v = Jp_.values();
    std::copy(v.begin(), v.end(), SUNSparseMatrix_Data(J));
    t_assembly_ += seconds_since(t0);
    return Status::Ok;
  });
}

SolveReport KinsolSolver::solve(NonlinearSystem& sys, Vec& x) {
  SolveReport rep;
  bind(sys);
  sys_ = &sys;
  t_assembly_ = 0;
  last_eval_ = Status::Ok;
  message_.clear();
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::Map<Vec>(N_VGetArrayPointer(x_.get()), n_) = x;
  sys.prepare_scales();
  N_VConst(1.0 / sys.x_scale(), uscale_.get());
  N_VConst(1.0 / sys.g_scale(), fscale_.get());
  // KINSOL resets its counters at every KINSol call.
  const int flag =
      KINSol(mem_, x_.get(), opt_.line_search ? KIN_LINESEARCH : KIN_NONE, uscale_.get(), fscale_.get());
  sundials::rethrow_parked(parked_);
  const double t_total = seconds_since(t0);
  long iters = 0, fevals = 0, jevals = 0;
  KINGetNumNonlinSolvIters(mem_, &iters);
  KINGetNumFuncEvals(mem_, &fevals);
  KINGetNumJacEvals(mem_, &jevals);
  double fnorm = 0;
  KINGetFuncNorm(mem_, &fnorm);  // scaled: ‖fscale g‖ in KINSOL's norm
  x = Eigen::Map<const Vec>(N_VGetArrayPointer(x_.get()), n_);
  rep.iterations = static_cast<int>(iters);
  rep.residual_evals = static_cast<int>(fevals);
  rep.jacobian_evals = static_cast<int>(jevals);
  rep.factorizations = static_cast<int>(jevals);  // each Jacobian evaluation is factored by KLU
  rep.t_assembly = t_assembly_;
  rep.t_solve = std::max(0.0, t_total - t_assembly_);
  // The unscaled residual at the returned iterate, in NewtonSolver's terms.
  const Status st = sys.eval(x, gv_);
  ++rep.residual_evals;
  rep.residual_norm = st == Status::Ok ? gv_.cwiseAbs().maxCoeff() : NAN;
  const bool small_residual = st == Status::Ok && rep.residual_norm <= opt_.residual_tol * sys.g_scale();
  if (flag == KIN_SUCCESS || (flag == KIN_STEP_LT_STPTOL && small_residual) ||
      (flag == KIN_INITIAL_GUESS_OK && small_residual)) {
    rep.status = Status::Ok;
    return rep;
  }
  rep.status = (last_eval_ == Status::Fatal || st == Status::Fatal) ? Status::Fatal : Status::Recoverable;
  rep.note = "kinsol: " + flag_name(flag) + ", |g| = " + std::to_string(rep.residual_norm) +
             " (scaled tolerance " + std::to_string(opt_.residual_tol) + ")" +
             (message_.empty() ? std::string() : "; " + message_);
  return rep;
}

}  // namespace para
