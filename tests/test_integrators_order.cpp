// Global behaviour of the integrators through the shared run() loop, against closed forms:
//  * observed order of the global error when halving Δt, on u'' + u = 0 and on a forced, damped
//    SDOF with its exact solution (2 for Newmark γ = ½, 1 for γ > ½, 2 for HHT, generalized-α and
//    central difference);
//  * the energy of a linear undamped multi-DOF model: conserved to round-off by the trapezoidal
//    rule; for γ > ½ dissipated by exactly the amount the modal closed form predicts;
//  * central difference: stable just below 2/ω_max and unstable just above, with ω_max from a
//    dense generalized eigenvalue solve of (K, M_L), and the reported estimate within a factor;
//  * Rayleigh damping: the decay of an SDOF (a LinearModel and a StructuralModel cable + mass)
//    matches ξ = η/(2ω) + λω/2 within 1 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "central_difference.hpp"
#include "para/fe/structural_model.hpp"
#include "para/linear_model.hpp"
#include "para/run.hpp"
#include "register.hpp"

namespace para {
namespace {

std::string str(double x) {
  return format_param(x);
}

// --- closed forms ---------------------------------------------------------------------------

/// m ü + c u̇ + k u = F sin(w t), u(0) = u0, u̇(0) = v0, underdamped: exact u and u̇.
struct ForcedSdof {
  double m = 1, k = 4, xi = 0.05, F = 1, w = 3, u0 = 1, v0 = 0;
  double omega() const { return std::sqrt(k / m); }
  double c() const { return 2 * xi * omega() * m; }
  void exact(double t, double& u, double& v) const {
    const double om = omega(), od = om * std::sqrt(1 - xi * xi), kk = k - m * w * w, cw = c() * w;
    const double D = kk * kk + cw * cw, A = F * kk / D, B = -F * cw / D;  // u_p = A sin wt + B cos wt
    const double C1 = u0 - B, C2 = (v0 + xi * om * C1 - A * w) / od;
    const double e = std::exp(-xi * om * t), co = std::cos(od * t), si = std::sin(od * t);
    u = e * (C1 * co + C2 * si) + A * std::sin(w * t) + B * std::cos(w * t);
    v = e * (-xi * om * (C1 * co + C2 * si) + od * (-C1 * si + C2 * co)) + A * w * std::cos(w * t) -
        B * w * std::sin(w * t);
  }
  LinearModel model() const {
    MatX M(1, 1), C(1, 1), K(1, 1);
    M << m;
    C << c();
    K << k;
    const double FF = F, ww = w;
    return LinearModel(M, C, K, [FF, ww](double t, Vec& f) { f[0] = FF * std::sin(ww * t); });
  }
};

/// Global error |u − u_ex| + |v − v_ex|/ω at t_end after run() with step h.
double global_error(const std::string& name, const ParamSet& p, const ForcedSdof& sd, double h,
                    double t_end) {
  const LinearModel model = sd.model();
  auto integ = integrators().make(name, p);
  State s{0.0, Vec::Constant(1, sd.u0), Vec::Constant(1, sd.v0), Vec::Zero(1)};
  EXPECT_EQ(integ->init(model, s), Status::Ok);
  RunControl c;
  c.t_end = t_end;
  c.dt = h;
  const RunSummary sum = run(model, *integ, s, c);
  EXPECT_EQ(sum.status, Status::Ok) << sum.reason;
  EXPECT_EQ(s.t, t_end);
  EXPECT_EQ(sum.rejected, 0);
  double u, v;
  sd.exact(t_end, u, v);
  return std::abs(s.u[0] - u) + std::abs(s.v[0] - v) / sd.omega();
}

struct OrderCase {
  std::string name;
  ParamSet params;
  double order;
};

const std::vector<OrderCase> order_cases = {
    {"newmark", {{"gamma", "0.5"}, {"beta", "0.25"}}, 2},
    {"newmark", {{"gamma", "0.5"}, {"beta", str(1.0 / 6.0)}}, 2},
    {"newmark", {{"gamma", "0.55"}}, 1},
    {"newmark", {{"alpha", "0.6"}}, 1},
    {"newmark", {{"gamma", "0.7"}}, 1},
    {"hht", {{"rho_inf", "0.8"}}, 2},
    {"hht", {{"rho_inf", "0.5"}}, 2},
    {"generalized_alpha", {{"rho_inf", "0"}}, 2},
    {"generalized_alpha", {{"rho_inf", "0.5"}}, 2},
    {"generalized_alpha", {{"rho_inf", "0.8"}}, 2},
    {"central_difference", {}, 2},
};

std::string label(const OrderCase& c) {
  std::string s = c.name;
  for (const auto& [k, v] : c.params) s += " " + k + "=" + v;
  return s;
}

TEST(OrderOfAccuracy, FreeUndampedOscillator) {
  // u'' + u = 0, u(0) = 1, to t = 10 with h = 0.02, 0.01, 0.005 (docs/integrators.md §1.10).
  ForcedSdof sd;
  sd.m = 1, sd.k = 1, sd.xi = 0, sd.F = 0, sd.u0 = 1, sd.v0 = 0;
  for (const auto& c : order_cases) {
    const double e1 = global_error(c.name, c.params, sd, 0.02, 10.0);
    const double e2 = global_error(c.name, c.params, sd, 0.01, 10.0);
    const double e3 = global_error(c.name, c.params, sd, 0.005, 10.0);
    const double p1 = std::log2(e1 / e2), p2 = std::log2(e2 / e3);
    EXPECT_NEAR(p1, c.order, 0.1) << label(c) << ": errors " << e1 << " " << e2;
    EXPECT_NEAR(p2, c.order, 0.1) << label(c) << ": errors " << e2 << " " << e3;
  }
}

TEST(OrderOfAccuracy, ForcedDampedOscillator) {
  // Forced and damped: the load time t_{n+1−α_f} and the damping levels of each scheme matter.
  // Central difference lags the damping force at v_{n+½} (docs/formulation.md §8): its acceleration
  // is off by C (v_{n+1} − v_{n+½}) = ½ h C a per step, so with damping it is FIRST order.
  const ForcedSdof sd;
  for (const auto& c : order_cases) {
    const double order = c.name == "central_difference" ? 1.0 : c.order;
    const double e1 = global_error(c.name, c.params, sd, 0.02, 10.0);
    const double e2 = global_error(c.name, c.params, sd, 0.01, 10.0);
    const double e3 = global_error(c.name, c.params, sd, 0.005, 10.0);
    EXPECT_NEAR(std::log2(e1 / e2), order, 0.1) << label(c) << ": errors " << e1 << " " << e2;
    EXPECT_NEAR(std::log2(e2 / e3), order, 0.1) << label(c) << ": errors " << e2 << " " << e3;
  }
}

TEST(OrderOfAccuracy, ForcedUndampedOscillator) {
  // Without velocity-dependent forces every scheme keeps its order, central difference included
  // (the load is evaluated at t_{n+1} with u_{n+1}).
  ForcedSdof sd;
  sd.xi = 0;
  for (const auto& c : order_cases) {
    const double e1 = global_error(c.name, c.params, sd, 0.02, 10.0);
    const double e2 = global_error(c.name, c.params, sd, 0.01, 10.0);
    const double e3 = global_error(c.name, c.params, sd, 0.005, 10.0);
    EXPECT_NEAR(std::log2(e1 / e2), c.order, 0.1) << label(c) << ": errors " << e1 << " " << e2;
    EXPECT_NEAR(std::log2(e2 / e3), c.order, 0.1) << label(c) << ": errors " << e2 << " " << e3;
  }
}

// --- multi-DOF linear model -------------------------------------------------------------------

/// A fixed–free bar of n elements: consistent element mass m_e/6 [2 1; 1 2], spring k_e, with
/// uneven m_e and k_e; node 0 is attached to the ground by element 0.
struct Chain {
  int n = 8;
  MatX M, K;
  Chain() {
    M = MatX::Zero(n, n);
    K = MatX::Zero(n, n);
    for (int e = 0; e < n; ++e) {
      const double me = 1.0 + 0.4 * std::sin(1.3 * e), ke = 400.0 * (1.0 + 0.5 * std::cos(0.7 * e));
      const int a = e - 1, b = e;  // a = −1 is the ground
      M(b, b) += me / 3;
      K(b, b) += ke;
      if (a >= 0) {
        M(a, a) += me / 3;
        M(a, b) += me / 6;
        M(b, a) += me / 6;
        K(a, a) += ke;
        K(a, b) -= ke;
        K(b, a) -= ke;
      }
    }
  }
  MatX lumped() const { return MatX(M.rowwise().sum().asDiagonal()); }
  State initial() const {
    State s{0.0, Vec(n), Vec(n), Vec::Zero(n)};
    for (int i = 0; i < n; ++i) {
      s.u[i] = 0.01 * std::sin(2.1 * i + 0.3);
      s.v[i] = 0.5 * std::cos(1.7 * i + 0.1);
    }
    return s;
  }
  double energy(const MatX& mass, const State& s) const {
    return 0.5 * s.v.dot(mass * s.v) + 0.5 * s.u.dot(K * s.u);
  }
};

/// Newmark (consistent start) amplification of one undamped mode in (q, h q̇), closed form.
Eigen::Matrix2d newmark_mode_amplification(double O, double g, double b) {
  const double D = 1 + b * O * O, A11 = (1 - (0.5 - b) * O * O) / D, A12 = 1 / D;
  Eigen::Matrix2d A;
  A << A11, A12, -(1 - g) * O * O - g * O * O * A11, 1 - g * O * O / D;
  return A;
}

/// Energy after N steps predicted from the modes of (K, M) and the closed-form A of each mode.
double predicted_energy(const Chain& ch, const State& s0, double h, int N, double g, double b) {
  Eigen::GeneralizedSelfAdjointEigenSolver<MatX> es(ch.K, ch.M);
  const MatX& Phi = es.eigenvectors();  // M-orthonormal
  const Vec q = Phi.transpose() * ch.M * s0.u, qd = Phi.transpose() * ch.M * s0.v;
  double E = 0;
  for (int k = 0; k < ch.n; ++k) {
    const double w = std::sqrt(es.eigenvalues()[k]);
    Eigen::Vector2d x(q[k], h * qd[k]);
    const Eigen::Matrix2d A = newmark_mode_amplification(w * h, g, b);
    for (int i = 0; i < N; ++i) x = A * x;
    E += 0.5 * (x[1] / h) * (x[1] / h) + 0.5 * w * w * x[0] * x[0];
  }
  return E;
}

class EnergyObserver final : public RunObserver {
 public:
  void output(const State& s, const StepResult&, const StepStats&, const EnergyLedger& e) override {
    max_abs_balance = std::max(max_abs_balance, std::abs(e.balance()));
    last_balance = e.balance();
    last_total = e.kinetic() + e.strain();
    t_last = s.t;
  }
  double max_abs_balance = 0, last_balance = 0, last_total = 0, t_last = 0;
};

TEST(NewmarkEnergy, TrapezoidalConservesEnergyOfLinearUndampedMultiDof) {
  const Chain ch;
  const LinearModel model(ch.M, MatX(), ch.K);
  Eigen::GeneralizedSelfAdjointEigenSolver<MatX> es(ch.K, ch.M);
  const double w_max = std::sqrt(es.eigenvalues().maxCoeff());
  const double h = 3.0 / w_max;  // the highest mode unresolved (Ω = 3): conservation is exact anyway
  State s = ch.initial();
  const double E0 = ch.energy(ch.M, s);
  auto integ = integrators().make("newmark", {{"gamma", "0.5"}, {"beta", "0.25"}});
  ASSERT_EQ(integ->init(model, s), Status::Ok);
  EnergyObserver obs;
  RunControl c;
  c.dt = h;
  c.t_end = 2000 * h;
  const RunSummary sum = run(model, *integ, s, c, &obs);
  ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
  EXPECT_EQ(sum.steps, 2000);
  EXPECT_NEAR(ch.energy(ch.M, s) / E0, 1.0, 1e-12);
  EXPECT_LE(obs.max_abs_balance / E0, 1e-12);  // every step, through the §9 ledger
  EXPECT_LE(sum.max_energy_error, 1e-12);
}

TEST(NewmarkEnergy, GammaAboveHalfDissipatesThePredictedAmount) {
  const Chain ch;
  const LinearModel model(ch.M, MatX(), ch.K);
  Eigen::GeneralizedSelfAdjointEigenSolver<MatX> es(ch.K, ch.M);
  const double w_min = std::sqrt(es.eigenvalues().minCoeff());
  const double h = (2 * M_PI / w_min) / 40;  // 40 steps per period of the lowest mode
  for (double gamma : {0.55, 0.6, 0.7}) {
    const double beta = 0.25 * (0.5 + gamma) * (0.5 + gamma);
    State s = ch.initial();
    const State s0 = s;
    const double E0 = ch.energy(ch.M, s);
    auto integ = integrators().make("newmark", {{"alpha", str(gamma)}});
    ASSERT_EQ(integ->init(model, s), Status::Ok);
    EnergyObserver obs;
    RunControl c;
    c.dt = h;
    c.t_end = 400 * h;
    ASSERT_EQ(run(model, *integ, s, c, &obs).status, Status::Ok);
    const double E = ch.energy(ch.M, s), E_pred = predicted_energy(ch, s0, h, 400, gamma, beta);
    EXPECT_LT(E, 0.9 * E0) << "gamma " << gamma;  // real dissipation, not round-off
    EXPECT_NEAR(E / E_pred, 1.0, 1e-9) << "gamma " << gamma;
    // The ledger's balance is the energy the integrator removed: E − E0 (no loads, no damping).
    EXPECT_NEAR(obs.last_balance / E0, (E_pred - E0) / E0, 1e-9) << "gamma " << gamma;
  }
}

TEST(NewmarkEnergy, LedgerClosesForTrapezoidalOnForcedDampedMultiDof) {
  // For the trapezoidal rule on ANY linear model, u₊ − u = ½h(v + v₊) and
  // M(v₊ − v) = ½h(F + F₊ − K(u + u₊) − C(v + v₊)) give exactly
  //   ΔKE + ΔSE = ½(F + F₊)·Δu − ½(C v + C v₊)·Δu,
  // the §9 increments of W_ext and W_damp: the ledger's balance is zero to round-off, with a
  // time-varying load and Rayleigh damping (the trapezoid in time of the ledger is essential).
  const Chain ch;
  const int n = ch.n;
  const LinearModel model = LinearModel::rayleigh(ch.M, ch.K, 0.3, 2e-3, [n](double t, Vec& f) {
    for (int i = 0; i < n; ++i) f[i] = std::sin(3 * t + 0.4 * i) * (1 + 0.1 * i);
  });
  auto integ = integrators().make("newmark", {});
  State s = ch.initial();
  ASSERT_EQ(integ->init(model, s), Status::Ok);
  RunControl c;
  c.dt = 0.01;
  c.t_end = 10.0;
  c.output_every = 0.5;
  class Keep final : public RunObserver {
   public:
    void output(const State&, const StepResult&, const StepStats&, const EnergyLedger& e) override {
      worst = std::max(worst, std::abs(e.balance()) /
                                  std::max({e.kinetic(), e.strain(), std::abs(e.w_ext()), e.w_damp()}));
      w_ext = e.w_ext(), w_damp = e.w_damp(), w_drag = e.w_drag(), w_act = e.w_act();
    }
    double worst = 0, w_ext = 0, w_damp = 0, w_drag = 0, w_act = 0;
  } keep;
  const RunSummary sum = run(model, *integ, s, c, &keep);
  ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
  EXPECT_LE(keep.worst, 1e-12);
  EXPECT_LE(sum.max_energy_error, 1e-12);
  EXPECT_GT(keep.w_damp, 0.1);           // damping really dissipated energy
  EXPECT_GT(std::abs(keep.w_ext), 0.1);  // and the load really worked
  EXPECT_EQ(keep.w_drag, 0.0);
  EXPECT_EQ(keep.w_act, 0.0);
  // The same run with γ = 0.6 removes energy the physics does not: a negative balance.
  auto damped = integrators().make("newmark", {{"gamma", "0.6"}});
  State s2 = ch.initial();
  ASSERT_EQ(damped->init(model, s2), Status::Ok);
  EnergyObserver obs2;
  ASSERT_EQ(run(model, *damped, s2, c, &obs2).status, Status::Ok);
  EXPECT_LT(obs2.last_balance, -1e-3);
}

TEST(NewmarkEnergy, CrossCheckEnergyLeftAfterTenPeriods) {
  // docs/integrators.md §1.10: energy left after 10 periods at 20 steps per period, SDOF from
  // (u, v) = (1, 0): γ = 0.55 → 0.382, γ = 0.6 → 0.146, γ = 0.7 → 0.021 (to the table's digits).
  const double O = 2 * M_PI / 20;
  const double expected[] = {0.382, 0.146, 0.021};
  int i = 0;
  for (double gamma : {0.55, 0.6, 0.7}) {
    MatX M(1, 1), K(1, 1);
    M << 1.0;
    K << 1.0;
    const LinearModel model(M, MatX(), K);
    auto integ = integrators().make("newmark", {{"gamma", str(gamma)}});
    State s{0.0, Vec::Ones(1), Vec::Zero(1), Vec::Zero(1)};
    ASSERT_EQ(integ->init(model, s), Status::Ok);
    RunControl c;
    c.dt = O;
    c.t_end = 200 * O;
    ASSERT_EQ(run(model, *integ, s, c).status, Status::Ok);
    const double E_over_E0 = (0.5 * (s.v[0] * s.v[0] + s.u[0] * s.u[0])) / 0.5;
    EXPECT_NEAR(E_over_E0, expected[i++], 0.0015 + 0.01 * E_over_E0) << "gamma " << gamma;
  }
}

// --- central difference stability ------------------------------------------------------------

double true_omega_max(const Chain& ch) {
  Eigen::GeneralizedSelfAdjointEigenSolver<MatX> es(ch.K, ch.lumped());
  return std::sqrt(es.eigenvalues().maxCoeff());
}

/// Largest energy (with M_L) over steps [from, to) of a central-difference run at step h.
std::vector<double> cd_energies(const Chain& ch, const LinearModel& model, double h, int steps,
                                std::string* note) {
  CentralDifference::Params p;
  p.dt_policy = CentralDifference::DtPolicy::free;  // this test runs above the limit on purpose
  CentralDifference integ(p);
  State s = ch.initial();
  EXPECT_EQ(integ.init(model, s), Status::Ok);
  const MatX ML = ch.lumped();
  std::vector<double> E;
  for (int k = 0; k < steps; ++k) {
    const StepResult r = integ.step(s, h);
    if (k == 0 && note) *note = r.note;
    if (r.status != Status::Ok) break;
    E.push_back(ch.energy(ML, s));
    if (!(E.back() < 1e30)) break;
  }
  return E;
}

TEST(CentralDifferenceStability, StableJustBelowAndUnstableJustAboveTheLimit) {
  const Chain ch;  // consistent M: central difference must use the lumped one
  const LinearModel model(ch.M, MatX(), ch.K);
  const double w = true_omega_max(ch), E0 = ch.energy(ch.lumped(), ch.initial());
  std::string note_below, note_above;
  const auto below = cd_energies(ch, model, 0.99 * 2 / w, 4000, &note_below);
  ASSERT_EQ(below.size(), 4000u);
  const double early = *std::max_element(below.begin(), below.begin() + 2000);
  const double late = *std::max_element(below.begin() + 2000, below.end());
  EXPECT_LE(late, 1.05 * early);  // bounded: no growth between the two halves
  EXPECT_LE(early, 100 * E0);
  EXPECT_TRUE(note_below.empty()) << note_below;
  const auto above = cd_energies(ch, model, 1.01 * 2 / w, 4000, &note_above);
  // |λ| ≈ 1.15 per step at Ω = 2.02 for the top mode: the energy explodes within a few hundred steps.
  ASSERT_FALSE(above.empty());
  EXPECT_GT(above.back(), 1e12 * E0);
  EXPECT_LT(above.size(), 1000u);
  EXPECT_NE(note_above.find("exceeds the critical step"), std::string::npos) << note_above;
}

TEST(CentralDifferenceStability, EstimateOfOmegaMaxIsWithinAStatedFactor) {
  // Power iteration converges from below: 0.98 ω_max ≤ estimate ≤ ω_max; the Gershgorin bound is
  // above ω_max. Checked on the chain and on a stiffer, more uneven one.
  for (double spread : {0.0, 1.0}) {
    Chain ch;
    for (int i = 0; i < ch.n; ++i) ch.K(i, i) *= 1 + spread * 0.3 * i;
    const LinearModel model(ch.M, MatX(), ch.K);
    const double w = true_omega_max(ch);
    CentralDifference integ({});
    State s = ch.initial();
    ASSERT_EQ(integ.init(model, s), Status::Ok);
    EXPECT_GE(integ.omega_max(), 0.98 * w) << "spread " << spread;
    EXPECT_LE(integ.omega_max(), w * (1 + 1e-12)) << "spread " << spread;
    EXPECT_GE(integ.omega_max_bound(), w * (1 - 1e-12)) << "spread " << spread;
    EXPECT_NEAR(integ.dt_crit(), 2 / integ.omega_max(), 1e-15);  // undamped
    EXPECT_EQ(integ.describe().at("dt_crit"), str(integ.dt_crit()));
  }
}

TEST(CentralDifferenceStability, SafetyFactorRunsAtAFractionOfTheCriticalStep) {
  const Chain ch;
  const LinearModel model(ch.M, MatX(), ch.K);
  auto integ = integrators().make("central_difference", {{"safety", "0.9"}, {"dt_policy", "cap"}});
  State s = ch.initial();
  ASSERT_EQ(integ->init(model, s), Status::Ok);
  const double dt_crit = std::stod(integ->describe().at("dt_crit"));
  RunControl c;
  c.dt = 1.0;  // far above the limit: the integrator must take 0.9 dt_crit instead
  c.t_end = 2000 * dt_crit;
  const RunSummary sum = run(model, *integ, s, c);
  ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
  EXPECT_EQ(s.t, c.t_end);
  // Every step at most 0.9 dt_crit, in equal sub-steps of each proposed step: none is a short
  // remainder, and the count is within 1 % of 2000 / 0.9.
  EXPECT_GE(sum.min_dt, 0.8 * dt_crit);
  EXPECT_GE(static_cast<double>(sum.steps), 2000 / 0.9);  // on average at most 0.9 dt_crit
  EXPECT_LE(static_cast<double>(sum.steps), 1.01 * 2000 / 0.9);
  EXPECT_LE(ch.energy(ch.lumped(), s), 100 * ch.energy(ch.lumped(), ch.initial()));
}

// --- Rayleigh damping ---------------------------------------------------------------------------

/// ξ measured from the logarithmic decrement of the displacement peaks of w = u − u_eq:
/// δ = ln(w_1/w_{1+k})/k, ξ = δ/√(4π² + δ²). Peaks are refined by a parabola through 3 samples.
class PeakObserver final : public RunObserver {
 public:
  explicit PeakObserver(double u_eq) : u_eq_(u_eq) {}
  void output(const State& s, const StepResult&, const StepStats&, const EnergyLedger&) override {
    w_.push_back(s.u[0] - u_eq_);
  }
  double damping_ratio() const {
    std::vector<double> peaks;
    for (std::size_t i = 1; i + 1 < w_.size(); ++i)
      if (w_[i] > w_[i - 1] && w_[i] >= w_[i + 1] && w_[i] > 0) {
        const double a = w_[i - 1], b = w_[i], c = w_[i + 1], den = a - 2 * b + c;
        peaks.push_back(b - 0.125 * (a - c) * (a - c) / den);
      }
    if (peaks.size() < 3) return std::nan("");
    const double k = static_cast<double>(peaks.size() - 1);
    const double delta = std::log(peaks.front() / peaks.back()) / k;
    return delta / std::sqrt(4 * M_PI * M_PI + delta * delta);
  }

 private:
  double u_eq_;
  std::vector<double> w_;
};

double measured_xi(const Model& model, State s, double u_eq, double period) {
  auto integ = integrators().make("newmark", {{"gamma", "0.5"}, {"beta", "0.25"}});  // no numerical damping
  EXPECT_EQ(integ->init(model, s), Status::Ok);
  PeakObserver obs(u_eq);
  RunControl c;
  c.dt = period / 1000;
  c.t_end = 6.2 * period;
  c.output_every = 0;  // every step
  const RunSummary sum = run(model, *integ, s, c, &obs);
  EXPECT_EQ(sum.status, Status::Ok) << sum.reason;
  return obs.damping_ratio();
}

TEST(IntegratorRayleigh, LinearSdofDecayMatchesDampingRatio) {
  const double m = 2.0, omega = 2 * M_PI, k = m * omega * omega;
  struct Case {
    double eta, lambda;
  };
  for (const Case c : {Case{0.04 * omega, 0}, Case{0, 0.04 / omega}, Case{0.02 * omega, 0.02 / omega}}) {
    MatX M(1, 1), K(1, 1);
    M << m;
    K << k;
    const LinearModel model = LinearModel::rayleigh(M, K, c.eta, c.lambda);
    const double xi = c.eta / (2 * omega) + c.lambda * omega / 2;  // = 0.02 in every case
    State s{0.0, Vec::Ones(1), Vec::Zero(1), Vec::Zero(1)};
    EXPECT_NEAR(measured_xi(model, s, 0.0, 2 * M_PI / omega) / xi, 1.0, 0.01)
        << "eta " << c.eta << " lambda " << c.lambda;
  }
}

TEST(IntegratorRayleigh, CableMassDecayMatchesDampingRatio) {
  // A point mass m on a cable (EA, L0 = 1 m) along x, pulled by F: its axial vibration about the
  // static length l* (EA (l*² − L0²) l*/(2 L0³) = F) has k = EA (3 l*² − L0²)/(2 L0³), the
  // tangent the model's λ K(u) uses. Rayleigh damping through the StructuralModel's scene.
  const double EA = 1000.0, L0 = 1.0, F = 10.0, m = 1.0;
  double l = L0 + F / EA;
  for (int i = 0; i < 50; ++i) {
    const double g = EA * (l * l - L0 * L0) * l / (2 * L0 * L0 * L0) - F;
    const double dg = EA * (3 * l * l - L0 * L0) / (2 * L0 * L0 * L0);
    l -= g / dg;
  }
  const double k = EA * (3 * l * l - L0 * L0) / (2 * L0 * L0 * L0), omega = std::sqrt(k / m);
  struct Case {
    double eta, lambda;
  };
  for (const Case c : {Case{0.04 * omega, 0}, Case{0, 0.04 / omega}, Case{0.02 * omega, 0.02 / omega}}) {
    Scene sc;
    sc.nodes = {Vec3(0, 0, 0), Vec3(L0, 0, 0)};
    sc.fixed = {{true, true, true}, {false, true, true}};
    sc.cable_properties.push_back({"cable", EA, 0.0, 0.0, 0.0});
    sc.cables.push_back({{0, 1}, 0, L0, -1});
    sc.point_masses.push_back({1, m, 0.0});
    sc.nodal_loads.push_back({1, Vec3(F, 0, 0), -1});
    sc.damping.eta = TimeFunction(c.eta);
    sc.damping.lambda = c.lambda;
    const StructuralModel model(sc);
    ASSERT_EQ(model.n_dofs(), 1);
    const double u_eq = l - L0, amplitude = 1e-4;
    State s{0.0, Vec::Constant(1, u_eq + amplitude), Vec::Zero(1), Vec::Zero(1)};
    const double xi = c.eta / (2 * omega) + c.lambda * omega / 2;
    EXPECT_NEAR(measured_xi(model, s, u_eq, 2 * M_PI / omega) / xi, 1.0, 0.01)
        << "eta " << c.eta << " lambda " << c.lambda;
  }
}

}  // namespace
}  // namespace para
