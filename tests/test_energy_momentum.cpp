// The energy–momentum scheme (#16; integrators/energy_momentum.hpp, docs/energy-momentum.md):
//  * Model::discrete_step's Jacobian (∂/∂u_b, ∂/∂v, ∂/∂a) against central differences on a scene
//    with every term (membranes, taut and slack cables, pressure, drag with wind, gravity, η(t),
//    Kelvin–Voigt λ, a cut-length schedule, a moving support, a constrained edge), every entry;
//  * on a linear SDOF (the default discrete_step, the midpoint rule) the trapezoidal rule's
//    closed form: u_n = cos(n ω̃ h) with ω̃ h = 2 atan(ω h/2), amplitude kept (ρ = 1);
//  * an undamped canopy and payload in free flight whose lines go slack and taut again and again:
//    the ledger's energy balance to Newton's tolerance where the trapezoidal rule (Newmark
//    γ = ½, β = ¼) gains energy at the same steps; linear and angular momentum to round-off;
//  * with damping, drag, pressure, a cut-length schedule and a moving support the balance stays
//    at Newton's tolerance (the scheme's own works of every force, W_act included);
//  * second order on the pendulum against GSL's RK8(9) at 1e-12;
//  * the energy-decaying variant (ρ∞ < 1): its amplification matrix on the SDOF against the
//    closed form, both eigenvalues → −ρ∞ as ωh → ∞; in free flight the energy never rises
//    (to Newton's tolerance) and falls, linear momentum is kept; first order on the pendulum.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "demo_scene.hpp"
#include "energy_momentum.hpp"
#include "para/energy_ledger.hpp"
#include "para/fe/jacobian_check.hpp"
#include "para/fe/material.hpp"
#include "para/fe/structural_model.hpp"
#include "para/linear_model.hpp"
#include "para/run.hpp"
#include "register.hpp"
#include "scenes.hpp"

namespace para {
namespace {

enum class Wrt { Ub, V, A };

/// Dense central-difference ∂r̄/∂(u_b | v | a) of the discrete step.
MatX fd_discrete(const Model& m, const DiscreteStep& st, const Vec& ub, const Vec& v, const Vec& a, Wrt w,
                 double h) {
  const int n = m.n_dofs();
  MatX J(n, n);
  Vec up = ub, vp = v, ap = a, rp(n), rm(n);
  Vec& x = w == Wrt::Ub ? up : (w == Wrt::V ? vp : ap);
  const Vec x0 = x;
  for (int j = 0; j < n; ++j) {
    const double hj = h * (1.0 + std::abs(x0[j]));
    x[j] = x0[j] + hj;
    m.discrete_step(st, up, vp, ap, {}, &rp, nullptr, nullptr);
    x[j] = x0[j] - hj;
    m.discrete_step(st, up, vp, ap, {}, &rm, nullptr, nullptr);
    x[j] = x0[j];
    J.col(j) = (rp - rm) / (2 * hj);
  }
  return J;
}

TEST(EnergyMomentum, DiscreteStepJacobianMatchesCentralDifferencesWithEveryTerm) {
  Scene s = demo_scene({.cells = 3, .line_segments = 2, .lambda = 2e-3});
  s.air.wind = Vec3(1.5, 0.5, 0);
  s.schedules.push_back(TimeFunction::ramp(0, 1.0, 1, 0.9));
  s.cables.back().schedule = 0;
  s.fixed.assign(s.nodes.size(), {false, false, false});
  for (std::size_t N = 0; N < s.nodes.size(); ++N)
    if (std::abs(s.nodes[N].y() + 1.0) < 1e-12) s.fixed[N][1] = true;  // one edge keeps u_y = 0
  s.fixed[0] = {true, true, true};                                     // a corner driven along z
  s.schedules.push_back(TimeFunction::ramp(0, 0.0, 1, 1.0));
  s.prescribed.push_back({0, 2, 0.05, 1});
  const StructuralModel m(s);
  std::mt19937 gen(7);
  std::normal_distribution<double> nd;
  const int n = m.n_dofs();
  // u_a: a slightly stretched canopy; u_b: u_a plus a step's worth of motion.
  Eigen::Matrix3Xd x(3, m.n_nodes());
  for (int N = 0; N < m.n_nodes(); ++N)
    x.col(N) = Vec3(1.004 * s.nodes[N].x(), 0.998 * s.nodes[N].y(), s.nodes[N].z()) +
               0.001 * Vec3(nd(gen), nd(gen), nd(gen));
  const Vec ua = verify::displacement_for(m, x);
  const Vec ub = ua + Vec::NullaryExpr(n, [&] { return 2e-3 * nd(gen); });
  const Vec v = Vec::NullaryExpr(n, [&] { return 3.0 * nd(gen); });
  const Vec a = Vec::NullaryExpr(n, [&] { return 10.0 * nd(gen); });
  for (double alpha : {0.0, 0.3})
    for (Wrt w : {Wrt::Ub, Wrt::V, Wrt::A}) {
      const DiscreteStep st{0.3, 0.01, &ua, alpha};
      const JacobianCoeffs c{w == Wrt::Ub ? 1.0 : 0.0, w == Wrt::V ? 1.0 : 0.0, w == Wrt::A ? 1.0 : 0.0};
      PatternMatrix J(m.pattern());
      ASSERT_EQ(m.discrete_step(st, ub, v, a, c, nullptr, &J, nullptr), Status::Ok);
      const MatX Ja = J.to_dense(), Jf = fd_discrete(m, st, ub, v, a, w, w == Wrt::A ? 0.1 : 1e-7);
      const double scale = Jf.cwiseAbs().maxCoeff();
      Eigen::Index i = 0, j = 0;
      const double err = (Jf - Ja).cwiseAbs().maxCoeff(&i, &j);
      const std::string name =
          std::string(w == Wrt::Ub ? "u_b" : (w == Wrt::V ? "v" : "a")) + " alpha " + std::to_string(alpha);
      EXPECT_LE(err, 1e-6 * scale) << name << " worst (" << i << ", " << j << "): fd " << Jf(i, j)
                                   << " analytic " << Ja(i, j) << " (" << m.dof_name(static_cast<int>(i))
                                   << ", " << m.dof_name(static_cast<int>(j)) << ")";
      int missing = 0;
      for (int col = 0; col < n; ++col)
        for (int row = 0; row < n; ++row)
          if (std::abs(Jf(row, col)) > 1e-9 * scale && m.pattern().slot(row, col) < 0) ++missing;
      EXPECT_EQ(missing, 0) << name;
    }
  // As u_b → u_a with v and a fixed, r̄ tends to r(t_m, u_a, v, a) (the discrete gradient is a
  // gradient): the difference shrinks in proportion to the step.
  Vec r_dg(n), r_mid(n);
  std::vector<double> gap;
  for (double eps : {1e-3, 1e-4}) {
    const Vec ub_near = ua + eps * (ub - ua);
    const Vec um = 0.5 * (ua + ub_near);
    // The supports' velocity differs (the chord's vs the schedule's): compare at a state whose
    // support does not move within the step, t_m beyond the ramp's end.
    const DiscreteStep late{1.5, 0.01, &ua};
    ASSERT_EQ(m.discrete_step(late, ub_near, v, a, {}, &r_dg, nullptr, nullptr), Status::Ok);
    ASSERT_EQ(m.residual(late.t_a + 0.5 * late.h, um, v, a, r_mid), Status::Ok);
    gap.push_back((r_dg - r_mid).lpNorm<Eigen::Infinity>() / r_mid.lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(gap[1], 0.2 * gap[0]) << gap[0] << " " << gap[1];
  EXPECT_LT(gap[1], 1e-5);
}

/// The undamped linear oscillator m = 1, k = ω².
LinearModel sdof_model(double w) {
  MatX M(1, 1), C(0, 0), K(1, 1);
  M << 1.0;
  K << w * w;
  return LinearModel(M, C, K);
}

TEST(EnergyMomentum, LinearSdofIsTheTrapezoidalRuleClosedForm) {
  // m = 1, k = ω² = 4, u0 = 1, v0 = 0: u_n = cos(n ω̃ h), v_n = −ω sin(n ω̃ h) with
  // tan(ω̃ h/2) = ω h/2 (the midpoint rule's phase; amplitude exactly 1, no dissipation).
  const double w = 2.0;
  const LinearModel model = sdof_model(w);
  for (double h : {0.05, 0.4, 2.0}) {
    auto integ = integrators().make("energy_momentum", {});
    State s;
    s.u = Vec::Constant(1, 1.0);
    s.v = Vec::Zero(1);
    ASSERT_EQ(integ->init(model, s), Status::Ok);
    const double wt = 2 * std::atan(w * h / 2) / h;
    double worst = 0;
    for (int k = 1; k <= 200; ++k) {
      ASSERT_EQ(integ->step(s, h).status, Status::Ok);
      worst = std::max(
          {worst, std::abs(s.u[0] - std::cos(k * wt * h)), std::abs(s.v[0] + w * std::sin(k * wt * h)) / w});
    }
    EXPECT_LT(worst, 1e-8) << "h = " << h;
  }
}

/// The canopy of the demo scene with its payload in free flight (no gravity, air, pressure or
/// damping): the payload leaves at 8 m/s away from the canopy, which spins about the lines' axis,
/// and the lines (slack at the start) snap taut and go slack again.
Scene free_flight_scene(bool tension_field = false) {
  Scene s = demo_scene({.cells = 2, .line_segments = 1, .pressure = 0.0, .eta = 0.0});
  s.gravity = Vec3::Zero();
  s.air.density = 0;
  s.pressure_groups.clear();
  if (tension_field) {
    auto& f = s.membrane_properties[0];
    f.material = std::make_shared<TensionFieldMembrane>(f.youngs_modulus, f.poisson_ratio, f.thickness);
  }
  return s;
}

State free_flight_start(const StructuralModel& m) {
  const int payload = m.n_nodes() - 1;
  Eigen::Matrix3Xd V(3, m.n_nodes());
  const Vec3 omega(0.3, -0.2, 3.0);
  for (int N = 0; N < m.n_nodes(); ++N) V.col(N) = omega.cross(m.scene().nodes[N]);
  V.col(payload) += Vec3(0.5, 0, -8.0);
  State s;
  s.u = Vec::Zero(m.n_dofs());
  m.dofs().gather(V, s.v);
  return s;
}

/// Linear and angular momentum about the origin, P = Σ (M v)_N, L = Σ x_N × (M v)_N.
std::pair<Vec3, Vec3> momenta(const StructuralModel& m, const State& s) {
  PatternMatrix M(m.pattern());
  m.mass(M);
  Vec p;
  M.multiply(s.v, p);
  Eigen::Matrix3Xd x(3, m.n_nodes()), Pn(3, m.n_nodes());
  m.positions(s.t, s.u, x);
  m.dofs().scatter(p, Pn, nullptr);
  Vec3 P = Vec3::Zero(), L = Vec3::Zero();
  for (int N = 0; N < m.n_nodes(); ++N) {
    P += Pn.col(N);
    L += x.col(N).cross(Pn.col(N));
  }
  return {P, L};
}

class Trace final : public RunObserver {
 public:
  explicit Trace(const StructuralModel& m) : m_(m) {}
  void output(const State& s, const StepResult&, const StepStats&, const EnergyLedger& ledger) override {
    balance.push_back(ledger.balance());
    scale = ledger.energy_scale();
    const auto [P, L] = momenta(m_, s);
    if (P0.hasNaN()) P0 = P, L0 = L;
    dP = std::max(dP, (P - P0).norm());
    dL = std::max(dL, (L - L0).norm());
    m_.cable_axial_forces(s.t, s.u, force);
    std::vector<char> taut(static_cast<std::size_t>(force.size()));
    for (Eigen::Index k = 0; k < force.size(); ++k) taut[static_cast<std::size_t>(k)] = force[k] > 0;
    if (!last_taut.empty())
      for (std::size_t k = 0; k < taut.size(); ++k) switches += taut[k] != last_taut[k];
    last_taut = taut;
  }
  std::vector<double> balance;
  double scale = 0, dP = 0, dL = 0;
  Vec3 P0 = Vec3::Constant(std::nan("")), L0;
  int switches = 0;

 private:
  const StructuralModel& m_;
  Vec force;
  std::vector<char> last_taut;
};

struct FlightResult {
  RunSummary sum;
  double worst_balance = 0, scale = 0, dP = 0, dL = 0, P = 0, L = 0;
  int switches = 0;
};

FlightResult fly(const StructuralModel& m, const std::string& scheme, const ParamSet& params, double dt,
                 double t_end) {
  auto integ = integrators().make(scheme, params);
  State s = free_flight_start(m);
  const auto [P, L] = momenta(m, s);
  EXPECT_EQ(integ->init(m, s), Status::Ok);
  Trace trace(m);
  RunControl c;
  c.t_end = t_end;
  c.dt = dt;
  c.stability.enabled = false;
  FlightResult r;
  r.sum = run(m, *integ, s, c, &trace);
  for (double b : trace.balance) r.worst_balance = std::max(r.worst_balance, std::abs(b));
  r.scale = trace.scale;
  r.dP = trace.dP;
  r.dL = trace.dL;
  r.P = P.norm();
  r.L = L.norm();
  r.switches = trace.switches;
  return r;
}

TEST(EnergyMomentum, FreeFlightKeepsEnergyAndMomentaAcrossSlackTautSnaps) {
  const StructuralModel m(free_flight_scene());
  const double dt = 2e-3, t_end = 0.6;
  const FlightResult em = fly(m, "energy_momentum", {}, dt, t_end);
  const FlightResult tr = fly(m, "newmark", {{"gamma", "0.5"}, {"beta", "0.25"}}, dt, t_end);
  ASSERT_EQ(em.sum.status, Status::Ok) << em.sum.reason;
  ASSERT_EQ(tr.sum.status, Status::Ok) << tr.sum.reason;
  EXPECT_EQ(em.sum.rejected, 0);
  // The lines go taut and slack again many times (counted at the steps' ends).
  EXPECT_GE(em.switches, 8);
  // Newton converges to ‖g‖ ≤ 1e-8 g_scale, ‖Δx‖ ≤ 1e-10 x_scale; the balance per step is Δu·g.
  const double em_rel = em.worst_balance / em.scale, tr_rel = tr.worst_balance / tr.scale;
  EXPECT_LT(em_rel, 1e-7) << "energy-momentum balance " << em.worst_balance << " J of " << em.scale;
  // The trapezoidal rule at the same steps: the snaps change the energy by orders more.
  EXPECT_GT(tr_rel, 1e3 * em_rel) << "trapezoidal " << tr_rel << ", energy-momentum " << em_rel;
  // Linear and angular momentum: the discrete gradient is equal, opposite and moment-free.
  EXPECT_LT(em.dP, 1e-9 * em.P) << em.dP << " of " << em.P;
  EXPECT_LT(em.dL, 1e-9 * em.L) << em.dL << " of " << em.L;
  std::cout << "free flight: " << em.switches << " slack/taut switches; energy balance / scale: "
            << "energy-momentum " << em_rel << ", trapezoidal " << tr_rel << "; |dP|/|P| " << em.dP / em.P
            << ", |dL|/|L| " << em.dL / em.L << "; trapezoidal |dL|/|L| " << tr.dL / tr.L << "\n";
}

TEST(EnergyMomentum, FreeFlightWithTheTensionFieldLawKeepsEnergyAcrossItsStates) {
  // The same flight with the wrinkling law: the canopy's elements go taut, wrinkled and slack.
  const StructuralModel m(free_flight_scene(true));
  const double dt = 2e-3, t_end = 0.6;
  const FlightResult em = fly(m, "energy_momentum", {}, dt, t_end);
  const FlightResult tr = fly(m, "newmark", {{"gamma", "0.5"}, {"beta", "0.25"}}, dt, t_end);
  ASSERT_EQ(em.sum.status, Status::Ok) << em.sum.reason;
  // The states the elements passed through (counted over the outputs, all elements).
  State s = free_flight_start(m);
  auto integ = integrators().make("energy_momentum", {});
  ASSERT_EQ(integ->init(m, s), Status::Ok);
  std::vector<MembraneStressState> st;
  std::set<int> seen;
  int changes = 0;
  std::vector<int> last;
  for (int k = 0; k < static_cast<int>(t_end / dt); ++k) {
    ASSERT_EQ(integ->step(s, dt).status, Status::Ok);
    m.membrane_stress_states(s.t, s.u, st);
    std::vector<int> now;
    for (const auto& e : st) now.push_back(e.law_state), seen.insert(e.law_state);
    if (!last.empty())
      for (std::size_t i = 0; i < now.size(); ++i) changes += now[i] != last[i];
    last = now;
  }
  EXPECT_EQ(seen.size(), 3u) << "taut, wrinkled and slack";
  EXPECT_GE(changes, 20);
  const double em_rel = em.worst_balance / em.scale, tr_rel = tr.worst_balance / tr.scale;
  EXPECT_LT(em_rel, 1e-7) << "energy-momentum balance " << em.worst_balance << " J of " << em.scale;
  EXPECT_LT(em.dP, 1e-9 * em.P);
  EXPECT_LT(em.dL, 1e-9 * em.L);
  ASSERT_EQ(tr.sum.status, Status::Ok) << tr.sum.reason;
  EXPECT_GT(tr_rel, 1e3 * em_rel) << "trapezoidal " << tr_rel << ", energy-momentum " << em_rel;
  std::cout << "tension field in free flight: " << changes << " element state changes; balance / scale "
            << em_rel << " (trapezoidal " << tr_rel << "); |dL|/|L| " << em.dL / em.L << "\n";
}

TEST(EnergyMomentum, DampedDrivenBalanceIsTheSchemesOwnWorks) {
  // Pressure, gravity, drag with wind, η(t), Kelvin–Voigt λ, a reefing line (cut-length
  // schedule) and a moving support: every work term in the ledger is the scheme's own, so the
  // balance stays at Newton's tolerance while each term is large.
  Scene s = demo_scene({.cells = 2, .line_segments = 2, .lambda = 1e-3});
  s.air.wind = Vec3(2.0, 0.5, 0);
  s.schedules.push_back(TimeFunction::ramp(0, 1.0, 0.3, 0.9));
  for (auto& c : s.cables)
    if (c.cut_length > 1.0) c.schedule = 0;  // the suspension lines reef to 90 %
  s.fixed.assign(s.nodes.size(), {false, false, false});
  s.fixed[0] = {true, true, true};
  s.schedules.push_back(TimeFunction::ramp(0, 0.0, 0.3, 1.0));
  s.prescribed.push_back({0, 2, 0.1, 1});
  const StructuralModel m(s);
  class Works final : public RunObserver {
   public:
    void output(const State&, const StepResult&, const StepStats&, const EnergyLedger& l) override {
      worst = std::max(worst, std::abs(l.balance()));
      ext = l.w_ext(), drag = l.w_drag(), damp = l.w_damp(), act = l.w_act(), scale = l.energy_scale();
    }
    double worst = 0, ext = 0, drag = 0, damp = 0, act = 0, scale = 0;
  };
  auto run_with = [&](const std::string& scheme, const ParamSet& p) {
    auto integ = integrators().make(scheme, p);
    State st;
    st.u = Vec::Zero(m.n_dofs());
    st.v = Vec::Zero(m.n_dofs());
    EXPECT_EQ(integ->init(m, st), Status::Ok);
    Works works;
    RunControl c;
    c.t_end = 0.5;
    c.dt = 2e-3;
    const RunSummary sum = run(m, *integ, st, c, &works);
    EXPECT_EQ(sum.status, Status::Ok) << scheme << ": " << sum.reason;
    return works;
  };
  const Works em = run_with("energy_momentum", {});
  // Each work term is a sizeable part of the energy scale …
  for (double w : {em.ext, em.drag, em.damp, em.act})
    EXPECT_GT(std::abs(w), 1e-2 * em.scale)
        << "ext " << em.ext << " drag " << em.drag << " damp " << em.damp << " act " << em.act;
  // … and the balance is Newton's tolerance, where the trapezoidal rule's ledger (trapezoidal
  // works) misses it by orders more at the same steps.
  EXPECT_LT(em.worst, 1e-7 * em.scale) << em.worst << " J of " << em.scale;
  const Works tr = run_with("newmark", {{"gamma", "0.5"}, {"beta", "0.25"}});
  EXPECT_GT(tr.worst, 1e3 * em.worst)
      << "trapezoidal " << tr.worst << " J, energy-momentum " << em.worst << " J";
  std::cout << "damped and driven: balance " << em.worst / em.scale << " of the scale " << em.scale
            << " J (trapezoidal " << tr.worst / tr.scale << "); W_ext " << em.ext << ", W_drag " << em.drag
            << ", W_damp " << em.damp << ", W_act " << em.act << " J\n";
}

/// Errors ‖u(1 s) − u_ref‖∞ of `params` at the steps hs on the pendulum: a bob on an elastic line
/// (EA = 1e4 N, stretched by the tension at release, m g cos θ₀ L/EA, so that the axial mode is not
/// set ringing) from θ₀ = 60°, against GSL's RK8(9) at rtol 1e-12.
std::vector<double> pendulum_errors(const ParamSet& params, const std::vector<double>& hs) {
  const double L = 1.0, m = 1.0, g = 9.81, EA = 1e4;
  const double stretch = 1 + m * g * std::cos(std::numbers::pi / 3) / EA;
  const Vec3 bob = L * stretch * Vec3(std::sin(std::numbers::pi / 3), 0, -std::cos(std::numbers::pi / 3));
  const StructuralModel model(test::pendulum_scene(bob, EA, m, L, g));
  auto solve = [&](const std::string& scheme, const ParamSet& p, double h) {
    auto integ = integrators().make(scheme, p);
    State s;
    s.u = Vec::Zero(model.n_dofs());
    s.v = Vec::Zero(model.n_dofs());
    EXPECT_EQ(integ->init(model, s), Status::Ok);
    RunControl c;
    c.t_end = 1.0;
    c.dt = h;
    c.output_every = 1.0;
    EXPECT_EQ(run(model, *integ, s, c).status, Status::Ok);
    return s.u;
  };
  const Vec ref = solve("gsl", {{"rtol", "1e-12"}, {"atol", "1e-14"}}, 1.0 / 320);
  std::vector<double> err;
  for (double h : hs) err.push_back((solve("energy_momentum", params, h) - ref).lpNorm<Eigen::Infinity>());
  return err;
}

/// Observed orders between successive halvings of the step, each within `tol` of `order`.
void expect_orders(const std::vector<double>& hs, const std::vector<double>& err, double order, double tol,
                   const std::string& what) {
  for (std::size_t k = 1; k < err.size(); ++k) {
    const double observed = std::log2(err[k - 1] / err[k]);
    std::cout << what << ", h = " << hs[k] << ": error " << err[k] << ", observed order " << observed << "\n";
    EXPECT_NEAR(observed, order, tol) << what << ": errors " << err[k - 1] << " " << err[k];
  }
}

TEST(EnergyMomentum, SecondOrderOnThePendulum) {
  const std::vector<double> hs = {1.0 / 40, 1.0 / 80, 1.0 / 160, 1.0 / 320};
  expect_orders(hs, pendulum_errors({}, hs), 2.0, 0.2, "energy-momentum");
}

TEST(EnergyMomentum, DecayingVariantAmplificationMatrixIsTheClosedForm) {
  // SDOF m = 1, k = ω²; with w = h v and α = (1 − ρ∞)/(2(1 + ρ∞)) one step is L [u1, w1] = R [u0, w0],
  //   L = [[1, −(½ + α)], [Ω²(½ + α), 1]],   R = [[1, ½ − α], [−Ω²(½ − α), 1]],   Ω = ωh.
  const double w = 3.0;
  const LinearModel model = sdof_model(w);
  for (double rho : {0.0, 0.5, 0.8, 1.0}) {
    const double al = (1 - rho) / (2 * (1 + rho));
    for (double Om : {0.1, 1.0, 10.0, 1e5}) {
      const double h = Om / w;
      Eigen::Matrix2d L, R, A;
      L << 1, -(0.5 + al), Om * Om * (0.5 + al), 1;
      R << 1, 0.5 - al, -Om * Om * (0.5 - al), 1;
      const Eigen::Matrix2d expected = L.inverse() * R;
      for (int col = 0; col < 2; ++col) {
        auto integ = integrators().make("energy_momentum", {{"rho_inf", std::to_string(rho)}});
        State s;
        s.u = Vec::Constant(1, col == 0 ? 1.0 : 0.0);
        s.v = Vec::Constant(1, col == 1 ? 1.0 / h : 0.0);
        ASSERT_EQ(integ->init(model, s), Status::Ok);
        ASSERT_EQ(integ->step(s, h).status, Status::Ok);
        A(0, col) = s.u[0];
        A(1, col) = h * s.v[0];
      }
      EXPECT_LT((A - expected).cwiseAbs().maxCoeff(), 1e-9 * (1 + expected.cwiseAbs().maxCoeff()))
          << "rho_inf " << rho << " Omega " << Om << "\n"
          << A << "\nexpected\n"
          << expected;
      const double radius = A.eigenvalues().cwiseAbs().maxCoeff();
      if (Om == 1e5) {
        EXPECT_NEAR(radius, rho, 1e-3) << "spectral radius at Omega = 1e5, rho_inf " << rho;
      } else {
        EXPECT_LE(radius, 1 + 1e-12) << "rho_inf " << rho << " Omega " << Om;
      }
    }
  }
}

TEST(EnergyMomentum, DecayingVariantLosesEnergyEveryStepAndKeepsLinearMomentum) {
  const StructuralModel m(free_flight_scene());
  auto integ = integrators().make("energy_momentum", {{"rho_inf", "0.5"}});
  State s = free_flight_start(m);
  const auto [P, L] = momenta(m, s);
  ASSERT_EQ(integ->init(m, s), Status::Ok);
  Trace trace(m);
  RunControl c;
  c.t_end = 0.6;
  c.dt = 2e-3;
  const RunSummary sum = run(m, *integ, s, c, &trace);
  ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
  // No works: the balance is KE + SE − (KE + SE)_0, which the scheme may only lower.
  double rise = 0;
  for (std::size_t k = 1; k < trace.balance.size(); ++k)
    rise = std::max(rise, trace.balance[k] - trace.balance[k - 1]);
  EXPECT_LT(rise, 1e-9 * trace.scale) << "largest rise of the energy in one step";
  // It removes what the high-frequency motion of the snaps carries (the payload's and the spin's
  // rigid motion, most of the energy, it leaves): 0.6 % of the scale, measured; the conserving
  // scheme's balance on the same flight is 1e-13.
  EXPECT_LT(trace.balance.back(), -1e-3 * trace.scale) << "the variant dissipates";
  EXPECT_LT(trace.dP, 1e-9 * P.norm());
  std::cout << "rho_inf = 0.5 in free flight: energy " << trace.balance.back() / trace.scale
            << " of the scale over 0.6 s; |dL|/|L| " << trace.dL / L.norm() << "\n";
}

TEST(EnergyMomentum, DecayingVariantIsFirstOrderOnThePendulum) {
  const std::vector<double> hs = {1.0 / 80, 1.0 / 160, 1.0 / 320, 1.0 / 640};
  expect_orders(hs, pendulum_errors({{"rho_inf", "0.5"}}, hs), 1.0, 0.15, "rho_inf 0.5");
}

TEST(EnergyMomentum, RefusesASymmetricLinearSolver) {
  try {
    (void)integrators().make("energy_momentum", {{"linear_solver", "symmetric"}});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("linear_solver=symmetric"), std::string::npos) << e.what();
  }
  for (const char* bad : {"-0.1", "1.5", "nan"}) {
    try {
      (void)integrators().make("energy_momentum", {{"rho_inf", bad}});
      FAIL() << "rho_inf " << bad << ": expected an InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("rho_inf"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace para
