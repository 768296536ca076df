#include "central_difference.hpp"

#include <cmath>
#include <sstream>

#include "para/params.hpp"

namespace para {

CentralDifference::CentralDifference(Params p) : p_(p) {
  if (!(std::isfinite(p_.safety) && p_.safety > 0 && p_.safety <= 1))
    throw InputError("integrator 'central_difference': safety must be in (0, 1] (got " +
                     format_param(p_.safety) + ")");
  if (p_.power_iters < 1) throw InputError("integrator 'central_difference': power_iters must be >= 1");
  if (p_.estimate_every < 0) throw InputError("integrator 'central_difference': estimate_every must be >= 0");
}

Status CentralDifference::init(const Model& model, State& s) {
  const int n = model.n_dofs();
  if (s.u.size() != n || s.v.size() != n)
    throw InputError("initial state has " + std::to_string(s.u.size()) + " displacements and " +
                     std::to_string(s.v.size()) + " velocities; the model has " + std::to_string(n) +
                     " DOFs");
  model_ = &model;
  parts_valid_ = false;
  Vec m;
  model.lumped_mass(m);
  for (int i = 0; i < n; ++i)
    if (!(m[i] > 0) || !std::isfinite(m[i]))
      throw InputError("integrator 'central_difference': lumped mass of DOF " + std::to_string(i) + " is " +
                       format_param(m[i]) + " (must be > 0)");
  inv_m_ = m.cwiseInverse();
  sqrt_inv_m_ = inv_m_.cwiseSqrt();
  for (Vec* w : {&v_half_, &u_new_, &r_, &zero_, &y_}) w->setZero(n);
  // Start vector: alternating signs (the highest modes of chains and meshes) with a spread.
  x_.resize(n);
  for (int i = 0; i < n; ++i) x_[i] = (i % 2 ? -1.0 : 1.0) * (1.0 + 0.5 * std::sin(0.7 * i + 0.3));
  K_ = PatternMatrix(model.pattern());
  C_ = PatternMatrix(model.pattern());
  if (s.a.size() != n) s.a = Vec::Zero(n);
  init_note_.clear();
  const Status st = model.residual(s.t, s.u, s.v, zero_, r_);
  if (st != Status::Ok) {
    init_note_ = "central_difference: the residual at t0 = " + format_param(s.t) + " returned " +
                 std::string(to_string(st));
    return st;
  }
  if (!r_.allFinite()) {
    init_note_ = "central_difference: non-finite residual at t0 = " + format_param(s.t);
    return Status::Fatal;
  }
  s.a = -r_.cwiseProduct(inv_m_);
  bound_ = true;
  steps_ = 0;
  warned_dt_ = 0;
  const Status est = estimate(s, p_.power_iters);
  if (est != Status::Ok)
    init_note_ = "central_difference: the stiffness for the critical-step estimate returned " +
                 std::string(to_string(est));
  return est;
}

Status CentralDifference::estimate(const State& s, int iters) {
  Status st = model_->jacobian(s.t, s.u, s.v, s.a, JacobianCoeffs{1.0, 0.0, 0.0, true}, K_);
  if (st != Status::Ok) return st;
  st = model_->jacobian(s.t, s.u, s.v, s.a, JacobianCoeffs{0.0, 1.0, 0.0, true}, C_);
  if (st != Status::Ok) return st;
  // y = D K D x with D = M_L^{-1/2}.
  auto apply = [&](const PatternMatrix& A, const Vec& x, Vec& y) {
    u_new_ = sqrt_inv_m_.cwiseProduct(x);
    A.multiply(u_new_, y);
    y = y.cwiseProduct(sqrt_inv_m_);
  };
  if (!(x_.norm() > 0) || !x_.allFinite()) x_.setOnes();
  x_.normalize();
  double lambda = 0;
  for (int k = 0; k < iters; ++k) {
    apply(K_, x_, y_);
    lambda = y_.norm();
    if (!(lambda > 0) || !std::isfinite(lambda)) break;
    x_ = y_ / lambda;
  }
  omega_max_ = std::isfinite(lambda) && lambda > 0 ? std::sqrt(lambda) : 0.0;
  // Damping ratio of that mode: ξ = xᵀ D C D x / (2ω).
  xi_max_ = 0;
  if (omega_max_ > 0) {
    apply(C_, x_, y_);
    xi_max_ = std::max(0.0, x_.dot(y_)) / (2 * omega_max_);
  }
  // Gershgorin: λ_max ≤ max_i Σ_j |K_ij| d_i d_j.
  const auto& p = model_->pattern();
  const auto cp = p.col_ptr();
  const auto ri = p.row_idx();
  const auto kv = K_.values();
  y_.setZero();
  for (int c = 0; c < p.n(); ++c)
    for (int q = cp[c]; q < cp[c + 1]; ++q)
      y_[ri[q]] += std::abs(kv[q]) * sqrt_inv_m_[ri[q]] * sqrt_inv_m_[c];
  omega_bound_ = std::sqrt(y_.size() ? y_.maxCoeff() : 0.0);
  dt_crit_ = omega_max_ > 0 ? (2.0 / omega_max_) * (std::sqrt(1 + xi_max_ * xi_max_) - xi_max_)
                            : std::numeric_limits<double>::infinity();
  return Status::Ok;
}

StepResult CentralDifference::step(State& s, double dt) {
  StepResult r;
  parts_valid_ = false;  // until this step succeeds
  if (!bound_) {
    r.status = Status::Fatal;
    r.note = "step() before init()";
    return r;
  }
  if (!(std::isfinite(dt) && dt > 0)) {
    r.status = Status::Fatal;
    r.note = "step size must be finite and > 0";
    return r;
  }
  if (p_.estimate_every > 0 && steps_ > 0 && steps_ % p_.estimate_every == 0) {
    const Status st = estimate(s, p_.power_iters);
    r.stats.jacobian_evals += 2;
    if (st != Status::Ok) {
      r.status = st;
      r.note = "critical-step estimate: the Jacobian could not be evaluated";
      return r;
    }
  }
  double h = dt;
  const double limit = p_.safety * dt_crit_;
  // cap: equal sub-steps of at most the limit over the proposed step (a short last step repeated
  // before every output can make the sequence unstable below the constant-step limit).
  if (p_.dt_policy == DtPolicy::cap && std::isfinite(limit) && dt > limit)
    h = dt / std::ceil(dt / limit - 1e-9);
  if (p_.dt_policy == DtPolicy::error && h > limit * (1 + 1e-12)) {
    r.status = Status::Fatal;
    r.note = "dt = " + format_param(h) + " s exceeds safety * dt_crit = " + format_param(limit) +
             " s (safety " + format_param(p_.safety) + ", dt_crit estimate " + format_param(dt_crit_) +
             " s, omega_max " + format_param(omega_max_) +
             " rad/s): give a smaller --dt, or dt_policy cap (run at the limit) or free (run anyway)";
    return r;
  }
  if (h > dt_crit_ && h != warned_dt_) {
    std::ostringstream w;
    w.precision(6);
    w << "dt = " << h << " s exceeds the critical step estimate " << dt_crit_
      << " s (omega_max = " << omega_max_ << " rad/s): central difference is unstable there";
    r.note = w.str();
    warned_dt_ = h;
  }
  v_half_ = s.v + (0.5 * h) * s.a;
  u_new_ = s.u + h * v_half_;
  const double t_new = s.t + h;
  const bool fill_parts = want_parts_ && model_->residual_fills_energy();
  const Status st = fill_parts ? model_->residual_with_energy(t_new, u_new_, v_half_, zero_, r_, parts_)
                               : model_->residual(t_new, u_new_, v_half_, zero_, r_);
  r.stats.residual_evals = 1;
  // A non-finite force in an explicit step is a blow-up, which no smaller step repairs: Fatal.
  // Other failures of the model (e.g. a collapsed element) stay as the model reports them.
  if (!r_.allFinite() || !u_new_.allFinite()) {
    r.status = Status::Fatal;
    r.nonfinite = true;
    r.note = "non-finite state or force at t = " + format_param(s.t + h) + " (dt = " + format_param(h) +
             ", dt_crit estimate " + format_param(dt_crit_) + "): explicit instability";
    return r;
  }
  if (st != Status::Ok) {
    r.status = st;
    r.note = "residual could not be evaluated at t = " + format_param(s.t + h);
    return r;
  }
  r_ = -r_.cwiseProduct(inv_m_);  // a_{n+1}
  s.u = u_new_;
  s.v = v_half_ + (0.5 * h) * r_;
  s.a = r_;
  s.t += h;
  r.dt_taken = h;
  ++steps_;
  parts_valid_ = fill_parts;
  parts_t_ = t_new;
  return r;
}

IntegratorState CentralDifference::save_state() const {
  return {{"dt_crit", {dt_crit_}},
          {"omega_max", {omega_max_}},
          {"omega_max_bound", {omega_bound_}},
          {"xi_max", {xi_max_}},
          {"warned_dt", {warned_dt_}},
          {"steps", {static_cast<double>(steps_)}},
          {"power_vector", std::vector<double>(x_.data(), x_.data() + x_.size())}};
}

void CentralDifference::load_state(const IntegratorState& saved) {
  const std::string_view me = name();
  const std::vector<double>& x = saved_entry(saved, me, "power_vector", static_cast<std::size_t>(x_.size()));
  dt_crit_ = saved_entry(saved, me, "dt_crit", 1)[0];
  omega_max_ = saved_entry(saved, me, "omega_max", 1)[0];
  omega_bound_ = saved_entry(saved, me, "omega_max_bound", 1)[0];
  xi_max_ = saved_entry(saved, me, "xi_max", 1)[0];
  warned_dt_ = saved_entry(saved, me, "warned_dt", 1)[0];
  steps_ = static_cast<long>(saved_entry(saved, me, "steps", 1)[0]);
  x_ = Eigen::Map<const Vec>(x.data(), static_cast<Eigen::Index>(x.size()));
}

double CentralDifference::stable_step() const {
  if (p_.dt_policy != DtPolicy::error) return std::numeric_limits<double>::infinity();
  return p_.safety * dt_crit_;
}

ParamSet CentralDifference::describe() const {
  ParamSet d;
  d["integrator"] = "central_difference";
  d["mass"] = "lumped (row sums)";
  d["velocity_terms"] = "lagged: v_{n+1/2} in C v and drag";
  d["order"] = std::to_string(2);
  d["stability"] = "conditional: dt < (2/omega_max)(sqrt(1+xi^2) - xi)";
  d["safety"] = format_param(p_.safety);
  d["dt_policy"] = p_.dt_policy == DtPolicy::error ? "error" : p_.dt_policy == DtPolicy::cap ? "cap" : "free";
  d["power_iters"] = std::to_string(p_.power_iters);
  d["estimate_every"] = std::to_string(p_.estimate_every);
  if (bound_) {
    d["dt_crit"] = format_param(dt_crit_);
    d["omega_max"] = format_param(omega_max_);
    d["omega_max_bound"] = format_param(omega_bound_);
    d["xi_max"] = format_param(xi_max_);
  } else {
    d["dt_crit"] = "not estimated (before init)";
  }
  return d;
}

}  // namespace para
