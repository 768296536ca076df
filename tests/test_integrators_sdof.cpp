// Spectral properties of the implemented integrators on a linear SDOF m ü + c u̇ + k u = 0
// (m = 1, k = ω², c = 2ξω, Ω = ωh): the amplification matrix A, x_{n+1} = A x_n with
// x = (u, h v, h² a), is MEASURED by stepping the real integrator objects (made through the
// registry, as the command line makes them) from the three unit states, and compared with the
// roots of the characteristic polynomials derived below by hand (and checked with a computer
// algebra system), with asymptotic closed forms, and with a few values of the reference table
// of docs/integrators.md §1.10.
//
// Closed forms used here:
//  * Newmark-type schemes in the Chung–Hulbert form (Newmark: α_m = α_f = 0; HHT: α_m = 0):
//      u₁ = u₀ + y₀ + (½ − β) z₀ + β z₁,   y₁ = y₀ + (1 − γ) z₀ + γ z₁          (y = hv, z = h²a)
//      (1 − α_m) z₁ + α_m z₀ + Ω²[(1 − α_f) u₁ + α_f u₀] + 2ξΩ[(1 − α_f) y₁ + α_f y₀] = 0
//    give det(λI − A) ∝ c₃λ³ + c₂λ² + c₁λ + c₀ with the coefficients in `gen_alpha_poly`.
//    For Newmark (α = 0, ξ = 0) this reduces to λ(λ² − tr λ + det) with
//      tr = (2 − (γ + ½ − 2β)Ω²)/(1 + βΩ²),   det = (1 + (½ − γ + β)Ω²)/(1 + βΩ²).
//  * Central difference with the damping force lagged at v_{n+½}:
//      λ(λ² + (Ω² + 2ξΩ − 2)λ + (1 − 2ξΩ)) = 0,  stable iff Ω ≤ 2(√(1 + ξ²) − ξ).
//  * Derived properties of the principal root λ₁ = ρ e^{iθ}: ξ̄ = −ln ρ / θ, PE = Ω/θ − 1.
//  * Ω → ∞: Newmark with β = ¼(½ + γ)² has ρ∞ = (3 − 2γ)/(1 + 2γ); HHT and generalized-α
//    have ρ∞ equal to their parameter.
//  * Ω → 0: Newmark ξ̄ ≈ (γ − ½)Ω/2; for γ = ½, PE ≈ (β/2 − 1/24)Ω².
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "central_difference.hpp"
#include "para/linear_model.hpp"
#include "register.hpp"

namespace para {
namespace {

using cd = std::complex<double>;

LinearModel sdof(double omega, double xi) {
  MatX M(1, 1), C(1, 1), K(1, 1);
  M << 1.0;
  C << 2 * xi * omega;
  K << omega * omega;
  return LinearModel(M, C, K);
}

/// A measured column by column: step (u, v, a) = (e₀, e₁/h, e₂/h²) once with step size h.
Eigen::Matrix3d measured_amplification(Integrator& integ, const Model& model, double h) {
  State s;
  s.u = Vec::Ones(1);
  s.v = Vec::Zero(1);
  s.a = Vec::Zero(1);
  EXPECT_EQ(integ.init(model, s), Status::Ok);
  Eigen::Matrix3d A;
  for (int j = 0; j < 3; ++j) {
    s.t = 0;
    s.u[0] = j == 0 ? 1.0 : 0.0;
    s.v[0] = j == 1 ? 1.0 / h : 0.0;
    s.a[0] = j == 2 ? 1.0 / (h * h) : 0.0;
    const StepResult r = integ.step(s, h);
    EXPECT_EQ(r.status, Status::Ok) << r.note;
    A(0, j) = s.u[0];
    A(1, j) = h * s.v[0];
    A(2, j) = h * h * s.a[0];
  }
  return A;
}

std::vector<cd> eigenvalues(const Eigen::Matrix3d& A) {
  Eigen::EigenSolver<Eigen::Matrix3d> es(A, false);
  std::vector<cd> ev(3);
  for (int i = 0; i < 3; ++i) ev[i] = es.eigenvalues()[i];
  return ev;
}

/// c₃λ³ + c₂λ² + c₁λ + c₀, a characteristic polynomial det(λI − A) up to the factor c₃.
struct Poly {
  double c3 = 1, c2 = 0, c1 = 0, c0 = 0;
  /// The invariants of A: tr A, the sum of its principal 2×2 minors, det A.
  Eigen::Vector3d invariants() const { return {-c2 / c3, c1 / c3, -c0 / c3}; }
  /// Roots (companion matrix).
  std::vector<cd> roots() const {
    Eigen::Matrix3d comp;
    comp << -c2 / c3, -c1 / c3, -c0 / c3, 1, 0, 0, 0, 1, 0;
    return eigenvalues(comp);
  }
};

Eigen::Vector3d invariants(const Eigen::Matrix3d& A) {
  const double minors = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0) + A(0, 0) * A(2, 2) - A(0, 2) * A(2, 0) +
                        A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1);
  return {A.trace(), minors, A.determinant()};
}

/// The characteristic polynomial of the Chung–Hulbert family (see the file comment).
Poly gen_alpha_poly(double O, double xi, double am, double af, double g, double b) {
  const double O2 = O * O;
  const double c3 = 2 * (O2 * af * b - O2 * b + 2 * O * af * g * xi - 2 * O * g * xi + am - 1);
  const double c2 = -6 * O2 * af * b + 2 * O2 * af * g + O2 * af + 4 * O2 * b - 2 * O2 * g - O2 -
                    12 * O * af * g * xi + 4 * O * af * xi + 8 * O * g * xi - 4 * O * xi - 6 * am + 4;
  const double c1 = 6 * O2 * af * b - 4 * O2 * af * g - 2 * O2 * b + 2 * O2 * g - O2 + 12 * O * af * g * xi -
                    8 * O * af * xi - 4 * O * g * xi + 4 * O * xi + 6 * am - 2;
  const double c0 =
      -2 * O2 * af * b + 2 * O2 * af * g - O2 * af - 4 * O * af * g * xi + 4 * O * af * xi - 2 * am;
  return {c3, c2, c1, c0};
}

/// Its Ω → ∞ limit (the Ω² terms; α_m drops out): for generalized-α and HHT a triple root at −ρ∞.
Poly gen_alpha_poly_infinity(double af, double g, double b) {
  return {2 * (af * b - b), -6 * af * b + 2 * af * g + af + 4 * b - 2 * g - 1,
          6 * af * b - 4 * af * g - 2 * b + 2 * g - 1, -2 * af * b + 2 * af * g - af};
}

/// Newmark, undamped: λ² − tr λ + det = 0 written out (an independent second form).
std::vector<cd> newmark_undamped_roots(double O, double g, double b) {
  const double D = 1 + b * O * O;
  const double tr = (2 - (g + 0.5 - 2 * b) * O * O) / D, det = (1 + (0.5 - g + b) * O * O) / D;
  const cd disc = std::sqrt(cd(tr * tr - 4 * det));
  return {0.5 * (tr + disc), 0.5 * (tr - disc), 0.0};
}

Poly central_difference_poly(double O, double xi) {
  return {1.0, O * O + 2 * xi * O - 2, 1 - 2 * xi * O, 0.0};
}

struct Props {
  double rho = 0;     ///< spectral radius
  double xi_bar = 0;  ///< algorithmic damping ratio of the principal root (NaN if it is real)
  double pe = 0;      ///< relative period error
};

/// ρ = max|λ|; principal root = the root with Im λ > 0 of largest modulus.
Props props(const std::vector<cd>& ev, double O) {
  Props p;
  p.xi_bar = p.pe = std::nan("");
  const cd* best = nullptr;
  for (const cd& l : ev) {
    p.rho = std::max(p.rho, std::abs(l));
    if (l.imag() > 1e-14 && (!best || std::abs(l) > std::abs(*best))) best = &l;
  }
  if (best) {
    const double theta = std::arg(*best);
    p.xi_bar = -std::log(std::abs(*best)) / theta;
    p.pe = O / theta - 1;
  }
  return p;
}

/// Every closed-form root is matched by a measured eigenvalue (|Δλ| ≤ tol) and vice versa.
/// Roots that nearly coincide (Ω → ∞) are ill-conditioned: a perturbation δ of A moves a
/// k-fold root by ~δ^{1/k}; the invariants below are the well-conditioned comparison.
void expect_same_roots(std::vector<cd> measured, std::vector<cd> expected, double tol,
                       const std::string& what) {
  ASSERT_EQ(measured.size(), expected.size());
  for (const cd& e : expected) {
    auto it = std::min_element(measured.begin(), measured.end(),
                               [&](const cd& a, const cd& b) { return std::abs(a - e) < std::abs(b - e); });
    EXPECT_LE(std::abs(*it - e), tol) << what << ": expected root " << e << ", nearest measured " << *it;
    measured.erase(it);
  }
}

/// The measured A has the closed-form characteristic polynomial (invariants to 1e-12) and the
/// same roots (to root_tol).
void expect_matches(const Eigen::Matrix3d& A, const Poly& p, const std::string& what,
                    double root_tol = 1e-8) {
  const Eigen::Vector3d mi = invariants(A), ci = p.invariants();
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(mi[k], ci[k], 1e-12 * std::max(1.0, std::abs(ci[k]))) << what << ": invariant " << k;
  expect_same_roots(eigenvalues(A), p.roots(), root_tol, what);
}

std::string str(double x) {
  return format_param(x);
}

std::unique_ptr<Integrator> make(const std::string& name, ParamSet p) {
  return integrators().make(name, p);
}

Props measured_props(const std::string& name, const ParamSet& p, double O, double xi = 0) {
  const LinearModel m = sdof(1.0, xi);
  auto integ = make(name, p);
  return props(eigenvalues(measured_amplification(*integ, m, O)), O);
}

const std::vector<double> omegas = {0.01, 0.1, 0.5, 1.0, 2.0, 10.0, 1e3};

// --- Newmark ------------------------------------------------------------------------------

TEST(SdofNewmark, AmplificationMatchesClosedFormForSeveralGammaWithDefaultBeta) {
  for (double gamma : {0.5, 0.55, 0.6, 0.7, 0.9}) {
    const double beta = 0.25 * (0.5 + gamma) * (0.5 + gamma);  // the default the registry must apply
    for (double xi : {0.0, 0.05}) {
      for (double O : omegas) {
        const LinearModel m = sdof(1.0, xi);
        auto integ = make("newmark", {{"gamma", str(gamma)}});
        const Eigen::Matrix3d A = measured_amplification(*integ, m, O);
        const std::string what = "gamma " + str(gamma) + " xi " + str(xi) + " Omega " + str(O);
        expect_matches(A, gen_alpha_poly(O, xi, 0, 0, gamma, beta), what);
        if (xi == 0) expect_same_roots(eigenvalues(A), newmark_undamped_roots(O, gamma, beta), 1e-8, what);
      }
    }
  }
}

TEST(SdofNewmark, TrapezoidalAndLinearAccelerationMatchClosedForm) {
  // γ = ½, β = ¼ (trapezoidal, |λ| = 1 for every Ω) and β = 1/6 (conditionally stable).
  for (double O : omegas) {
    const LinearModel m = sdof(1.0, 0.0);
    auto trap = make("newmark", {{"gamma", "0.5"}, {"beta", "0.25"}});
    const auto ev = eigenvalues(measured_amplification(*trap, m, O));
    expect_same_roots(ev, newmark_undamped_roots(O, 0.5, 0.25), 1e-8, "trapezoidal Omega " + str(O));
    EXPECT_NEAR(props(ev, O).rho, 1.0, 1e-12) << "trapezoidal Omega " << O;
    EXPECT_NEAR(props(ev, O).xi_bar, 0.0, 1e-12);
    auto lin = make("newmark", {{"gamma", "0.5"}, {"beta", str(1.0 / 6.0)}});
    expect_matches(measured_amplification(*lin, m, O), gen_alpha_poly(O, 0, 0, 0, 0.5, 1.0 / 6.0),
                   "linear acceleration Omega " + str(O));
  }
  // Linear acceleration: Ω_crit = 1/√(γ/2 − β) = √12; measured ρ crosses 1 there.
  const double O_crit = 1.0 / std::sqrt(0.25 - 1.0 / 6.0);
  EXPECT_LE(measured_props("newmark", {{"gamma", "0.5"}, {"beta", str(1.0 / 6.0)}}, 0.999 * O_crit).rho,
            1 + 1e-9);
  EXPECT_GT(measured_props("newmark", {{"gamma", "0.5"}, {"beta", str(1.0 / 6.0)}}, 1.001 * O_crit).rho,
            1 + 1e-3);
}

TEST(SdofNewmark, AsymptoticClosedForms) {
  for (double gamma : {0.55, 0.6, 0.7}) {
    // Ω → ∞ with the default β: ρ∞ = (3 − 2γ)/(1 + 2γ) (ρ(Ω) − ρ∞ = O(1/Ω²)).
    const Props hi = measured_props("newmark", {{"alpha", str(gamma)}}, 1e6);
    EXPECT_NEAR(hi.rho, (3 - 2 * gamma) / (1 + 2 * gamma), 1e-9) << "gamma " << gamma;
    // Ω → 0: ξ̄ ≈ (γ − ½)Ω/2 (relative correction O(Ω)).
    const double O = 1e-3;
    const Props lo = measured_props("newmark", {{"gamma", str(gamma)}}, O);
    EXPECT_NEAR(lo.xi_bar / ((gamma - 0.5) * O / 2), 1.0, 2e-3) << "gamma " << gamma;
  }
  // γ = ½: no algorithmic damping, PE ≈ (β/2 − 1/24)Ω².
  for (double beta : {0.25, 1.0 / 6.0, 0.3}) {
    const double O = 1e-2;
    const Props p = measured_props("newmark", {{"gamma", "0.5"}, {"beta", str(beta)}}, O);
    EXPECT_NEAR(p.xi_bar, 0.0, 1e-9);
    EXPECT_NEAR(p.pe / ((beta / 2 - 1.0 / 24) * O * O), 1.0, 1e-3) << "beta " << beta;
  }
  // β = ¼ with γ = 0.6 (2β < γ) is unstable at high frequency: ρ(Ω = 1e4) ≈ 2.12 (§1.10 note).
  EXPECT_NEAR(measured_props("newmark", {{"gamma", "0.6"}, {"beta", "0.25"}}, 1e4).rho, 2.12, 0.01);
}

TEST(SdofNewmark, CrossCheckReferenceTable) {
  // docs/integrators.md §1.10 (values given to 3-4 digits there).
  Props p = measured_props("newmark", {{"gamma", "0.5"}, {"beta", "0.25"}}, 0.1);
  EXPECT_NEAR(p.pe, 8.33e-4, 0.01e-4);
  p = measured_props("newmark", {{"gamma", "0.5"}, {"beta", "0.25"}}, 1.0);
  EXPECT_NEAR(p.pe, 7.84e-2, 0.01e-2);
  p = measured_props("newmark", {{"gamma", "0.6"}}, 1.0);
  EXPECT_NEAR(p.rho, 0.9609, 1e-4);
  EXPECT_NEAR(p.xi_bar, 4.31e-2, 0.01e-2);
  EXPECT_NEAR(p.pe, 8.03e-2, 0.01e-2);
  p = measured_props("newmark", {{"gamma", "0.6"}}, 0.1);
  EXPECT_NEAR(p.xi_bar, 4.99e-3, 0.01e-3);
  EXPECT_NEAR(p.pe, 8.58e-4, 0.01e-4);
  p = measured_props("newmark", {{"gamma", "0.7"}}, 1.0);
  EXPECT_NEAR(p.rho, 0.9236, 1e-4);
  EXPECT_NEAR(measured_props("newmark", {{"gamma", "0.7"}}, 1e4).rho, 0.6667, 1e-4);
  EXPECT_NEAR(measured_props("newmark", {{"gamma", "0.55"}}, 1.0).rho, 0.9802, 1e-4);
}

/// Ω → ∞ for HHT and generalized-α: the limit polynomial (closed form) has −ρ∞ as a double root
/// and no root of larger modulus; for generalized-α (and HHT at ρ∞ = ½) −ρ∞ is a triple root, so
/// ρ(Ω) − ρ∞ ∝ Ω^{−2/3} there. The measured A at Ω = 1e7 has the closed-form invariants, and its
/// spectral radius is within 3 Ω^{−2/3} of ρ∞.
void expect_infinity_limit(const std::string& name, double rho, double am, double af, double g, double b) {
  std::vector<cd> lim = gen_alpha_poly_infinity(af, g, b).roots();
  std::sort(lim.begin(), lim.end(),
            [&](const cd& x, const cd& y) { return std::abs(x + rho) < std::abs(y + rho); });
  EXPECT_NEAR(std::abs(lim[1] + rho), 0.0, 2e-5)
      << name << " rho_inf " << rho << ": limit roots " << lim[0] << ", " << lim[1] << ", " << lim[2];
  EXPECT_LE(std::abs(lim[2]), rho + 2e-5) << name << " rho_inf " << rho;
  if (name == "generalized_alpha") {
    EXPECT_NEAR(std::abs(lim[2] + rho), 0.0, 2e-5) << "triple root";
  }
  const double O = 1e7;
  const Eigen::Matrix3d A = measured_amplification(*make(name, {{"rho_inf", str(rho)}}), sdof(1, 0), O);
  const Eigen::Vector3d mi = invariants(A), ci = gen_alpha_poly(O, 0, am, af, g, b).invariants();
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(mi[k], ci[k], 1e-12) << name << " rho_inf " << rho << " invariant " << k;
  EXPECT_NEAR(props(eigenvalues(A), O).rho, rho, 3 * std::pow(O, -2.0 / 3.0)) << name << " rho_inf " << rho;
}

// --- HHT ----------------------------------------------------------------------------------

TEST(SdofHht, AmplificationMatchesClosedForm) {
  for (double rho : {0.5, 2.0 / 3.0, 0.9 / 1.1, 0.9, 1.0}) {
    const double af = (1 - rho) / (1 + rho), g = 0.5 + af, b = 0.25 * (1 + af) * (1 + af);
    for (double xi : {0.0, 0.05}) {
      for (double O : omegas) {
        const LinearModel m = sdof(1.0, xi);
        auto integ = make("hht", {{"rho_inf", str(rho)}});
        expect_matches(measured_amplification(*integ, m, O), gen_alpha_poly(O, xi, 0.0, af, g, b),
                       "hht rho_inf " + str(rho) + " xi " + str(xi) + " Omega " + str(O));
      }
    }
    expect_infinity_limit("hht", rho, 0.0, af, g, b);
  }
}

TEST(SdofHht, CrossCheckReferenceTable) {
  // α_HHT = −0.1 ⇔ ρ∞ = 0.9/1.1; α_HHT = −0.3 ⇔ ρ∞ = 0.7/1.3 (§1.10).
  Props p = measured_props("hht", {{"rho_inf", str(0.9 / 1.1)}}, 1.0);
  EXPECT_NEAR(p.rho, 0.9939, 1e-4);
  EXPECT_NEAR(p.xi_bar, 6.75e-3, 0.01e-3);
  EXPECT_NEAR(p.pe, 9.45e-2, 0.01e-2);
  p = measured_props("hht", {{"rho_inf", str(0.9 / 1.1)}}, 0.1);
  EXPECT_NEAR(p.xi_bar, 1.01e-5, 0.01e-5);
  EXPECT_NEAR(p.pe, 1.04e-3, 0.01e-3);
  p = measured_props("hht", {{"rho_inf", str(0.7 / 1.3)}}, 1.0);
  EXPECT_NEAR(p.rho, 0.9894, 1e-4);
  EXPECT_NEAR(p.xi_bar, 1.18e-2, 0.01e-2);
  EXPECT_NEAR(p.pe, 1.10e-1, 0.01e-1);
  EXPECT_NEAR(measured_props("hht", {{"rho_inf", str(0.7 / 1.3)}}, 1e4).rho, 0.5385, 1e-4);
}

// --- generalized-α ------------------------------------------------------------------------

TEST(SdofGeneralizedAlpha, AmplificationMatchesClosedForm) {
  for (double rho : {0.0, 0.5, 2.0 / 3.0, 0.8, 0.9, 1.0}) {
    const double am = (2 * rho - 1) / (rho + 1), af = rho / (rho + 1);
    const double g = 0.5 - am + af, b = 0.25 * (1 - am + af) * (1 - am + af);
    for (double xi : {0.0, 0.05}) {
      for (double O : omegas) {
        const LinearModel m = sdof(1.0, xi);
        auto integ = make("generalized_alpha", {{"rho_inf", str(rho)}});
        expect_matches(measured_amplification(*integ, m, O), gen_alpha_poly(O, xi, am, af, g, b),
                       "gen-alpha rho_inf " + str(rho) + " xi " + str(xi) + " Omega " + str(O));
      }
    }
    expect_infinity_limit("generalized_alpha", rho, am, af, g, b);
  }
}

TEST(SdofGeneralizedAlpha, RhoInfOneIsTheTrapezoidalRule) {
  for (double O : omegas) {
    // Same characteristic polynomial as Newmark γ = ½, β = ¼ (whose A has the extra root 0).
    const Eigen::Matrix3d A =
        measured_amplification(*make("generalized_alpha", {{"rho_inf", "1"}}), sdof(1, 0), O);
    expect_matches(A, gen_alpha_poly(O, 0, 0.5, 0.5, 0.5, 0.25), "rho_inf 1 Omega " + str(O));
    const Poly trap = gen_alpha_poly(O, 0, 0, 0, 0.5, 0.25);
    const Props p = props(eigenvalues(A), O), t = props(trap.roots(), O);
    EXPECT_NEAR(p.rho, 1.0, 1e-8) << "Omega " << O;
    EXPECT_NEAR(p.pe, t.pe, 1e-8 * std::max(1.0, std::abs(t.pe))) << "Omega " << O;
  }
}

TEST(SdofGeneralizedAlpha, CrossCheckReferenceTable) {
  Props p = measured_props("generalized_alpha", {{"rho_inf", "0.8"}}, 1.0);
  EXPECT_NEAR(p.rho, 0.9995, 1e-4);
  EXPECT_NEAR(p.xi_bar, 5.7e-4, 0.1e-4);
  EXPECT_NEAR(p.pe, 8.26e-2, 0.01e-2);
  p = measured_props("generalized_alpha", {{"rho_inf", "0.5"}}, 1.0);
  EXPECT_NEAR(p.rho, 0.9893, 1e-4);
  EXPECT_NEAR(p.xi_bar, 1.19e-2, 0.01e-2);
  EXPECT_NEAR(p.pe, 1.11e-1, 0.01e-1);
  p = measured_props("generalized_alpha", {{"rho_inf", "0"}}, 1.0);
  EXPECT_NEAR(p.rho, 0.9066, 1e-4);
  EXPECT_NEAR(p.xi_bar, 1.22e-1, 0.01e-1);
  EXPECT_NEAR(p.pe, 2.47e-1, 0.01e-1);
  // ρ(Ω = 1e4) is not yet ρ∞: the triple root at infinity is approached as Ω^{−2/3}.
  EXPECT_NEAR(measured_props("generalized_alpha", {{"rho_inf", "0.8"}}, 1e4).rho, 0.8017, 1e-4);
  EXPECT_NEAR(measured_props("generalized_alpha", {{"rho_inf", "0.5"}}, 1e4).rho, 0.5017, 1e-4);
  EXPECT_NEAR(measured_props("generalized_alpha", {{"rho_inf", "0"}}, 1e4).rho, 0.0022, 1e-4);
  p = measured_props("generalized_alpha", {{"rho_inf", str(2.0 / 3.0)}}, 0.1);
  EXPECT_NEAR(p.xi_bar, 4.0e-6, 0.1e-6);
  EXPECT_NEAR(p.pe, 9.83e-4, 0.01e-4);
}

// --- central difference -------------------------------------------------------------------

TEST(SdofCentralDifference, AmplificationMatchesClosedForm) {
  for (double xi : {0.0, 0.05, 0.2}) {
    const double O_crit = 2 * (std::sqrt(1 + xi * xi) - xi);
    for (double O : {0.01, 0.1, 0.5, 1.0, 1.5, 0.99 * O_crit, 1.01 * O_crit, 3.0}) {
      const LinearModel m = sdof(1.0, xi);
      auto integ = make("central_difference", {{"dt_policy", "free"}});
      expect_matches(measured_amplification(*integ, m, O), central_difference_poly(O, xi),
                     "xi " + str(xi) + " Omega " + str(O));
    }
  }
  // Undamped: |λ| = 1 below Ω = 2; table values of PE.
  EXPECT_NEAR(measured_props("central_difference", {{"dt_policy", "free"}}, 1.9).rho, 1.0, 1e-12);
  EXPECT_NEAR(measured_props("central_difference", {{"dt_policy", "free"}}, 0.1).pe, -4.17e-4, 0.01e-4);
  EXPECT_NEAR(measured_props("central_difference", {{"dt_policy", "free"}}, 1.0).pe, -4.51e-2, 0.01e-2);
}

TEST(SdofCentralDifference, StabilityLimitWithLaggedDamping) {
  // Bisection on the MEASURED spectral radius, against Ω_crit = 2(√(1 + ξ²) − ξ).
  for (double xi : {0.0, 0.05, 0.2, 0.5}) {
    double lo = 0.5, hi = 3.0;
    for (int k = 0; k < 50; ++k) {
      const double mid = 0.5 * (lo + hi);
      (measured_props("central_difference", {{"dt_policy", "free"}}, mid, xi).rho <= 1 + 1e-9 ? lo : hi) =
          mid;
    }
    const double expected = 2 * (std::sqrt(1 + xi * xi) - xi);
    EXPECT_NEAR(lo, expected, 1e-6) << "xi " << xi;
    // The reported critical step (exact for one DOF) is the same limit: Δt_crit = Ω_crit/ω.
    const double omega = 3.0;
    const LinearModel m = sdof(omega, xi);
    CentralDifference integ({});
    State s{0.0, Vec::Ones(1), Vec::Zero(1), Vec::Zero(1)};
    ASSERT_EQ(integ.init(m, s), Status::Ok);
    EXPECT_NEAR(integ.dt_crit() * omega, expected, 1e-12) << "xi " << xi;
    EXPECT_NEAR(std::stod(integ.describe().at("dt_crit")) * omega, expected, 1e-12);
  }
}

}  // namespace
}  // namespace para
