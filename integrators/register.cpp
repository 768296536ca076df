#include "register.hpp"

#include "central_difference.hpp"
#include "energy_momentum.hpp"
#include "generalized_alpha.hpp"
#include "gsl_reference.hpp"
#include "newmark.hpp"
#include "newmark_system.hpp"
#include "para/solve/make_linear_solver.hpp"
#include "para/solve/newton.hpp"
#include "static_equilibrium.hpp"
#include "sundials/ida_integrator.hpp"
#include "sundials/kinsol_solver.hpp"

namespace para {

namespace {

/// Parameters shared by the implicit integrators: linear solver and Newton options (Newton's
/// initial guess defaults to `predictor`).
std::vector<ParamSpec> implicit_specs(const std::string& predictor = "acceleration", bool rate_test = true) {
  const NewtonOptions d;
  return {
      ParamSpec::choice("nonlinear", {"newton", "kinsol"}, "newton",
                        "nonlinear solver of each step: the in-house Newton, or SUNDIALS KINSOL (KLU, full "
                        "Newton, residual scaled by g_scale)"),
      ParamSpec::choice("linear_solver", {"auto", "klu", "umfpack", "mumps", "symmetric", "iterative"},
                        "auto",
                        "linear solver of each Newton iteration: auto (KLU, or MUMPS for a large "
                        "factorization in large fronts, docs/performance.md); KLU (sparse LU, refactor "
                        "with the pivot order kept); UMFPACK (multifrontal sparse LU, BLAS-3); MUMPS "
                        "(multifrontal sparse LU on the tree of A + A^T, BLAS-3); symmetric "
                        "(drops the follower-pressure load stiffness, Newton iterates on that load); "
                        "iterative (nonsymmetric Krylov with ILU)")
          .alias("linear"),
      ParamSpec::choice("klu_scaling", {"max", "sum", "none"}, "max",
                        "row scaling of KLU's factorizations (linear_solver klu, or auto where it takes "
                        "KLU): by the rows' largest entries (KLU's default), by their sums, or none "
                        "(a faster refactor; threshold pivoting then compares unscaled rows, so keep it "
                        "for Jacobians whose rows differ by orders of magnitude; docs/performance.md 2)"),
      ParamSpec::integer(
          "max_iters", d.max_iters, 2, 1000,
          "Newton iteration limit per step (>= 2: with increment_estimate=false the increment test "
          "needs a confirming iteration, even on a linear system)"),
      ParamSpec::real("residual_tol", d.residual_tol, 0, 1,
                      "Newton: ||g||_inf <= residual_tol * g_scale (force)")
          .open_min()
          .open_max(),
      ParamSpec::real("increment_tol", d.increment_tol, 0, 1,
                      "Newton: ||dx||_inf <= increment_tol * x_scale (length)")
          .open_min()
          .open_max(),
      ParamSpec::boolean("line_search", d.line_search, "backtracking line search in Newton"),
      ParamSpec::boolean("increment_estimate", d.increment_estimate,
                         "nonlinear=newton: once ||g|| is small, estimate the next increment with the "
                         "factors at hand instead of a confirming factorization (see newton.hpp)"),
      ParamSpec::boolean("rate_test", rate_test,
                         "nonlinear=newton: also converge when the convergence rate bounds the error left "
                         "below increment_tol (SUNDIALS' test; the first iteration's rate predicted from the "
                         "last solve's quadratic constant; see newton.hpp)"),
      ParamSpec::integer(
          "jacobian_lag", d.jacobian_lag, 0, 1000000,
          "nonlinear=newton: keep a factorization for up to this many further steps: modified Newton "
          "across steps of the same size (refactored when it contracts slower than 0.3 per iteration "
          "or at the 5th), or with lag_gmres the preconditioner of GMRES on each iteration's own "
          "Jacobian; 0: every step factors; see newton.hpp)"),
      ParamSpec::boolean("lag_gmres", d.lag_gmres,
                         "nonlinear=newton, jacobian_lag > 0: the kept factors precondition GMRES on the "
                         "current Jacobian (Newton's iterates, no factorization while GMRES converges) "
                         "instead of modified Newton on them; see newton.hpp"),
      ParamSpec::real("lag_gmres_tol", d.lag_gmres_tol, 0, 1,
                      "lag_gmres: GMRES converges at ||J dx + g||_2 <= lag_gmres_tol * ||g||_2")
          .open_min()
          .open_max(),
      ParamSpec::integer("lag_gmres_iters", d.lag_gmres_iters, 1, 200,
                         "lag_gmres: Krylov vectors before the current Jacobian is factored instead"),
      ParamSpec::boolean("modified_newton", false,
                         "nonlinear=kinsol only: keep the Jacobian and its factorization for up to 10 "
                         "iterations (KINSOL's modified Newton); the default is full Newton"),
      ParamSpec::integer("max_backtracks", d.max_backtracks, 1, 60, "line-search halvings per iteration"),
      ParamSpec::real("length_floor", NewmarkSystem::Options{}.length_floor, 0, 1e6,
                      "floor of the Newton length scale x_scale = max(|u|, dt|v|, dt^2|a|, length_floor) (m)")
          .open_min(),
      ParamSpec::choice("predictor", {"acceleration", "velocity", "displacement"}, predictor,
                        "Newton's initial guess of u_{n+1}: u + dt v + dt^2/2 a (acceleration), u + dt v "
                        "(velocity) or u (displacement); see newmark_system.hpp"),
  };
}

std::vector<ParamSpec> with_implicit(std::vector<ParamSpec> own,
                                     const std::string& predictor = "acceleration", bool rate_test = true) {
  for (auto& p : implicit_specs(predictor, rate_test)) own.push_back(std::move(p));
  return own;
}

struct ImplicitParts {
  std::unique_ptr<NonlinearSolver> solver;
  bool load_stiffness = true;
  double length_floor = 1e-3;
  NewmarkSystem::Predictor predictor = NewmarkSystem::Predictor::Acceleration;
  ParamSet settings;
};

ImplicitParts implicit_parts(const ResolvedParams& r) {
  NewtonOptions o;
  o.max_iters = r.integer("max_iters");
  o.residual_tol = r.real("residual_tol");
  o.increment_tol = r.real("increment_tol");
  o.line_search = r.boolean("line_search");
  o.max_backtracks = r.integer("max_backtracks");
  o.increment_estimate = r.boolean("increment_estimate");
  o.rate_test = r.boolean("rate_test");
  o.jacobian_lag = r.integer("jacobian_lag");
  o.lag_gmres = r.boolean("lag_gmres");
  o.lag_gmres_tol = r.real("lag_gmres_tol");
  o.lag_gmres_iters = r.integer("lag_gmres_iters");
  const std::string& ls = r.choice("linear_solver");
  const std::string& klu_scaling = r.choice("klu_scaling");
  KluSolver::Options klu;
  klu.scale = klu_scaling == "none" ? 0 : klu_scaling == "sum" ? 1 : 2;
  if (klu_scaling != "max" && ls != "klu" && ls != "auto")
    throw InputError(r.component() + ": klu_scaling = " + klu_scaling +
                     " applies to linear_solver = klu or auto only (linear_solver = " + ls +
                     "; a problem's default integrator may set it: give klu_scaling = max)");
  ImplicitParts parts;
  parts.length_floor = r.real("length_floor");
  parts.predictor = NewmarkSystem::predictor_from_name(r.choice("predictor"));
  const ParamSet all = r.as_param_set();
  for (const char* k : {"linear_solver", "max_iters", "residual_tol", "increment_tol", "line_search",
                        "max_backtracks", "length_floor"})
    parts.settings[k] = all.at(k);
  if (r.choice("nonlinear") == "kinsol") {
    if (ls != "klu" && ls != "auto")
      throw InputError(r.component() + ": nonlinear=kinsol solves with KLU; linear_solver=" + ls +
                       " cannot be combined with it");
    parts.solver = std::make_unique<KinsolSolver>(KinsolOptions{o.max_iters, o.residual_tol, o.increment_tol,
                                                                o.line_search, r.boolean("modified_newton")});
    if (r.given("increment_estimate"))
      throw InputError(r.component() + ": increment_estimate applies to nonlinear=newton only");
    if (klu_scaling != "max")
      throw InputError(r.component() +
                       ": klu_scaling applies to nonlinear=newton only (KINSOL factors "
                       "with SUNDIALS' KLU at its default scaling; a problem's default integrator "
                       "may set it: give klu_scaling = max)");
    if (r.given("rate_test"))
      throw InputError(r.component() + ": rate_test applies to nonlinear=newton only");
    // By value, not by whether given: a run's recorded configuration lists every default.
    const NewtonOptions d;
    if (o.jacobian_lag != d.jacobian_lag || o.lag_gmres != d.lag_gmres ||
        o.lag_gmres_tol != d.lag_gmres_tol || o.lag_gmres_iters != d.lag_gmres_iters)
      throw InputError(
          r.component() +
          ": jacobian_lag, lag_gmres, lag_gmres_tol and lag_gmres_iters apply to nonlinear=newton only "
          "(a problem's default integrator may set them: give jacobian_lag = 0 and lag_gmres = false)");
    parts.settings["modified_newton"] = all.at("modified_newton");
    parts.settings["nonlinear_solver"] = "kinsol";
    return parts;
  }
  if (r.boolean("modified_newton"))
    throw InputError(r.component() + ": modified_newton applies to nonlinear=kinsol only");
  parts.settings["increment_estimate"] = all.at("increment_estimate");
  parts.settings["rate_test"] = all.at("rate_test");
  parts.settings["jacobian_lag"] = all.at("jacobian_lag");
  if (o.lag_gmres && ls == "iterative")
    throw InputError(r.component() +
                     ": lag_gmres needs a factorizing linear_solver (its factors precondition "
                     "GMRES); linear_solver = iterative has none");
  for (const char* k : {"lag_gmres", "lag_gmres_tol", "lag_gmres_iters", "klu_scaling"})
    parts.settings[k] = all.at(k);
  auto linear = make_linear_solver(ls, klu);
  parts.load_stiffness = !linear->symmetric();
  // The Newton options' combinations are the solver's to check (newton.hpp); named here for the
  // integrator, with the hint that a problem's default may have set the lag options.
  if (const std::string problem = NewtonSolver::options_problem(o); !problem.empty())
    throw InputError(r.component() + ": " + problem +
                     (o.jacobian_lag != NewtonOptions{}.jacobian_lag || o.lag_gmres
                          ? "; a problem's default integrator may set jacobian_lag and lag_gmres: give "
                            "jacobian_lag = 0 and lag_gmres = false to turn them off"
                          : ""));
  parts.solver = std::make_unique<NewtonSolver>(o, std::move(linear));
  parts.settings["nonlinear_solver"] = "newton";
  return parts;
}

/// Generalized-α or its HHT preset from resolved parameters.
std::unique_ptr<Integrator> make_generalized_alpha(const ResolvedParams& r,
                                                   GeneralizedAlpha::Variant variant) {
  ImplicitParts parts = implicit_parts(r);
  GeneralizedAlpha::Params p;
  p.rho_inf = r.real("rho_inf");
  p.variant = variant;
  p.load_stiffness = parts.load_stiffness;
  p.length_floor = parts.length_floor;
  p.predictor = parts.predictor;
  return std::make_unique<GeneralizedAlpha>(p, std::move(parts.solver), std::move(parts.settings));
}

}  // namespace

void register_integrators(Registry<Integrator>& reg) {
  reg.add(
      "newmark",
      with_implicit({
          ParamSpec::real(
              "gamma", 0.5, 0.5, 1.0,
              "Newmark's gamma; the paper's alpha (numerical damping for gamma > 1/2, first order)")
              .alias("alpha"),
          ParamSpec::real("beta", 0.25, 0.0, 1.0, "Newmark's beta")
              .open_min()
              .derived_default(
                  [](const ResolvedParams& p) {
                    const double s = 0.5 + p.real("gamma");
                    return 0.25 * s * s;
                  },
                  "(1/2 + gamma)^2 / 4"),
      }),
      [](const ResolvedParams& r) -> std::unique_ptr<Integrator> {
        ImplicitParts parts = implicit_parts(r);
        Newmark::Params p;
        p.gamma = r.real("gamma");
        p.beta = r.real("beta");
        p.load_stiffness = parts.load_stiffness;
        p.length_floor = parts.length_floor;
        p.predictor = parts.predictor;
        parts.settings["beta_from"] = r.given("beta") ? "given" : "default (1/2 + gamma)^2 / 4";
        if (r.given("gamma")) parts.settings["gamma_from"] = "given as " + r.given_as("gamma");
        return std::make_unique<Newmark>(p, std::move(parts.solver), std::move(parts.settings));
      },
      "Newmark family (docs/formulation.md 8); --alpha is an alias of --gamma");

  reg.add(
      "generalized_alpha",
      with_implicit(
          {ParamSpec::real("rho_inf", 0.8, 0.0, 1.0,
                           "spectral radius at infinite frequency (1: trapezoidal, 0: annihilation)")}),
      [](const ResolvedParams& r) {
        return make_generalized_alpha(r, GeneralizedAlpha::Variant::ChungHulbert);
      },
      "generalized-alpha, Chung-Hulbert convention (docs/formulation.md 8)");

  reg.add(
      "hht",
      with_implicit({ParamSpec::real("rho_inf", 0.8, 0.5, 1.0,
                                     "spectral radius at infinite frequency; alpha_f = (1 - rho_inf)/(1 + "
                                     "rho_inf) = -alpha_HHT in [0, 1/3]")}),
      [](const ResolvedParams& r) { return make_generalized_alpha(r, GeneralizedAlpha::Variant::Hht); },
      "HHT-alpha: the alpha_m = 0 preset of generalized-alpha, parameterised by rho_inf");

  reg.add(
      // Newton from u_n by default: on the smoke runs 2.6 against 10.5 s (cross), 0.64 against
      // 0.93 s (parafoil), 4.9 against 8.4 s (ring-slot) from the extrapolated guess
      // (docs/energy-momentum.md §6). Newton's plain increment test (rate_test = false): the
      // balance is exact to the Newton residual, and the confirming iteration takes that residual
      // to round-off (the rate test leaves it at the 1e-8 tolerance: balance 9e-6 instead of 1e-13
      // in the tension-field free flight of tests/test_energy_momentum.cpp).
      "energy_momentum",
      with_implicit({ParamSpec::real("rho_inf", 1.0, 0.0, 1.0,
                                     "spectral radius at infinite frequency: 1 conserves energy (second "
                                     "order); below 1 the energy-decaying variant (first order)")},
                    "displacement", false),
      [](const ResolvedParams& r) -> std::unique_ptr<Integrator> {
        if (r.integer("jacobian_lag") != 0)
          throw InputError(
              r.component() +
              ": jacobian_lag has no effect on the energy-momentum step (its system has no Jacobian "
              "signature, so every step factors); leave it at 0");
        ImplicitParts parts = implicit_parts(r);
        EnergyMomentum::Params p;
        p.rho_inf = r.real("rho_inf");
        p.load_stiffness = parts.load_stiffness;
        p.length_floor = parts.length_floor;
        p.predictor = parts.predictor;
        return std::make_unique<EnergyMomentum>(p, std::move(parts.solver), std::move(parts.settings));
      },
      "energy-momentum scheme: midpoint rule with the elastic force as a discrete gradient, exact "
      "energy balance and momenta (docs/energy-momentum.md)");

  reg.add(
      "central_difference",
      {
          ParamSpec::real("safety", 0.9, 0.0, 1.0, "the step limit is safety * dt_crit").open_min(),
          ParamSpec::choice("dt_policy", {"error", "cap", "free"}, "error",
                            "a step above safety * dt_crit: error (refused; the default step is the "
                            "limit), cap (run at min(dt, limit)), free (run anyway, warned above dt_crit)"),
          ParamSpec::integer("power_iters", 50, 1, 100000, "power iterations per critical-step estimate"),
          ParamSpec::integer("estimate_every", 0, 0, 1000000000,
                             "steps between critical-step estimates (0: at init only)"),
      },
      [](const ResolvedParams& r) -> std::unique_ptr<Integrator> {
        CentralDifference::Params p;
        p.safety = r.real("safety");
        const std::string& policy = r.choice("dt_policy");
        p.dt_policy = policy == "cap"    ? CentralDifference::DtPolicy::cap
                      : policy == "free" ? CentralDifference::DtPolicy::free
                                         : CentralDifference::DtPolicy::error;
        p.power_iters = r.integer("power_iters");
        p.estimate_every = r.integer("estimate_every");
        return std::make_unique<CentralDifference>(p);
      },
      "explicit central difference, lumped mass, lagged velocity terms (docs/formulation.md 8)");
  {
    const IdaIntegrator::Params d;
    reg.add(
        "ida",
        {ParamSpec::real("rtol", d.rtol, 0, 1, "IDA relative tolerance").open_min().open_max(),
         ParamSpec::real("atol_u", d.atol_u, 0, 1e6, "absolute tolerance on displacements (m)").open_min(),
         ParamSpec::real("atol_v", d.atol_v, 0, 1e6, "absolute tolerance on velocities (m/s)").open_min(),
         ParamSpec::integer("max_order", d.max_order, 1, 5,
                            "largest BDF order (orders 3-4 add energy to undamped modes; 2 is A-stable)"),
         ParamSpec::real("max_step", 0, 0, 1e9, "largest internal step (s); 0 = no limit"),
         ParamSpec::real("init_step", 0, 0, 1e9, "first internal step (s); 0 = IDA's estimate")},
        [](const ResolvedParams& p) {
          IdaIntegrator::Params q;
          q.rtol = p.real("rtol");
          q.atol_u = p.real("atol_u");
          q.atol_v = p.real("atol_v");
          q.max_order = p.integer("max_order");
          q.max_step = p.real("max_step");
          q.init_step = p.real("init_step");
          return std::make_unique<IdaIntegrator>(q);
        },
        "SUNDIALS IDA (variable-order BDF) on y = (u, v) with the analytic Jacobian and KLU");
  }
  {
    const GslReference::Params d;
    reg.add(
        "gsl",
        {ParamSpec::real("rtol", d.rtol, 0, 1, "relative tolerance").open_min().open_max(),
         ParamSpec::real("atol", d.atol, 0, 1e6, "absolute tolerance (m, m/s)").open_min(),
         ParamSpec::choice("method", {"rk8pd", "rkf45", "rkck"}, "rk8pd", "GSL odeiv2 stepper")},
        [](const ResolvedParams& p) {
          GslReference::Params q;
          q.rtol = p.real("rtol");
          q.atol = p.real("atol");
          const std::string& m = p.choice("method");
          q.method = m == "rk8pd"   ? GslReference::Params::Method::Rk8pd
                     : m == "rkf45" ? GslReference::Params::Method::Rkf45
                                    : GslReference::Params::Method::Rkck;
          return std::make_unique<GslReference>(q);
        },
        "GSL odeiv2 explicit Runge-Kutta reference (small, non-stiff problems; tight tolerances)");
  }
  {
    const StaticEquilibrium::Params d;
    reg.add(
        "static",
        {ParamSpec::real(
             "load_ramp", d.load_ramp, 0, 1e12,
             "pseudo-time over which the load factor rises from 0 to 1 (s; 0: full loads from t0)"),
         ParamSpec::integer("max_iters", d.max_iters, 2, 100000, "iterations per increment"),
         ParamSpec::real("residual_tol", d.residual_tol, 0, 1, "||g||_inf <= residual_tol * g_scale (force)")
             .open_min()
             .open_max(),
         ParamSpec::real("increment_tol", d.increment_tol, 0, 1,
                         "Newton increment ||dx||_inf <= increment_tol * x_scale (length)")
             .open_min()
             .open_max(),
         ParamSpec::integer("max_backtracks", d.max_backtracks, 0, 60,
                            "halvings of a Newton step before the regularisation is raised"),
         ParamSpec::real("regularization", d.regularization, 0, 1,
                         "mu_0 / (max K_ii / max M_ii): the pseudo-transient term mu M of a singular or "
                         "hard increment")
             .open_min(),
         ParamSpec::real("length_floor", d.length_floor, 0, 1e6, "floor of the length scale x_scale (m)")
             .open_min(),
         ParamSpec::choice("linear_solver", {"klu", "iterative"}, "klu", "linear solver of K + mu M")
             .alias("linear")},
        [](const ResolvedParams& r) -> std::unique_ptr<Integrator> {
          StaticEquilibrium::Params p;
          p.load_ramp = r.real("load_ramp");
          p.max_iters = r.integer("max_iters");
          p.residual_tol = r.real("residual_tol");
          p.increment_tol = r.real("increment_tol");
          p.max_backtracks = r.integer("max_backtracks");
          p.regularization = r.real("regularization");
          p.length_floor = r.real("length_floor");
          return std::make_unique<StaticEquilibrium>(p, make_linear_solver(r.choice("linear_solver")));
        },
        "quasi-static continuation (--static): the equilibrium at every pseudo-time t, load factor "
        "ramped over load_ramp, Newton with a pseudo-transient regularisation K + mu M (docs/integrators.md "
        "7)");
  }
  reg.alias("genalpha", "generalized_alpha");
  reg.alias("central", "central_difference");
}

Registry<Integrator>& integrators() {
  static Registry<Integrator> reg = [] {
    Registry<Integrator> r("integrator");
    register_integrators(r);
    return r;
  }();
  return reg;
}

}  // namespace para
