#include "sundials/ida_integrator.hpp"

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "para/params.hpp"  // format_param
#include "para/solve/make_linear_solver.hpp"

namespace para {

namespace {

int ida_residual(sunrealtype t, N_Vector y, N_Vector yp, N_Vector F, void* user) {
  return static_cast<IdaIntegrator*>(user)->residual_cb(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp),
                                                        N_VGetArrayPointer(F));
}

int ida_jacobian(sunrealtype t, sunrealtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* user,
                 N_Vector, N_Vector, N_Vector) {
  return static_cast<IdaIntegrator*>(user)->jacobian_cb(t, cj, N_VGetArrayPointer(y), N_VGetArrayPointer(yp),
                                                        J);
}

std::string flag_name(int flag) {
  char* s = IDAGetReturnFlagName(flag);
  std::string out = s ? s : "unknown";
  free(s);
  return out;
}

void check(int flag, const char* what) {
  if (flag < 0) throw InputError(std::string("IDA: ") + what + " failed: " + flag_name(flag));
}

}  // namespace

IdaIntegrator::IdaIntegrator(Params p) : p_(p) {
  auto bad = [](const std::string& what) { throw InputError("integrator ida: " + what); };
  if (!(p_.rtol > 0 && p_.rtol < 1)) bad("rtol must lie in (0, 1) (got " + std::to_string(p_.rtol) + ")");
  if (!(p_.atol_u > 0)) bad("atol_u must be > 0");
  if (!(p_.atol_v > 0)) bad("atol_v must be > 0");
  if (p_.max_order < 1 || p_.max_order > 5)
    bad("max_order must lie in [1, 5] (got " + std::to_string(p_.max_order) + ")");
  if (!(p_.max_step >= 0)) bad("max_step must be >= 0");
  if (!(p_.init_step >= 0)) bad("init_step must be >= 0");
  if (p_.max_steps < 1) bad("max_steps must be >= 1");
}

IdaIntegrator::~IdaIntegrator() {
  if (mem_) IDAFree(&mem_);
}

Status IdaIntegrator::init(const Model& model, State& s) {
  if (mem_) IDAFree(&mem_);
  ls_.reset();
  J_.reset();
  y_.reset();
  yp_.reset();
  atol_.reset();
  ctx_.reset();
  model_ = &model;
  n_ = model.n_dofs();
  const int n = n_;
  u_.resize(n), v_.resize(n), a_.resize(n), r_.resize(n);
  Ju_ = PatternMatrix(model.pattern());
  Jv_ = PatternMatrix(model.pattern());

  // Consistent start: M a₀ = −r(t₀, u₀, v₀, 0).
  s.a.setZero(n);
  init_note_.clear();
  Status st = model.residual(s.t, s.u, s.v, s.a, r_);
  if (st != Status::Ok || !r_.allFinite()) {
    init_note_ =
        "ida: the residual at t0 = " + format_param(s.t) +
        (st != Status::Ok ? " returned " + std::string(to_string(st)) : std::string(" is not finite"));
    return Status::Fatal;
  }
  PatternMatrix M(model.pattern());
  model.mass(M);
  auto klu = make_linear_solver("klu");
  if (klu->analyze(model.pattern()) != Status::Ok || klu->factor(M) != Status::Ok) {
    init_note_ = "ida: the mass matrix for the consistent a0 could not be factored: " + klu->last_error();
    return Status::Fatal;
  }
  Vec rhs = -r_;
  if (klu->solve(rhs, s.a) != Status::Ok) {
    init_note_ = "ida: the solve M a0 = -r0 failed: " + klu->last_error();
    return Status::Fatal;
  }

  ctx_ = sundials::make_context();
  y_.reset(N_VNew_Serial(2 * n, ctx_.get()));
  yp_.reset(N_VNew_Serial(2 * n, ctx_.get()));
  atol_.reset(N_VNew_Serial(2 * n, ctx_.get()));
  Eigen::Map<Vec> y(N_VGetArrayPointer(y_.get()), 2 * n), yp(N_VGetArrayPointer(yp_.get()), 2 * n),
      atol(N_VGetArrayPointer(atol_.get()), 2 * n);
  y << s.u, s.v;
  yp << s.v, s.a;
  atol.head(n).setConstant(p_.atol_u);
  atol.tail(n).setConstant(p_.atol_v);

  // The 2n × 2n pattern: column j < n holds (j: c_j) then ∂r/∂u's column j shifted by n rows;
  // column n + j holds (j: −1) then (∂r/∂v + c_j M)'s column j shifted by n.
  const auto& p = model.pattern();
  const auto cp = p.col_ptr();
  const auto ri = p.row_idx();
  const sunindextype nnz = 2 * (static_cast<sunindextype>(n) + p.nnz());
  J_.reset(SUNSparseMatrix(2 * n, 2 * n, nnz, CSC_MAT, ctx_.get()));
  // IDA zeroes the matrix, index arrays included (SUNMatZero_Sparse), before each Jacobian call;
  // the callback copies these back.
  colptr_.assign(2 * static_cast<std::size_t>(n) + 1, 0);
  rowval_.assign(static_cast<std::size_t>(nnz), 0);
  sunindextype k = 0;
  for (int half = 0; half < 2; ++half)
    for (int j = 0; j < n; ++j) {
      colptr_[half * n + j] = k;
      rowval_[k++] = j;
      for (int q = cp[j]; q < cp[j + 1]; ++q) rowval_[k++] = n + ri[q];
    }
  colptr_[2 * n] = k;

  mem_ = IDACreate(ctx_.get());
  if (!mem_) throw InputError("IDA: IDACreate failed");
  check(IDAInit(mem_, ida_residual, s.t, y_.get(), yp_.get()), "IDAInit");
  check(IDASetUserData(mem_, this), "IDASetUserData");
  check(IDASetErrHandlerFn(mem_, sundials::keep_message, &message_), "IDASetErrHandlerFn");
  check(IDASVtolerances(mem_, p_.rtol, atol_.get()), "IDASVtolerances");
  ls_.reset(SUNLinSol_KLU(y_.get(), J_.get(), ctx_.get()));
  if (!ls_) throw InputError("IDA: SUNLinSol_KLU failed");
  check(IDASetLinearSolver(mem_, ls_.get(), J_.get()), "IDASetLinearSolver");
  check(IDASetJacFn(mem_, ida_jacobian), "IDASetJacFn");
  check(IDASetMaxOrd(mem_, p_.max_order), "IDASetMaxOrd");
  check(IDASetMaxNumSteps(mem_, p_.max_steps), "IDASetMaxNumSteps");
  if (p_.max_step > 0) check(IDASetMaxStep(mem_, p_.max_step), "IDASetMaxStep");
  if (p_.init_step > 0) check(IDASetInitStep(mem_, p_.init_step), "IDASetInitStep");
  stop_times_.clear();
  for (double tb : model.schedule_breakpoints())
    if (tb > s.t) stop_times_.push_back(tb);
  if (!stop_times_.empty()) check(IDASetStopTime(mem_, stop_times_.front()), "IDASetStopTime");
  last_ = {};
  return Status::Ok;
}

int IdaIntegrator::residual_cb(double t, const double* y, const double* yp, double* F) {
  return sundials::guarded(parked_, [&] {
    if (cancel_requested(cancel_)) {
      message_ = "cancelled";
      return Status::Fatal;  // IDA stops (unrecoverable residual failure); the step is not taken
    }
    const int n = n_;
    u_ = Eigen::Map<const Vec>(y, n);
    v_ = Eigen::Map<const Vec>(y + n, n);
    a_ = Eigen::Map<const Vec>(yp + n, n);
    Eigen::Map<Vec>(F, n) = Eigen::Map<const Vec>(yp, n) - v_;
    const Status st = model_->residual(t, u_, v_, a_, r_);
    Eigen::Map<Vec>(F + n, n) = r_;
    return st;
  });
}

int IdaIntegrator::jacobian_cb(double t, double cj, const double* y, const double* yp, SUNMatrix J) {
  return sundials::guarded(parked_, [&] {
    const int n = n_;
    u_ = Eigen::Map<const Vec>(y, n);
    v_ = Eigen::Map<const Vec>(y + n, n);
    a_ = Eigen::Map<const Vec>(yp + n, n);
    Status st = model_->jacobian(t, u_, v_, a_, {1.0, 0.0, 0.0}, Ju_);
    if (st == Status::Ok) st = model_->jacobian(t, u_, v_, a_, {0.0, 1.0, cj}, Jv_);
    if (st != Status::Ok) return st;
    std::copy(colptr_.begin(), colptr_.end(), SUNSparseMatrix_IndexPointers(J));
    std::copy(rowval_.begin(), rowval_.end(), SUNSparseMatrix_IndexValues(J));
    double* val = SUNSparseMatrix_Data(J);
    const auto cp = model_->pattern().col_ptr();
    const auto ju = Ju_.values(), jv = Jv_.values();
    sunindextype k = 0;
    for (int j = 0; j < n; ++j) {
      val[k++] = cj;
      for (int q = cp[j]; q < cp[j + 1]; ++q) val[k++] = ju[q];
    }
    for (int j = 0; j < n; ++j) {
      val[k++] = -1.0;
      for (int q = cp[j]; q < cp[j + 1]; ++q) val[k++] = jv[q];
    }
    return Status::Ok;
  });
}

Vec IdaIntegrator::residual_of(double t, const Vec& y, const Vec& yp) {
  Vec F(2 * n_);
  residual_cb(t, y.data(), yp.data(), F.data());
  sundials::rethrow_parked(parked_);
  return F;
}

MatX IdaIntegrator::iteration_matrix(double t, double cj, const Vec& y, const Vec& yp) {
  jacobian_cb(t, cj, y.data(), yp.data(), J_.get());
  sundials::rethrow_parked(parked_);
  const sunindextype* colptr = SUNSparseMatrix_IndexPointers(J_.get());
  const sunindextype* rowval = SUNSparseMatrix_IndexValues(J_.get());
  const double* val = SUNSparseMatrix_Data(J_.get());
  MatX D = MatX::Zero(2 * n_, 2 * n_);
  for (int j = 0; j < 2 * n_; ++j)
    for (sunindextype k = colptr[j]; k < colptr[j + 1]; ++k) D(rowval[k], j) += val[k];
  return D;
}

IdaIntegrator::Counters IdaIntegrator::counters() const {
  Counters c;
  if (!mem_) return c;
  IDAGetNumSteps(mem_, &c.steps);
  IDAGetNumResEvals(mem_, &c.residual_evals);
  IDAGetNumJacEvals(mem_, &c.jacobian_evals);
  IDAGetNumLinSolvSetups(mem_, &c.setups);
  IDAGetNumNonlinSolvIters(mem_, &c.nonlinear_iters);
  IDAGetNumNonlinSolvConvFails(mem_, &c.nonlinear_fails);
  IDAGetNumErrTestFails(mem_, &c.error_test_fails);
  IDAGetLastOrder(mem_, &c.last_order);
  IDAGetLastStep(mem_, &c.last_step);
  return c;
}

StepResult IdaIntegrator::step(State& s, double dt) {
  StepResult res;
  if (!mem_) {
    res.status = Status::Fatal;
    res.note = "ida: step() before init()";
    return res;
  }
  const double tout = s.t + dt;
  // Advance past schedule corners as stop times (IDA then restarts cleanly at each corner).
  double tret = s.t;
  int flag = IDA_SUCCESS;
  while (true) {
    flag = IDASolve(mem_, tout, &tret, y_.get(), yp_.get(), IDA_NORMAL);
    sundials::rethrow_parked(parked_);
    if (flag == IDA_TSTOP_RETURN) {
      stop_times_.erase(stop_times_.begin());
      // IDA disables a stop time once it returns there; set the next corner, if any.
      if (!stop_times_.empty()) IDASetStopTime(mem_, stop_times_.front());
      if (tret < tout) continue;
    }
    break;
  }
  const Counters c = counters();
  res.stats.newton_iters = static_cast<int>(c.nonlinear_iters - last_.nonlinear_iters);
  res.stats.residual_evals = static_cast<int>(c.residual_evals - last_.residual_evals);
  res.stats.jacobian_evals = static_cast<int>(c.jacobian_evals - last_.jacobian_evals);
  res.stats.factorizations = static_cast<int>(c.setups - last_.setups);
  res.stats.solves = res.stats.newton_iters;
  res.stats.error_test_fails = static_cast<int>(c.error_test_fails - last_.error_test_fails);
  res.stats.nonlinear_fails = static_cast<int>(c.nonlinear_fails - last_.nonlinear_fails);
  res.stats.rejected = res.stats.error_test_fails + res.stats.nonlinear_fails;
  res.stats.internal_steps = static_cast<int>(c.steps - last_.steps);
  res.stats.order = c.last_order;
  res.stats.last_internal_step = c.last_step;
  last_ = c;
  if (flag < 0) {
    res.status = Status::Fatal;
    res.note = "ida: IDASolve failed at t = " + std::to_string(tret) + ": " + flag_name(flag) +
               (message_.empty() ? std::string() : " (" + message_ + ")");
    if (flag == IDA_LSETUP_FAIL || flag == IDA_LSOLVE_FAIL)
      res.note += " (KLU status " + std::to_string(SUNLinSol_KLUGetCommon(ls_.get())->status) + ")";
    return res;
  }
  const int n = n_;
  const Eigen::Map<const Vec> y(N_VGetArrayPointer(y_.get()), 2 * n),
      yp(N_VGetArrayPointer(yp_.get()), 2 * n);
  s.u = y.head(n);
  s.v = y.tail(n);
  s.a = yp.tail(n);
  s.t = tout;
  res.dt_taken = dt;
  return res;
}

ParamSet IdaIntegrator::describe() const {
  return {{"integrator", "ida"},
          {"rtol", format_param(p_.rtol)},
          {"atol_u", format_param(p_.atol_u)},
          {"atol_v", format_param(p_.atol_v)},
          {"max_order", std::to_string(p_.max_order)},
          {"max_step", format_param(p_.max_step)},
          {"init_step", format_param(p_.init_step)},
          {"linear_solver", "klu (SUNLinSol_KLU)"},
          {"nonlinear_solver", "modified Newton (IDA)"},
          {"order", "variable, 1.." + std::to_string(p_.max_order)},
          {"stability", p_.max_order <= 2 ? "A-stable (orders <= 2)" : "not A-stable above order 2"}};
}

}  // namespace para
