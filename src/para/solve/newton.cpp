#include "para/solve/newton.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace para {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", v);
  return buf;
}

constexpr double armijo_c = 1e-4;

}  // namespace

std::string NewtonSolver::options_problem(const NewtonOptions& o) {
  if (o.max_iters < 1) return "max_iters = " + std::to_string(o.max_iters) + " < 1";
  if (!(o.residual_tol > 0) || !(o.increment_tol > 0))
    return "residual_tol = " + sci(o.residual_tol) + " and increment_tol = " + sci(o.increment_tol) +
           " must be positive";
  if (o.max_backtracks < 0) return "max_backtracks = " + std::to_string(o.max_backtracks) + " < 0";
  if (o.jacobian_lag < 0) return "jacobian_lag = " + std::to_string(o.jacobian_lag) + " < 0";
  if (o.lag_gmres && o.jacobian_lag == 0) return "lag_gmres needs jacobian_lag > 0 (the factors it keeps)";
  if (o.lag_gmres && o.increment_estimate)
    return "increment_estimate cannot be combined with lag_gmres (its estimate would be a "
           "chord step on the kept factors)";
  if (o.lag_gmres && o.reuse_jacobian)
    return "reuse_jacobian cannot be combined with lag_gmres (it would solve with the kept "
           "factors instead of J(x_k))";
  if (!o.lag_gmres && (o.lag_gmres_tol != NewtonOptions{}.lag_gmres_tol ||
                       o.lag_gmres_iters != NewtonOptions{}.lag_gmres_iters))
    return "lag_gmres_tol and lag_gmres_iters apply to lag_gmres = true only";
  if (o.lag_gmres && !(o.lag_gmres_tol > 0 && o.lag_gmres_tol < 1))
    return "lag_gmres_tol = " + sci(o.lag_gmres_tol) + " is not in (0, 1)";
  if (o.lag_gmres && o.lag_gmres_iters < 1)
    return "lag_gmres_iters = " + std::to_string(o.lag_gmres_iters) + " < 1";
  return {};
}

NewtonSolver::NewtonSolver(NewtonOptions o, std::unique_ptr<LinearSolver> linear)
    : opt_(o), linear_(std::move(linear)) {
  if (!linear_) throw InputError("NewtonSolver: no linear solver given");
  if (const std::string problem = options_problem(opt_); !problem.empty())
    throw InputError("NewtonSolver: " + problem);
}

Status NewtonSolver::bind(const SparsityPattern& p, std::string& note) {
  pattern_ = nullptr;
  const Status s = linear_->analyze(p);
  if (s != Status::Ok) {
    note = "Newton: analysis of the " + std::string(linear_->name()) +
           " linear solver failed: " + linear_->last_error();
    return s;
  }
  J_ = PatternMatrix(p);
  g_.setZero(p.n());
  dx_.setZero(p.n());
  x_trial_.setZero(p.n());
  g_trial_.setZero(p.n());
  carried_newton_constant_ = std::numeric_limits<double>::infinity();
  lag_valid_ = false;
  pattern_ = &p;
  pattern_identity_ = p.identity();
  return Status::Ok;
}

std::vector<double> NewtonSolver::save_state() const {
  // What the last converged solve left (or load_state() brought): a checkpoint taken after a
  // cancelled solve, or before the first solve of a continuation, carries the same.
  std::vector<double> st{std::isfinite(committed_C_) ? committed_C_ : -1.0};
  if (committed_lag_) {
    // The kept factorization, as the matrix it factors: a continuation factors it again.
    st.push_back(committed_signature_);
    st.push_back(static_cast<double>(committed_solves_));
    st.insert(st.end(), committed_J_.begin(), committed_J_.end());
  }
  return st;
}

void NewtonSolver::load_state(const std::vector<double>& saved) {
  auto bad = [&](const std::string& why) {
    return InputError("NewtonSolver: saved state of " + std::to_string(saved.size()) + " entries: " + why);
  };
  if (saved.size() != 1 && saved.size() < 4)
    throw bad("expected 1 (the rate test's constant) or 3 + the Jacobian's nonzeros");
  if (std::isnan(saved[0])) throw bad("the rate test's constant is NaN");
  carried_newton_constant_ = saved[0] >= 0 ? saved[0] : std::numeric_limits<double>::infinity();
  adopt_next_system_ = true;
  restore_pending_ = false;
  committed_C_ = carried_newton_constant_;
  committed_lag_ = false;
  if (saved.size() > 1) {
    const double solves = saved[2];
    if (!std::isfinite(saved[1])) throw bad("the kept factorization's signature is not finite");
    if (!(solves >= 0 && solves < opt_.jacobian_lag && solves == std::floor(solves)))
      throw bad("the kept factorization's solve count " + sci(solves) +
                " is not in [0, jacobian_lag = " + std::to_string(opt_.jacobian_lag) + ")");
    if (pattern_ && saved.size() - 3 != J_.values().size())
      throw bad("the kept Jacobian has " + std::to_string(saved.size() - 3) + " values, the pattern " +
                std::to_string(J_.values().size()) + " nonzeros");
    committed_lag_ = true;
    committed_signature_ = saved[1];
    committed_solves_ = static_cast<int>(solves);
    committed_J_.assign(saved.begin() + 3, saved.end());
    restore_pending_ = true;
  }
}

void NewtonSolver::commit(bool factored) {
  committed_C_ = carried_newton_constant_;
  // Factors worth carrying: of a step system (a finite signature) with solves left on them.
  committed_lag_ =
      opt_.jacobian_lag > 0 && lag_valid_ && std::isfinite(lag_signature_) && lag_solves_ < opt_.jacobian_lag;
  if (!committed_lag_) return;
  committed_signature_ = lag_signature_;
  committed_solves_ = lag_solves_;
  if (opt_.lag_gmres) {
    if (factored) committed_J_.swap(factored_J_);
    return;
  }
  const auto v = J_.values();
  if (factored || committed_J_.size() != v.size()) committed_J_.assign(v.begin(), v.end());
}

SolveReport NewtonSolver::solve(NonlinearSystem& sys, Vec& x) {
  if (opt_.jacobian_lag == 0) return solve_once(sys, x);
  x_start_ = x;
  SolveReport first = solve_once(sys, x);
  if (first.status != Status::Recoverable || !started_stale_ || cancel_requested(cancelled_)) return first;
  // The kept factors did not carry this solve: once more from the same guess with fresh ones
  // (the failure dropped them), before the step is given up and cut.
  x = x_start_;
  SolveReport again = solve_once(sys, x);
  again.add_work(first);
  first.residual_history.insert(first.residual_history.end(), again.residual_history.begin(),
                                again.residual_history.end());
  again.residual_history = std::move(first.residual_history);
  if (again.status != Status::Ok) again.note = first.note + "; with fresh factors: " + again.note;
  return again;
}

SolveReport NewtonSolver::solve_once(NonlinearSystem& sys, Vec& x) {
  SolveReport rep;
  started_stale_ = false;
  const SparsityPattern& p = sys.pattern();
  if (&p != pattern_ || p.identity() != pattern_identity_ || g_.size() != p.n()) {
    if (const Status s = bind(p, rep.note); s != Status::Ok) {
      rep.status = s;
      return rep;
    }
  }
  if (x.size() != p.n()) {
    rep.status = Status::Fatal;
    rep.note = "Newton: x has " + std::to_string(x.size()) + " entries, the system " + std::to_string(p.n());
    return rep;
  }

  if (&sys != last_system_ && !adopt_next_system_)
    carried_newton_constant_ = std::numeric_limits<double>::infinity();
  last_system_ = &sys;
  adopt_next_system_ = false;
  if (restore_pending_) {
    // A continuation: factor the matrix the interrupted run kept (same values, same factors),
    // not counted as this solve's factorization (the counters stay the uninterrupted run's).
    const auto v = J_.values();
    restore_pending_ = false;
    if (committed_J_.size() != v.size()) {
      rep.status = Status::Fatal;
      rep.note = "Newton: the checkpoint's kept Jacobian has " + std::to_string(committed_J_.size()) +
                 " values, the pattern " + std::to_string(v.size()) + " nonzeros";
      return rep;
    }
    std::copy(committed_J_.begin(), committed_J_.end(), v.begin());
    const auto t0 = Clock::now();
    lag_valid_ = linear_->factor(J_) == Status::Ok;
    rep.t_factor += seconds_since(t0);
    lag_system_ = &sys;
    lag_signature_ = committed_signature_;
    lag_solves_ = committed_solves_;
  }
  const int linear_iters0 = linear_->stats().iterations;
  auto finish = [&](Status s, std::string note) {
    if (s != Status::Ok) {
      carried_newton_constant_ = std::numeric_limits<double>::infinity();
      lag_valid_ = false;
    } else {
      if (rep.factorizations == 0) ++lag_solves_;  // a solve on kept factors
      commit(rep.factorizations > 0);
    }
    rep.status = s;
    rep.note = std::move(note);
    rep.linear_iters += linear_->stats().iterations - linear_iters0;
    return rep;
  };
  auto eval = [&](const Vec& xx, Vec& gg) {
    const auto t0 = Clock::now();
    const Status s = sys.eval(xx, gg);
    rep.t_assembly += seconds_since(t0);
    ++rep.residual_evals;
    return s;
  };
  // g(xx) and J(xx) in one pass (sys.eval_with_jacobian); J counted when g could be evaluated.
  auto eval_both = [&](const Vec& xx) {
    const auto t0 = Clock::now();
    const NonlinearSystem::EvalStatus es = sys.eval_with_jacobian(xx, g_, J_);
    rep.t_assembly += seconds_since(t0);
    ++rep.residual_evals;
    if (es.g == Status::Ok) ++rep.jacobian_evals;
    return es;
  };
  auto at = [](int k) {
    return k == 0 ? std::string("at the initial guess") : "in iteration " + std::to_string(k);
  };

  // jacobian_lag: start from the factors of an earlier solve of this system (class comment); the
  // chord iteration needs them at this step's signature, GMRES at any finite one.
  const double signature = sys.jacobian_signature();
  const bool gmres = opt_.lag_gmres;  // the constructor refuses it without jacobian_lag > 0
  auto kept_factors_serve = [&] {     // false whenever jacobian_lag = 0
    const bool signature_ok = gmres ? std::isfinite(signature) : signature == lag_signature_;
    return lag_valid_ && &sys == lag_system_ && signature_ok && lag_solves_ < opt_.jacobian_lag;
  };
  // With GMRES the iteration is Newton's whatever the factors' age: it never starts stale.
  bool stale = !gmres && kept_factors_serve();
  started_stale_ = stale;

  // The first iteration needs J(x₀) unless it starts on kept chord factors; when it does, g(x₀)
  // and J(x₀) come from one pass.
  const bool jacobian_at_start = !stale;
  // The initial guess itself cannot be evaluated (a step's predictor where an element collapsed
  // or a value is not finite): nothing is learnt about the kept factors or the carried constant,
  // which stay, and no retry can help.
  auto fail_at_start = [&](Status st, std::string note) {
    started_stale_ = false;
    rep.status = st;
    rep.note = std::move(note);
    return rep;
  };
  auto unevaluable = [&](Status st) {
    return "Newton: the residual could not be evaluated " + at(0) + " (" + std::string(to_string(st)) + ")";
  };
  Status s;
  Status jacobian_status = Status::Ok;
  if (jacobian_at_start) {
    const NonlinearSystem::EvalStatus es = eval_both(x);
    s = es.g;
    jacobian_status = es.J;
  } else {
    s = eval(x, g_);
  }
  if (s != Status::Ok) return fail_at_start(s, unevaluable(s));
  if (!g_.allFinite()) return fail_at_start(Status::Recoverable, "Newton: non-finite residual " + at(0));
  if (jacobian_status != Status::Ok)  // as in the first iteration without the one pass
    return finish(jacobian_status, "Newton: Jacobian evaluation " + at(1) + " returned " +
                                       std::string(to_string(jacobian_status)));
  // The scales after the first evaluation (a system may take g_scale from g(x₀)).
  const double g_scale = sys.g_scale(), x_scale = sys.x_scale();
  const double g_tol = opt_.residual_tol * g_scale;
  const double x_tol = opt_.increment_tol * x_scale;
  double g_norm = g_.lpNorm<Eigen::Infinity>();
  rep.residual_history.push_back(g_norm);
  rep.residual_norm = g_norm;

  double newton_constant = 0;  // rate_test: max ‖Δx_j‖ / ‖Δx_{j−1}‖² of this solve (scaled)
  bool gmres_failed = false;
  // A Jacobian at the current iterate that the residual's pass already assembled (below).
  bool jacobian_ready = false;
  Status jacobian_ready_status = Status::Ok;
  auto evaluate_jacobian = [&] {
    if (jacobian_ready) {
      jacobian_ready = false;
      return jacobian_ready_status;
    }
    const auto t0 = Clock::now();
    const Status js = sys.eval_jacobian(x, J_);
    rep.t_assembly += seconds_since(t0);
    ++rep.jacobian_evals;
    return js;
  };
  bool refactor = false;  // a stale factorization that no longer contracts enough: refactor next
  for (int k = 1; k <= opt_.max_iters; ++k) {
    if (cancel_requested(cancelled_))
      return finish(Status::Recoverable, "Newton: cancelled before iteration " + std::to_string(k));
    bool factor_here = false, solved = false;
    if (gmres) {
      // Newton on J(x_k), solved by GMRES on the kept factors or, failing that, factored here.
      // Any kept factors of this system precondition, whatever step size they were factored at
      // (GMRES solves with J(x_k) itself), if the system allows keeping them at all (a finite
      // signature: what a checkpoint carries); once GMRES has failed in this solve, the iterate
      // moves faster than the factors can follow, and the rest of the solve factors directly.
      if (!(k == 1 && jacobian_at_start) && (s = evaluate_jacobian()) != Status::Ok)
        return finish(s, "Newton: Jacobian evaluation " + at(k) + " returned " + std::string(to_string(s)));
      if (!gmres_failed && kept_factors_serve()) {
        const auto t0 = Clock::now();
        const auto g = gmres_.solve(J_, *linear_, g_, dx_, opt_.lag_gmres_tol, opt_.lag_gmres_iters);
        rep.t_solve += seconds_since(t0);
        rep.linear_iters += g.iterations;
        solved = g.converged;
        gmres_failed = !solved;
      }
      factor_here = !solved;
    } else {
      if (refactor) stale = false;
      factor_here = (k == 1 && !stale) || refactor || (k > 1 && !stale && !opt_.reuse_jacobian);
      refactor = false;
      if (factor_here && !(k == 1 && jacobian_at_start) && (s = evaluate_jacobian()) != Status::Ok)
        return finish(s, "Newton: Jacobian evaluation " + at(k) + " returned " + std::string(to_string(s)));
    }
    if (factor_here) {
      lag_valid_ = false;
      const auto t0 = Clock::now();
      s = linear_->factor(J_);
      rep.t_factor += seconds_since(t0);
      ++rep.factorizations;
      if (s != Status::Ok)
        return finish(worst(s, Status::Recoverable),
                      "Newton: factorization failed " + at(k) + ": " + linear_->last_error());
      if (gmres) {
        const auto v = J_.values();
        factored_J_.assign(v.begin(), v.end());  // J_ moves on with the iterate; save_state needs these
      }
      lag_valid_ = true;
      lag_system_ = &sys;
      lag_signature_ = signature;
      lag_solves_ = 0;  // solves that reused these factors
    }
    if (!solved) {
      const auto t0 = Clock::now();
      s = linear_->solve(g_, dx_);
      rep.t_solve += seconds_since(t0);
      if (s != Status::Ok)
        return finish(worst(s, Status::Recoverable),
                      "Newton: linear solve failed " + at(k) + ": " + linear_->last_error());
    }
    dx_ *= -1.0;
    if (!dx_.allFinite()) return finish(Status::Recoverable, "Newton: non-finite step " + at(k));

    // rate_test: the rate ρ of this iteration's increment `inc` after one of `inc_prev` (0: none),
    // measured from the second iteration on, predicted as C ‖Δx_1‖ in the first (with stale
    // factors there is no prediction: their convergence is linear).
    auto rate = [&](double inc, double inc_prev) {
      const double d = inc / x_scale, d_prev = inc_prev / x_scale;
      return k > 1 ? (d_prev > 0 ? d / d_prev : 1.0)
                   : (stale ? std::numeric_limits<double>::infinity() : carried_newton_constant_ * d);
    };
    auto rate_bound_met = [&](double inc, double inc_prev) {
      const double rho = rate(inc, inc_prev);
      return rho < 1 && rho / (1 - rho) * inc <= x_tol;
    };
    // The increment half of the convergence test below.
    auto increment_converges = [&](double inc, double inc_prev) {
      return inc <= x_tol || (opt_.rate_test && rate_bound_met(inc, inc_prev));
    };
    // jacobian_lag: modified Newton on old factors converges linearly; refactor when it is slow
    // (the rate of increment `inc` after `inc_prev` above jacobian_lag_rate) or long.
    auto stale_refactor_due = [&](double inc, double inc_prev) {
      return stale && k > 1 && inc_prev > 0 &&
             (inc / inc_prev > opt_.jacobian_lag_rate || k >= opt_.jacobian_lag_iters);
    };
    const double dx_norm = dx_.lpNorm<Eigen::Infinity>();
    double lambda = 1.0;
    if (!opt_.line_search) {
      x += dx_;
      // When this increment cannot pass the test, the next iteration surely evaluates J(x) (full
      // Newton, GMRES on its Jacobian, or a refactor of stale factors): g(x) and J(x) then come
      // from one pass, as at the start.
      const bool next_needs_jacobian =
          (gmres || (!stale && !opt_.reuse_jacobian) || stale_refactor_due(dx_norm, rep.increment_norm)) &&
          !opt_.increment_estimate;
      if (next_needs_jacobian && k < opt_.max_iters && !increment_converges(dx_norm, rep.increment_norm)) {
        const NonlinearSystem::EvalStatus es = eval_both(x);
        s = es.g;
        jacobian_ready = es.g == Status::Ok;
        jacobian_ready_status = es.J;
      } else {
        s = eval(x, g_);
      }
      if (s != Status::Ok)
        return finish(s, "Newton: residual evaluation " + at(k) + " returned " + std::string(to_string(s)));
      if (!g_.allFinite()) return finish(Status::Recoverable, "Newton: non-finite residual " + at(k));
    } else {
      const double f0 = 0.5 * g_.squaredNorm();
      bool accepted = false;
      for (int b = 0; b <= opt_.max_backtracks; ++b) {
        if (b > 0) lambda *= 0.5;
        x_trial_ = x;
        x_trial_.noalias() += lambda * dx_;
        s = eval(x_trial_, g_trial_);
        if (s == Status::Fatal)
          return finish(s, "Newton: residual evaluation in the line search " + at(k) + " returned fatal");
        if (s == Status::Ok && g_trial_.allFinite() &&
            0.5 * g_trial_.squaredNorm() <= (1.0 - 2.0 * armijo_c * lambda) * f0) {
          accepted = true;
          break;
        }
      }
      if (!accepted)
        return finish(Status::Recoverable,
                      "Newton: line search failed " + at(k) + ": no sufficient decrease of ½|g|² in " +
                          std::to_string(opt_.max_backtracks) + " halvings (λ = " + sci(lambda) +
                          ", |g| = " + sci(g_norm) + ")");
      x = x_trial_;
      g_.swap(g_trial_);
    }

    rep.iterations = k;
    const double previous_increment = rep.increment_norm;
    rep.increment_norm = lambda * dx_norm;
    g_norm = g_.lpNorm<Eigen::Infinity>();
    rep.residual_history.push_back(g_norm);
    rep.residual_norm = g_norm;
    // Two increments give a rate: the quadratic constant C (rate test, full Newton only) and the
    // contraction of old factors (jacobian_lag).
    const bool measured = k > 1 && previous_increment > 0;
    const double dx = rep.increment_norm / x_scale, dx_prev = previous_increment / x_scale;
    if (opt_.rate_test && measured && !stale)
      newton_constant = std::max(newton_constant, dx / (dx_prev * dx_prev));
    if (stale_refactor_due(rep.increment_norm, previous_increment)) refactor = true;
    if (g_norm <= g_tol && rep.increment_norm <= x_tol) {
      if (opt_.rate_test && measured && !stale) carried_newton_constant_ = newton_constant;
      return finish(Status::Ok, {});
    }
    if (opt_.rate_test) {
      if (g_norm <= g_tol && rate_bound_met(rep.increment_norm, previous_increment)) {
        if (k > 1 && newton_constant > 0) carried_newton_constant_ = newton_constant;
        return finish(Status::Ok, {});
      }
    }
    if (g_norm <= g_tol && opt_.increment_estimate) {
      // The next increment with the factors at hand: δ = J(x_k)⁻¹ g(x_{k+1}), x ← x − δ (class comment).
      const auto t1 = Clock::now();
      s = linear_->solve(g_, dx_);
      rep.t_solve += seconds_since(t1);
      if (s == Status::Ok && dx_.allFinite()) {
        const double estimate = dx_.lpNorm<Eigen::Infinity>();
        if (estimate <= x_tol) {
          x -= dx_;  // the estimated step, taken (its residual is not evaluated)
          rep.increment_norm = estimate;
          return finish(Status::Ok, {});
        }
      }
    }
  }

  const double g_rel = g_norm / g_scale, x_rel = rep.increment_norm / x_scale;
  return finish(Status::Recoverable,
                "Newton: no convergence in " + std::to_string(opt_.max_iters) +
                    " iterations, |g| = " + sci(g_rel) + (g_rel > opt_.residual_tol ? " > " : " <= ") +
                    sci(opt_.residual_tol) + ", |dx| = " + sci(x_rel) +
                    (x_rel > opt_.increment_tol ? " > " : " <= ") + sci(opt_.increment_tol) + " (scaled)");
}

}  // namespace para
