// Newton on one implicit step of a StructuralModel (the demo canopy: membranes of both kinds,
// follower pressure, cables with drag, a payload with drag, gravity): the NewmarkSystem's
// Jacobian J = c_u ∂r/∂u + c_v ∂r/∂v + c_a M must be the exact derivative of its g for
// Newton to converge quadratically — for Newmark and at the α-levels of generalized-α and HHT —
// and the three linear solvers must reach the same step solution. The residual sequences are
// printed and recorded as test properties.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "demo_scene.hpp"
#include "generalized_alpha.hpp"
#include "newmark.hpp"
#include "newmark_system.hpp"
#include "para/fe/structural_model.hpp"
#include "para/solve/auto_solver.hpp"
#include "para/solve/klu_solver.hpp"
#include "para/solve/make_linear_solver.hpp"
#include "para/solve/newton.hpp"
#include "problem_registry.hpp"
#include "register.hpp"

namespace para {
namespace {

/// The step under test: from rest at t = 0 with Δt = 0.02 s the predictor is far off (the
/// pressure-driven canopy moves ≈ 2.5 cm in the step), so Newton takes several iterations.
constexpr double dt = 0.02;

StructuralModel demo() {
  return StructuralModel(demo_scene({.cells = 4, .pressure = 50.0}));
}

State at_rest(const Model& m) {
  const int n = m.n_dofs();
  return {0.0, Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
}

struct StepSolve {
  SolveReport report;
  Vec x;
  double x_scale = 0, g_scale = 0;
};

/// Binds a NewmarkSystem at the consistent start (a₀ from r = 0, by KLU Newton) and solves the
/// step with a Newton solver on `linear`.
StepSolve solve_step(const StructuralModel& model, NewmarkSystem::Coefficients c, const std::string& linear,
                     int max_iters = 50,
                     NewmarkSystem::Predictor predictor = NewmarkSystem::Predictor::Acceleration,
                     bool rate_test = true) {
  State s = at_rest(model);
  {  // consistent a₀
    NewtonSolver init({}, make_linear_solver("klu"));
    StepStats st;
    std::string note;
    EXPECT_EQ(consistent_acceleration(model, init, s, st, note), Status::Ok) << note;
  }
  NewmarkSystem sys;
  auto ls = make_linear_solver(linear);
  sys.bind(model, s, c, {!ls->symmetric(), 1e-3, predictor});
  NewtonOptions o;
  o.max_iters = max_iters;
  o.rate_test = rate_test;
  NewtonSolver newton(o, std::move(ls));
  EXPECT_EQ(sys.begin_step(s, dt), Status::Ok);
  StepSolve out;
  out.x.resize(model.n_dofs());
  sys.initial_guess(out.x);
  // The guess is the one asked for (from rest: u = v = 0, a = a₀ ≠ 0).
  const Vec expected = predictor == NewmarkSystem::Predictor::Acceleration ? Vec(0.5 * dt * dt * s.a)
                                                                           : Vec(Vec::Zero(model.n_dofs()));
  EXPECT_EQ((out.x - expected).lpNorm<Eigen::Infinity>(), 0.0) << NewmarkSystem::predictor_name(predictor);
  out.report = newton.solve(sys, out.x);
  out.x_scale = sys.x_scale();
  out.g_scale = sys.g_scale();
  return out;
}

std::string history(const SolveReport& r) {
  std::ostringstream s;
  s.precision(3);
  for (double v : r.residual_history) s << std::scientific << v << " ";
  return s.str();
}

/// The ratios r_{k+1}/r_k² over the asymptotic range: residuals below a tenth of the initial one
/// and above `floor` (clear of round-off). Quadratic convergence keeps them bounded; linear
/// convergence makes them grow like 1/r_k.
std::vector<double> quadratic_ratios(const SolveReport& r, double floor) {
  std::vector<double> tail;
  const double r0 = r.residual_history.front();
  for (double v : r.residual_history)
    if (v < 0.1 * r0 && v > floor) tail.push_back(v);
  std::vector<double> ratios;
  for (std::size_t i = 0; i + 1 < tail.size(); ++i) ratios.push_back(tail[i + 1] / (tail[i] * tail[i]));
  return ratios;
}

/// At least two ratios r_{k+1}/r_k², all ≤ 10 (N⁻¹): quadratic convergence.
void expect_quadratic(const SolveReport& r, double floor, const std::string& what) {
  const auto q = quadratic_ratios(r, floor);
  ASSERT_GE(q.size(), 2u) << what << ": too few iterations in the asymptotic range: " << history(r);
  for (double c : q) EXPECT_LE(c, 10.0) << what << ": " << history(r);
}

TEST(NewtonStep, ConvergesQuadraticallyOnANonlinearStructuralStep) {
  const StructuralModel model = demo();
  struct Case {
    std::string what;
    NewmarkSystem::Coefficients c;
  };
  const std::vector<Case> cases = {
      {"newmark trapezoidal", {0.5, 0.25, 0.0, 0.0}},
      {"newmark gamma 0.6", {0.6, 0.3025, 0.0, 0.0}},
      {"generalized-alpha rho 0.8",
       GeneralizedAlpha::coefficients(GeneralizedAlpha::Variant::ChungHulbert, 0.8)},
      {"hht rho 0.8", GeneralizedAlpha::coefficients(GeneralizedAlpha::Variant::Hht, 0.8)},
  };
  for (const auto& c : cases) {
    // The plain increment test (rate_test = false): its confirming iteration is the last entry.
    const StepSolve s = solve_step(model, c.c, "klu", 50, NewmarkSystem::Predictor::Acceleration, false);
    std::cout << "[ residuals ] " << c.what << ": " << history(s.report) << "\n";
    ::testing::Test::RecordProperty("residuals " + c.what, history(s.report));
    ASSERT_EQ(s.report.status, Status::Ok) << c.what << ": " << s.report.note;
    EXPECT_GE(s.report.iterations, 4) << c.what;  // a genuinely nonlinear step
    // Round-off of g here is ≈ 2e-12 N (seen as the last entries); judge above 1e-11 N.
    expect_quadratic(s.report, 1e-11, c.what);
    EXPECT_LE(s.report.residual_norm, 1e-8 * s.g_scale);
    EXPECT_LE(s.report.increment_norm, 1e-10 * s.x_scale);
  }
}

TEST(NewtonStep, SymmetricAndIterativeSolversReachTheKluSolution) {
  const StructuralModel model = demo();
  const NewmarkSystem::Coefficients c{0.5, 0.25, 0.0, 0.0};
  const StepSolve klu = solve_step(model, c, "klu");
  ASSERT_EQ(klu.report.status, Status::Ok) << klu.report.note;
  for (const std::string name : {"symmetric", "iterative"}) {
    const StepSolve other = solve_step(model, c, name, 200);
    std::cout << "[ residuals ] " << name << ": " << history(other.report) << "\n";
    ::testing::Test::RecordProperty("residuals " + name, history(other.report));
    ASSERT_EQ(other.report.status, Status::Ok) << name << ": " << other.report.note;
    EXPECT_LE((other.x - klu.x).lpNorm<Eigen::Infinity>(), 1e-9 * klu.x_scale)
        << name << ": |x - x_klu| = " << (other.x - klu.x).lpNorm<Eigen::Infinity>() << " m";
    EXPECT_GE(other.report.iterations, klu.report.iterations) << name;
  }
  // The symmetric variant drops the follower-pressure load stiffness: its convergence is linear
  // (the same criterion that passes for KLU fails), and it needs more iterations to meet the
  // increment test (the rate test, which bounds the error by ρ/(1 − ρ)‖Δx‖, narrows the gap: 7
  // iterations each here).
  using P = NewmarkSystem::Predictor;
  const StepSolve sym = solve_step(model, c, "symmetric", 200, P::Acceleration, false);
  const StepSolve klu_plain = solve_step(model, c, "klu", 50, P::Acceleration, false);
  EXPECT_GT(sym.report.iterations, klu_plain.report.iterations);
  const auto q = quadratic_ratios(sym.report, 1e-11);
  ASSERT_FALSE(q.empty());
  EXPECT_GT(*std::max_element(q.begin(), q.end()), 10.0) << history(sym.report);
}

TEST(NewtonStep, EveryPredictorReachesTheSameStepSolution) {
  // The initial guess changes the path, not the answer: displacement, velocity and acceleration
  // guesses (the last 1.2 cm away here, a₀ from the 50 Pa pressure) end at the same root.
  const StructuralModel model = demo();
  const NewmarkSystem::Coefficients c{0.5, 0.25, 0.0, 0.0};
  using P = NewmarkSystem::Predictor;
  const StepSolve ref = solve_step(model, c, "klu", 50, P::Displacement);
  ASSERT_EQ(ref.report.status, Status::Ok) << ref.report.note;
  for (const P p : {P::Velocity, P::Acceleration}) {
    const StepSolve other = solve_step(model, c, "klu", 50, p);
    ASSERT_EQ(other.report.status, Status::Ok) << other.report.note;
    EXPECT_LE((other.x - ref.x).lpNorm<Eigen::Infinity>(), 1e-9 * ref.x_scale)
        << NewmarkSystem::predictor_name(p);
  }
  // By name, through the registry; an unknown name is an error that lists the valid ones.
  for (const std::string name : {"displacement", "velocity", "acceleration"}) {
    EXPECT_EQ(NewmarkSystem::predictor_name(NewmarkSystem::predictor_from_name(name)), name);
    auto integ = integrators().make("generalized_alpha", {{"predictor", name}});
    EXPECT_EQ(integ->describe().at("predictor"), name);
  }
  EXPECT_EQ(integrators().make("newmark", {})->describe().at("predictor"), "acceleration");
  try {
    integrators().make("newmark", {{"predictor", "extrapolate"}});
    ADD_FAILURE() << "an unknown predictor was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("acceleration"), std::string::npos) << e.what();
  }
}

TEST(NewtonStep, AutoGivesTheDefaultProblemsTheSolverTheirMeasurementsChose) {
  // docs/performance.md §2 (bench/bm_problem_solvers.cpp and the runs): MUMPS on the default
  // cross (AMD's F / N_LU = 55, above the threshold 50: its run −11 %), KLU on the default
  // parafoil (F = 3·10⁶ flops, below 10⁷: its runs lean on KLU's cheaper solves with kept
  // factors) and on the ring-slot (F / N_LU = 45: many small fronts), from their patterns alone.
  for (const auto& [name, expect] : {std::pair{"cross", "mumps"}, {"parafoil", "klu"}, {"ringslot", "klu"}}) {
    const auto problem = problems().make(name, {});
    const auto model = problem->make_model();
    AutoLinearSolver solver;
    ASSERT_EQ(solver.analyze(model->pattern()), Status::Ok) << name;
    EXPECT_EQ(solver.name(), expect) << name << ": F = " << solver.estimated_flops()
                                     << ", F / N_LU = " << solver.estimated_density();
  }
}

TEST(NewtonStep, KluScalingNamesReachTheKluThatFactors) {
  // klu_scaling's names are KLU's own scale codes (klu.h, Common.scale: 0 none, 1 sum, 2 max),
  // through the registry to the KLU inside Newton, alone or inside auto.
  const std::pair<const char*, int> codes[] = {{"none", 0}, {"sum", 1}, {"max", 2}};
  for (const std::string ls : {"klu", "auto"})
    for (const auto& [name, code] : codes) {
      auto integ = integrators().make("newmark", {{"linear_solver", ls}, {"klu_scaling", name}});
      auto& newmark = dynamic_cast<Newmark&>(*integ);
      const auto& newton = dynamic_cast<const NewtonSolver&>(newmark.stepper().solver());
      const LinearSolver& linear = newton.linear_solver();
      const int scale = ls == "klu" ? dynamic_cast<const KluSolver&>(linear).options().scale
                                    : dynamic_cast<const AutoLinearSolver&>(linear).options().klu.scale;
      EXPECT_EQ(scale, code) << ls << ", klu_scaling = " << name;
    }
}

TEST(NewtonStep, RegistryPathUsesTheChosenSolverForTheSameStep) {
  // The same step through integrators().make(...): the state after one step agrees between the
  // linear_solver choices, the symmetric one reports the load stiffness as dropped, and auto
  // records the solver it chose (KLU on this small scene).
  const StructuralModel model = demo();
  std::vector<State> ends;
  for (const std::string ls : {"klu", "umfpack", "mumps", "auto", "symmetric", "iterative"}) {
    auto integ = integrators().make("newmark", {{"linear_solver", ls}, {"max_iters", "200"}});
    State s = at_rest(model);
    ASSERT_EQ(integ->init(model, s), Status::Ok) << ls;
    const StepResult r = integ->step(s, dt);
    ASSERT_EQ(r.status, Status::Ok) << ls << ": " << r.note;
    EXPECT_GE(r.stats.factorizations, r.stats.newton_iters) << ls;
    EXPECT_EQ(integ->describe().at("linear_solver"), ls);
    EXPECT_EQ(integ->describe().at("load_stiffness").substr(0, 4), ls == "symmetric" ? "fals" : "true");
    EXPECT_EQ(integ->describe().count("linear_solver_used"), ls == "auto" ? 1u : 0u);
    if (ls == "auto") {
      EXPECT_EQ(integ->describe().at("linear_solver_used"), "klu");
    }
    ends.push_back(s);
  }
  const double scale = ends[0].u.lpNorm<Eigen::Infinity>();
  for (std::size_t i = 1; i < ends.size(); ++i) {
    EXPECT_LE((ends[i].u - ends[0].u).lpNorm<Eigen::Infinity>(), 1e-8 * scale) << i;
    EXPECT_EQ(ends[i].t, dt);
  }
}

TEST(NewtonStep, OnePassResidualAndJacobianEqualTheTwoPassesAndSetTheSameForceScale) {
  // g(x₀) and J(x₀) from one element pass (what Newton asks for at the start of a step) equal the
  // separate evaluations bit for bit, and the force scale taken from that g(x₀) equals the one
  // prepare_scales() (KINSOL's path) finds; at the generalized-α levels too.
  const StructuralModel model = demo();
  State s = at_rest(model);
  {
    NewtonSolver init({}, make_linear_solver("klu"));
    StepStats st;
    std::string note;
    ASSERT_EQ(consistent_acceleration(model, init, s, st, note), Status::Ok) << note;
  }
  for (const NewmarkSystem::Coefficients c :
       {NewmarkSystem::Coefficients{}, NewmarkSystem::Coefficients{0.6, 0.3025, 0.2, 0.3}}) {
    NewmarkSystem one, two;
    one.bind(model, s, c, {});
    two.bind(model, s, c, {});
    ASSERT_EQ(one.begin_step(s, dt), Status::Ok);
    ASSERT_EQ(two.begin_step(s, dt), Status::Ok);
    Vec x0(model.n_dofs()), g1, g2;
    one.initial_guess(x0);
    PatternMatrix J1(model.pattern()), J2(model.pattern());
    ASSERT_EQ(one.eval_with_jacobian(x0, g1, J1).g, Status::Ok);
    two.prepare_scales();
    ASSERT_EQ(two.eval(x0, g2), Status::Ok);  // reuses prepare_scales()'s g(x₀)
    ASSERT_EQ(two.eval_jacobian(x0, J2), Status::Ok);
    EXPECT_EQ(g1, g2);
    EXPECT_TRUE(std::equal(J1.values().begin(), J1.values().end(), J2.values().begin()));
    EXPECT_EQ(one.g_scale(), two.g_scale());
    EXPECT_GT(one.g_scale(), 0.0);
    // Away from x₀ the one pass is the two passes too.
    const Vec x1 = x0 + Vec::Constant(x0.size(), 1e-4);
    ASSERT_EQ(one.eval_with_jacobian(x1, g1, J1).J, Status::Ok);
    ASSERT_EQ(two.eval(x1, g2), Status::Ok);
    ASSERT_EQ(two.eval_jacobian(x1, J2), Status::Ok);
    EXPECT_EQ(g1, g2);
    EXPECT_TRUE(std::equal(J1.values().begin(), J1.values().end(), J2.values().begin()));
  }
}

}  // namespace
}  // namespace para
