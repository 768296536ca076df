#include "gsl_reference.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "para/params.hpp"  // format_param
#include "para/solve/make_linear_solver.hpp"

namespace para {

struct GslReference::Driver {
  gsl_odeiv2_system sys{};
  gsl_odeiv2_driver* d = nullptr;
  std::vector<double> y;
  ~Driver() {
    if (d) gsl_odeiv2_driver_free(d);
  }
};

namespace {

int gsl_rhs(double t, const double y[], double dydt[], void* self) {
  return static_cast<GslReference*>(self)->rhs(t, y, dydt);
}

}  // namespace

GslReference::GslReference(Params p) : p_(p) {
  if (!(p_.rtol > 0 && p_.rtol < 1)) throw InputError("integrator gsl: rtol must lie in (0, 1)");
  if (!(p_.atol > 0)) throw InputError("integrator gsl: atol must be > 0");
  if (!(p_.init_step > 0)) throw InputError("integrator gsl: init_step must be > 0");
}

GslReference::~GslReference() = default;

Status GslReference::init(const Model& model, State& s) {
  model_ = &model;
  n_ = model.n_dofs();
  const int n = n_;
  u_.resize(n), v_.resize(n), zero_ = Vec::Zero(n), r_.resize(n), a_.resize(n), rhs_.resize(n);
  PatternMatrix M(model.pattern());
  model.mass(M);
  mass_solver_ = make_linear_solver("klu");
  init_note_.clear();
  if (mass_solver_->analyze(model.pattern()) != Status::Ok || mass_solver_->factor(M) != Status::Ok) {
    init_note_ = "gsl: the mass matrix could not be factored: " + mass_solver_->last_error();
    return Status::Fatal;
  }
  if (const Status st = model.residual(s.t, s.u, s.v, zero_, r_); st != Status::Ok || !r_.allFinite()) {
    init_note_ =
        "gsl: the residual at t0 = " + format_param(s.t) +
        (st != Status::Ok ? " returned " + std::string(to_string(st)) : std::string(" is not finite"));
    return Status::Fatal;
  }
  rhs_ = -r_;
  if (mass_solver_->solve(rhs_, s.a) != Status::Ok) {
    init_note_ = "gsl: the solve M a0 = -r0 failed: " + mass_solver_->last_error();
    return Status::Fatal;
  }
  driver_ = std::make_unique<Driver>();
  driver_->sys = {gsl_rhs, nullptr, static_cast<std::size_t>(2 * n), this};
  const gsl_odeiv2_step_type* type = p_.method == Params::Method::Rk8pd   ? gsl_odeiv2_step_rk8pd
                                     : p_.method == Params::Method::Rkf45 ? gsl_odeiv2_step_rkf45
                                                                          : gsl_odeiv2_step_rkck;
  driver_->d = gsl_odeiv2_driver_alloc_y_new(&driver_->sys, type, p_.init_step, p_.atol, p_.rtol);
  if (!driver_->d) {
    init_note_ = "gsl: gsl_odeiv2_driver_alloc_y_new failed";
    return Status::Fatal;
  }
  driver_->y.resize(2 * static_cast<std::size_t>(n));
  ydot_.resize(2 * n);
  rhs_evals_ = 0;
  return Status::Ok;
}

int GslReference::rhs(double t, const double* y, double* dydt) {
  const int n = n_;
  u_ = Eigen::Map<const Vec>(y, n);
  v_ = Eigen::Map<const Vec>(y + n, n);
  ++rhs_evals_;
  rhs_status_ = model_->residual(t, u_, v_, zero_, r_);
  if (rhs_status_ != Status::Ok) return GSL_EBADFUNC;
  rhs_ = -r_;
  if (mass_solver_->solve(rhs_, a_) != Status::Ok) return GSL_EBADFUNC;
  Eigen::Map<Vec>(dydt, n) = v_;
  Eigen::Map<Vec>(dydt + n, n) = a_;
  return GSL_SUCCESS;
}

StepResult GslReference::step(State& s, double dt) {
  StepResult res;
  if (!driver_) {
    res.status = Status::Fatal;
    res.note = "gsl: step() before init()";
    return res;
  }
  const int n = n_;
  Eigen::Map<Vec> y(driver_->y.data(), 2 * n);
  y << s.u, s.v;
  double t = s.t;
  const long before = rhs_evals_;
  gsl_set_error_handler_off();
  const int status = gsl_odeiv2_driver_apply(driver_->d, &t, s.t + dt, driver_->y.data());
  res.stats.residual_evals = static_cast<int>(rhs_evals_ - before);
  if (status != GSL_SUCCESS) {
    res.status = Status::Fatal;
    res.note =
        std::string("gsl: odeiv2 driver failed at t = ") + std::to_string(t) + ": " + gsl_strerror(status) +
        (rhs_status_ != Status::Ok ? " (model returned " + std::string(to_string(rhs_status_)) + ")" : "");
    return res;
  }
  s.u = y.head(n);
  s.v = y.tail(n);
  rhs(t, driver_->y.data(), ydot_.data());  // the acceleration at the new state
  s.a = ydot_.tail(n);
  s.t = s.t + dt;
  res.dt_taken = dt;
  return res;
}

ParamSet GslReference::describe() const {
  const char* m =
      p_.method == Params::Method::Rk8pd ? "rk8pd" : (p_.method == Params::Method::Rkf45 ? "rkf45" : "rkck");
  return {{"integrator", "gsl"},
          {"method", m},
          {"rtol", format_param(p_.rtol)},
          {"atol", format_param(p_.atol)},
          {"order", p_.method == Params::Method::Rk8pd ? "8 (embedded 7)" : "4-5"},
          {"stability", "conditional (explicit)"}};
}

}  // namespace para
