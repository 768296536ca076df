// Nonlinear pendulum through the whole stack: a StructuralModel built from a para::Scene (one
// fixed node, one stiff tension-only cable, one point mass, gravity), released from horizontal at
// rest, integrated by run() with the registered integrators.
//
// Exact period of the rigid pendulum of length L released from θ₀ = 90°:
//   T = 4 √(L/g) K(k),  k = sin(θ₀/2) = sin 45°,  K the complete elliptic integral of the first
//   kind (GSL gsl_sf_ellint_Kcomp, which takes the modulus k).
// The discrete model's cable is elastic: it stretches by N L/EA under the tension
// N = m g (3 cos θ − 2 cos θ₀) = 3 m g cos θ ≤ 3 m g, which lengthens the pendulum and its
// period by a relative amount below 3 m g/EA. With EA = 1e6 N and m g = 9.81 N that is < 3e-5:
// well below the tolerance checked against T (1e-3, and 1e-4 at the smallest step of the
// second-order schemes), and independent of Δt. The observed order is measured from differences
// of periods at successive step halvings, (T(h) − T(h/2)) / (T(h/2) − T(h/4)) = 2^p, in which
// this fixed offset cancels; the Richardson extrapolations of the second-order schemes agree on
// the discrete model's own period, which lies between T and T(1 + 3 m g/EA) (measured: +1.7e-5). The axial
// mode (ω_a = √(EA/(mL)) = 1000 rad/s) is left unresolved by the implicit steps; the tension rises slowly
// from zero, so it is barely excited.
//
// The period is measured between the first two downward crossings of x = 0 (t = T/4 and 5T/4),
// located by cubic Hermite interpolation of (x, ẋ) over the step that contains them (error
// O(h⁴), far below the schemes' O(h²)).
#include <gtest/gtest.h>

#include <gsl/gsl_sf_ellint.h>

#include <cmath>
#include <string>
#include <vector>

#include "para/fe/structural_model.hpp"
#include "para/run.hpp"
#include "register.hpp"
#include "scenes.hpp"

namespace para {
namespace {

constexpr double L = 1.0, m = 1.0, g = 9.81, EA = 1e6;

double rigid_period() {
  return 4 * std::sqrt(L / g) * gsl_sf_ellint_Kcomp(std::sin(M_PI / 4), GSL_PREC_DOUBLE);
}

Scene pendulum_scene() {
  return test::pendulum_scene(Vec3(L, 0, 0), EA, m, L, g);
}

/// Records x and ẋ of the mass after every step and finds the downward crossings of x = 0.
class CrossingObserver final : public RunObserver {
 public:
  explicit CrossingObserver(int dof_x) : dof_(dof_x) {}
  void output(const State& s, const StepResult&, const StepStats&, const EnergyLedger& e) override {
    const double x = L + s.u[dof_], v = s.v[dof_];
    if (have_ && x_ > 0 && x <= 0) crossings.push_back(crossing(t_, x_, v_, s.t, x, v));
    t_ = s.t, x_ = x, v_ = v, have_ = true;
    balance = e.balance();
    energy_scale = std::max({energy_scale, e.kinetic(), std::abs(e.w_ext())});
  }
  std::vector<double> crossings;
  double balance = 0, energy_scale = 0;

 private:
  static double crossing(double t0, double x0, double v0, double t1, double x1, double v1) {
    const double h = t1 - t0;
    auto p = [&](double s) {
      const double s2 = s * s, s3 = s2 * s;
      return (2 * s3 - 3 * s2 + 1) * x0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * x1 +
             (s3 - s2) * h * v1;
    };
    double lo = 0, hi = 1;  // p(lo) > 0 ≥ p(hi)
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      (p(mid) > 0 ? lo : hi) = mid;
    }
    return t0 + 0.5 * (lo + hi) * h;
  }
  int dof_;
  bool have_ = false;
  double t_ = 0, x_ = 0, v_ = 0;
};

struct PendulumRun {
  double period = 0;
  double balance = 0;       ///< §9 ledger balance at the end (J): energy the integrator added
  double energy_scale = 0;  ///< max(KE, |W_ext|) over the run (J)
};

PendulumRun run_pendulum(const std::string& name, const ParamSet& p, double h) {
  const StructuralModel model(pendulum_scene());
  auto integ = integrators().make(name, p);
  const int n = model.n_dofs();
  State s{0.0, Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  EXPECT_EQ(integ->init(model, s), Status::Ok);
  CrossingObserver obs(model.dofs().dof(1, 0));
  RunControl c;
  c.dt = h;
  c.t_end = 1.35 * rigid_period();
  c.output_every = 0;
  const RunSummary sum = run(model, *integ, s, c, &obs);
  EXPECT_EQ(sum.status, Status::Ok) << name << ": " << sum.reason;
  EXPECT_EQ(sum.rejected, 0) << name;
  PendulumRun r;
  EXPECT_EQ(obs.crossings.size(), 2u) << name << " h " << h;
  if (obs.crossings.size() >= 2) r.period = obs.crossings[1] - obs.crossings[0];
  r.balance = obs.balance;
  r.energy_scale = obs.energy_scale;
  return r;
}

struct Case {
  std::string name;
  ParamSet params;
  std::vector<double> steps;  ///< h, h/2, h/4
  double order;               ///< of the period error
  double tol_small;           ///< |T(h/4) − T|/T bound
};

const std::vector<Case> cases = {
    // Implicit steps from h = 0.01 s down: at h ≥ 0.02 s (Ω_a = ω_a h ≥ 20) the trapezoidal rule
    // pumps energy into the unresolved axial mode (+5 J at 0.02 s), a known nonlinear
    // instability of the trapezoidal rule with stiff springs, and its period is then off by 0.3 %.
    {"newmark", {{"gamma", "0.5"}, {"beta", "0.25"}}, {0.01, 0.005, 0.0025}, 2.0, 1e-4},
    {"hht", {{"rho_inf", "0.9"}}, {0.01, 0.005, 0.0025}, 2.0, 1e-4},
    {"generalized_alpha", {{"rho_inf", "0.8"}}, {0.01, 0.005, 0.0025}, 2.0, 1e-4},
    // γ > ½ damps the swing at first order, and the period of a pendulum depends on its
    // amplitude: the period error is first order too (and negative: a smaller swing is faster).
    {"newmark", {{"alpha", "0.6"}}, {0.0025, 0.00125, 0.000625}, 1.0, 1e-3},
    // Explicit: below Δt_crit = 2/ω_a = 2e-3 s of the taut cable.
    {"central_difference", {}, {1.6e-3, 0.8e-3, 0.4e-3}, 2.0, 1e-4},
};

TEST(Pendulum, PeriodMatchesTheEllipticIntegralAndConvergesAtTheSchemesOrder) {
  const double T = rigid_period();
  // K(1/√2) = Γ(¼)²/(4√π) (Legendre): an independent value of the GSL call.
  ASSERT_NEAR(gsl_sf_ellint_Kcomp(std::sin(M_PI / 4), GSL_PREC_DOUBLE),
              std::tgamma(0.25) * std::tgamma(0.25) / (4 * std::sqrt(M_PI)), 1e-14);
  ASSERT_NEAR(T, 2.36784, 1e-5);  // 4 √(1/9.81) · 1.8540747
  std::vector<double> extrapolated;
  for (const auto& c : cases) {
    std::vector<double> Th;
    for (double h : c.steps) Th.push_back(run_pendulum(c.name, c.params, h).period);
    std::string what = c.name;
    for (const auto& [k, v] : c.params) what += " " + k + "=" + v;
    const double err_small = std::abs(Th[2] - T) / T;
    EXPECT_LE(err_small, 1e-3) << what << ": T(h) = " << Th[2] << " vs " << T;
    EXPECT_LE(err_small, c.tol_small) << what << ": T(h) = " << Th[2] << " vs " << T;
    const double d1 = Th[0] - Th[1], d2 = Th[1] - Th[2];
    EXPECT_NEAR(std::log2(d1 / d2), c.order, 0.15)
        << what << ": periods " << Th[0] << " " << Th[1] << " " << Th[2];
    if (c.order == 2.0) extrapolated.push_back((4 * Th[2] - Th[1]) / 3);  // Richardson: the h → 0 period
  }
  // The second-order schemes extrapolate to one period of the discrete (elastic) model, a little
  // longer than the rigid one, by less than the 3 m g/EA bound of the stretch (file comment).
  for (double Tx : extrapolated) {
    EXPECT_NEAR(Tx, extrapolated.front(), 1e-6 * T);
    EXPECT_GT((Tx - T) / T, 0.0);
    EXPECT_LT((Tx - T) / T, 3 * m * g / EA);
  }
}

TEST(Pendulum, NewmarkGammaAboveHalfLosesEnergyAtFirstOrder) {
  // γ = 0.6 keeps a second-order period but damps the resolved motion at first order: the
  // energy it removes (the §9 ledger balance, gravity work included) halves with h.
  std::vector<double> loss;
  for (double h : {0.005, 0.0025, 0.00125}) {
    const PendulumRun r = run_pendulum("newmark", {{"alpha", "0.6"}}, h);
    EXPECT_LT(r.balance, 0) << "h " << h;  // dissipation, not gain
    loss.push_back(-r.balance / r.energy_scale);
  }
  EXPECT_NEAR(std::log2(loss[0] / loss[1]), 1.0, 0.15) << loss[0] << " " << loss[1];
  EXPECT_NEAR(std::log2(loss[1] / loss[2]), 1.0, 0.15) << loss[1] << " " << loss[2];
  // The trapezoidal rule on the same run: its balance is far smaller (no numerical damping).
  const PendulumRun t = run_pendulum("newmark", {{"gamma", "0.5"}, {"beta", "0.25"}}, 0.0025);
  EXPECT_LT(std::abs(t.balance) / t.energy_scale, 0.1 * loss[2]);
}

}  // namespace
}  // namespace para
