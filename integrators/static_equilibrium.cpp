#include "static_equilibrium.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <vector>

#include "para/params.hpp"

namespace para {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool finite(const Vec& x) {
  return x.allFinite();
}

}  // namespace

StaticEquilibrium::StaticEquilibrium(Params p, std::unique_ptr<LinearSolver> linear, ParamSet settings)
    : p_(p), linear_(std::move(linear)), settings_(std::move(settings)) {
  auto bad = [](const std::string& what) { throw InputError("integrator 'static': " + what); };
  if (!linear_) bad("no linear solver");
  if (!(std::isfinite(p_.load_ramp) && p_.load_ramp >= 0))
    bad("load_ramp must be >= 0 (got " + format_param(p_.load_ramp) + ")");
  if (p_.max_iters < 2) bad("max_iters must be >= 2 (got " + std::to_string(p_.max_iters) + ")");
  if (!(p_.residual_tol > 0 && p_.residual_tol < 1))
    bad("residual_tol must be in (0, 1) (got " + format_param(p_.residual_tol) + ")");
  if (!(p_.increment_tol > 0 && p_.increment_tol < 1))
    bad("increment_tol must be in (0, 1) (got " + format_param(p_.increment_tol) + ")");
  if (p_.max_backtracks < 0) bad("max_backtracks must be >= 0");
  if (!(std::isfinite(p_.regularization) && p_.regularization > 0))
    bad("regularization must be > 0 (got " + format_param(p_.regularization) + ")");
  if (!(std::isfinite(p_.length_floor) && p_.length_floor > 0))
    bad("length_floor must be > 0 (got " + format_param(p_.length_floor) + ")");
}

double StaticEquilibrium::load_factor(double t) const {
  if (p_.load_ramp == 0) return 1.0;
  return std::clamp((t - t0_) / p_.load_ramp, 0.0, 1.0);
}

Status StaticEquilibrium::init(const Model& model, State& s) {
  init_note_.clear();
  model_ = &model;
  const int n = model.n_dofs();
  s.v.setZero(n);
  s.a.setZero(n);
  t0_ = s.t;
  J_ = PatternMatrix(model.pattern());
  M_ = PatternMatrix(model.pattern());
  model.mass(M_);
  model.lumped_mass(m_);
  m_max_ = m_.size() ? m_.cwiseAbs().maxCoeff() : 0.0;
  g_.resize(n), g_trial_.resize(n), du_.resize(n), u_.resize(n), u_trial_.resize(n);
  if (const Status st = linear_->analyze(model.pattern()); st != Status::Ok) {
    init_note_ = "static: the linear solver's analysis failed: " + linear_->last_error();
    return st;
  }
  EnergyParts e;
  model.energy_parts(s.t, s.u, s.v, e);
  f_ref_ = e.f_ext.size() ? e.f_ext.cwiseAbs().maxCoeff() : 0.0;
  if (!std::isfinite(f_ref_)) {
    init_note_ = "static: the external load at t0 is not finite";
    return Status::Fatal;
  }
  return Status::Ok;
}

void StaticEquilibrium::load_state(const IntegratorState& saved) {
  t0_ = saved_entry(saved, name(), "load_t0", 1)[0];
  f_ref_ = saved_entry(saved, name(), "force_reference", 1)[0];
}

Status StaticEquilibrium::factor_at(double t, double lf, const Vec& u, double mu, StepResult& res,
                                    bool assemble) {
  if (assemble) {
    const auto t_asm = Clock::now();
    JacobianCoeffs c;
    c.c_u = 1, c.c_v = 0, c.c_a = mu;
    const Status st = model_->static_residual(t, lf, u, c, g_trial_, &J_);
    res.stats.t_assembly += seconds_since(t_asm);
    ++res.stats.jacobian_evals;
    ++res.stats.residual_evals;
    if (st != Status::Ok) return st;
  }
  const auto t_fac = Clock::now();
  const Status fs = linear_->factor(J_);
  res.stats.t_factor += seconds_since(t_fac);
  ++res.stats.factorizations;
  return fs;
}

std::string StaticEquilibrium::null_mode_dofs(double t, double lf, const Vec& u, double mu, StepResult& res) {
  // Inverse iteration x ← (K + μM)⁻¹ M x with a small μ: converges to the mode of least
  // stiffness, which for a singular K is its null space (the mechanism).
  if (factor_at(t, lf, u, mu, res) != Status::Ok) return "(the mode could not be computed)";
  Vec x = Vec::Ones(u.size()), y(u.size()), Mx(u.size());
  for (int it = 0; it < 20; ++it) {
    M_.multiply(x, Mx);
    if (linear_->solve(Mx, y) != Status::Ok || !finite(y)) break;
    const double norm = y.cwiseAbs().maxCoeff();
    if (!(norm > 0)) break;
    x = y / norm;
  }
  std::vector<int> order(static_cast<std::size_t>(x.size()));
  std::iota(order.begin(), order.end(), 0);
  const std::size_t shown = std::min<std::size_t>(5, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<long>(shown), order.end(),
                    [&](int a, int b) { return std::abs(x[a]) > std::abs(x[b]); });
  std::string text;
  for (std::size_t k = 0; k < shown; ++k) {
    if (std::abs(x[order[k]]) < 0.1) break;  // relative to the largest entry (1)
    text += (text.empty() ? "" : ", ") + model_->dof_name(order[k]);
  }
  return text;
}

StepResult StaticEquilibrium::step(State& s, double dt) {
  StepResult res;
  res.dt_taken = dt;
  if (!(dt > 0) || !std::isfinite(dt)) {
    res.status = Status::Fatal;
    res.note = "static: bad increment " + format_param(dt);
    return res;
  }
  const double t1 = s.t + dt, lf = load_factor(t1);
  u_ = s.u;
  const JacobianCoeffs residual_only;
  auto eval = [&](const Vec& u, Vec& g) {
    const auto t_asm = Clock::now();
    const Status st = model_->static_residual(t1, lf, u, residual_only, g, nullptr);
    res.stats.t_assembly += seconds_since(t_asm);
    ++res.stats.residual_evals;
    if (st == Status::Ok && !finite(g)) return Status::Recoverable;
    return st;
  };
  if (const Status st = eval(u_, g_); st != Status::Ok) {
    res.status = st;
    res.note = "static: the residual at the start of the increment is not finite";
    return res;
  }
  const double x_scale = std::max(u_.cwiseAbs().maxCoeff(), p_.length_floor);
  const double g_scale = std::max({f_ref_, g_.cwiseAbs().maxCoeff(), 1e-300});
  // μ₀ from the diagonal stiffness at u_n (the stiffest DOF's ω²: a regularisation that only the
  // softest modes notice).
  double mu0 = 0;
  {
    JacobianCoeffs c;
    ++res.stats.jacobian_evals;
    const auto t_asm = Clock::now();
    const Status st = model_->static_residual(t1, lf, u_, c, g_trial_, &J_);
    res.stats.t_assembly += seconds_since(t_asm);
    if (st != Status::Ok) {
      res.status = Status::Recoverable;
      res.note = "static: the tangent at the start of the increment could not be evaluated";
      return res;
    }
    double k_max = 0;
    const SparsityPattern& pat = J_.pattern();
    for (int i = 0; i < pat.n(); ++i) k_max = std::max(k_max, std::abs(J_.values()[pat.slot(i, i)]));
    mu0 = p_.regularization * (m_max_ > 0 ? k_max / m_max_ : k_max);
    if (!(mu0 > 0)) mu0 = p_.regularization;
  }
  const double mu_min = 1e-6 * mu0;
  double mu = 0, mu_last = 0;  // μ_last: the last regularisation that worked
  double norm2 = g_.norm();
  std::string last_failure;
  for (int it = 0; it < p_.max_iters; ++it) {
    if (cancelled_ && cancelled_()) {
      res.status = Status::Recoverable;
      res.note = "static: cancelled after " + std::to_string(it) + " iterations";
      return res;
    }
    ++res.stats.newton_iters;
    // The first Newton tangent is K(u_n), assembled above for μ₀: factor it as it is.
    const Status fs = factor_at(t1, lf, u_, mu, res, /*assemble=*/!(it == 0 && mu == 0));
    if (fs != Status::Ok) {
      last_failure = fs == Status::Fatal ? "the tangent could not be evaluated" : linear_->last_error();
      if (fs == Status::Fatal) break;
      if (mu == 0 && g_.cwiseAbs().maxCoeff() <= p_.residual_tol * g_scale) {
        // In equilibrium, and K singular there: a mechanism, which no smaller increment removes.
        res.status = Status::Fatal;
        res.note =
            "static: the tangent stiffness is singular at the equilibrium (" + last_failure +
            "): a mechanism (a free rigid body, an unrestrained node, a chain at zero tension); its "
            "mode moves " +
            null_mode_dofs(t1, lf, u_, 1e-3 * mu0, res) +
            "; restrain it, or use --steady (dynamic relaxation) for a structure that is slack at rest";
        return res;
      }
      mu = std::max({10 * mu, mu_last, mu0});  // singular K (a slack or unstressed part): regularise
      continue;
    }
    const auto t_sol = Clock::now();
    const Status ss = linear_->solve(-g_, du_);
    res.stats.t_solve += seconds_since(t_sol);
    ++res.stats.solves;
    if (ss != Status::Ok || !finite(du_)) {
      last_failure = "the linear solve failed";
      mu = std::max({10 * mu, mu_last, mu0});
      continue;
    }
    // Newton (μ = 0): backtracking on ‖g‖₂. Regularised (μ > 0): the pseudo-transient step is
    // taken unless its residual is not finite or grows beyond both ten times its value and the
    // force scale (‖g‖₂ need not fall: along a zero-stiffness mode gᵀKΔ = 0, and a slack cable
    // pulled taut within the step raises it before the next iterations bring it down).
    bool accepted = false;
    double step = 1;
    const double norm_inf = g_.cwiseAbs().maxCoeff();
    for (int b = 0; b <= (mu == 0 ? p_.max_backtracks : 0); ++b, step *= 0.5) {
      u_trial_ = u_ + step * du_;
      if (eval(u_trial_, g_trial_) != Status::Ok) continue;
      const double n2 = g_trial_.norm(), ninf = g_trial_.cwiseAbs().maxCoeff();
      if (mu == 0 ? (n2 < norm2 || ninf <= p_.residual_tol * g_scale)
                  : ninf <= std::max(10 * norm_inf, g_scale)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      last_failure = mu == 0 ? "no Newton step lowered the residual"
                             : "the regularised step (mu = " + format_param(mu) +
                                   " 1/s^2) raised it beyond the force scale";
      mu = std::max({10 * mu, mu_last, mu0});
      continue;
    }
    const double increment = step * du_.cwiseAbs().maxCoeff();
    const bool newton = mu == 0 && step == 1;
    u_.swap(u_trial_);
    g_.swap(g_trial_);
    norm2 = g_.norm();
    const double residual = g_.cwiseAbs().maxCoeff();
    if (newton && residual <= p_.residual_tol * g_scale && increment <= p_.increment_tol * x_scale) {
      s.u = u_;
      s.v.setZero();
      s.a.setZero();
      s.t = t1;
      return res;
    }
    // μ follows the residual (switched evolution relaxation: μ_{k+1} = μ_k ‖g_{k+1}‖/‖g_k‖, at
    // most halved or doubled), and Newton (μ = 0) takes over once it is small or the residual is.
    if (mu > 0) {
      mu_last = mu;
      mu *= residual <= 1.01 * norm_inf ? 0.25 : 2.0;
      if (mu < mu_min || residual <= p_.residual_tol * g_scale) mu = 0;
    }
  }
  const double residual = g_.cwiseAbs().maxCoeff();
  res.status = Status::Recoverable;
  res.note = "static: no equilibrium within " + std::to_string(p_.max_iters) +
             " iterations at t = " + format_param(t1) + " s, load factor " + format_param(lf) +
             " (|g|_inf/g_scale = " + format_param(residual / g_scale) +
             (last_failure.empty() ? "" : "; last: " + last_failure) + ")";
  return res;
}

ParamSet StaticEquilibrium::describe() const {
  ParamSet d = settings_;
  d["integrator"] = "static";
  d["load_ramp"] = format_param(p_.load_ramp);
  d["max_iters"] = std::to_string(p_.max_iters);
  d["residual_tol"] = format_param(p_.residual_tol);
  d["increment_tol"] = format_param(p_.increment_tol);
  d["max_backtracks"] = std::to_string(p_.max_backtracks);
  d["regularization"] = format_param(p_.regularization);
  d["length_floor"] = format_param(p_.length_floor);
  d["linear_solver"] = std::string(linear_->name());
  d["method"] =
      "Newton with pseudo-transient regularisation K + mu M, load factor min(1, (t - t0)/load_ramp)";
  d["scales"] = "x: max(|u_n|, length_floor) m; g: max(|F_ext(t0)|, |g(u_n)|) N";
  if (!init_note_.empty()) d["init_note"] = init_note_;
  return d;
}

}  // namespace para
