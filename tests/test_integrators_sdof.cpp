// Spectral properties of the implemented integrators on a linear SDOF m ü + c u̇ + k u = 0
// (m = 1, k = ω², c = 2ξω, Ω = ωh): the amplification matrix A, x_{n+1} = A x_n with
// x = (u, h v, h² a), is MEASURED by stepping the real integrator objects (made through the
// registry, as the command line makes them) from the three unit states, and compared with the
// roots of the characteristic polynomials derived by hand (and checked with a computer algebra
// system), with asymptotic closed forms, and with a few values of the reference table of
// docs/integrators.md §1.10. The measurement and the closed forms, with their equations, are in
// integrators/spectral.hpp (para::spectral); this file holds the tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "central_difference.hpp"
#include "register.hpp"
#include "spectral.hpp"

namespace para {
namespace {

using namespace spectral;

/// Newmark, undamped: λ² − tr λ + det = 0 written out (an independent second form).
std::vector<cd> newmark_undamped_roots(double O, double g, double b) {
  const double D = 1 + b * O * O;
  const double tr = (2 - (g + 0.5 - 2 * b) * O * O) / D, det = (1 + (0.5 - g + b) * O * O) / D;
  const cd disc = std::sqrt(cd(tr * tr - 4 * det));
  return {0.5 * (tr + disc), 0.5 * (tr - disc), 0.0};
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

// --- closed-form choice and the spectrum of a registry integrator (parabench_spectral) ----------

TEST(SpectralClosedForm, ChosenFromDescribe) {
  // Newmark γ = 0.6 with the default β = ¼(½ + γ)²: α_m = α_f = 0.
  auto f = closed_form(make("newmark", {{"gamma", "0.6"}})->describe());
  ASSERT_TRUE(f);
  EXPECT_EQ(f->family, ClosedForm::Family::GeneralizedAlpha);
  EXPECT_EQ(f->alpha_m, 0.0);
  EXPECT_EQ(f->alpha_f, 0.0);
  EXPECT_NEAR(f->gamma, 0.6, 1e-15);
  EXPECT_NEAR(f->beta, 0.25 * 1.1 * 1.1, 1e-15);
  // Generalized-α (Chung–Hulbert) and HHT from ρ∞.
  const double rho = 0.8;
  f = closed_form(make("generalized_alpha", {{"rho_inf", str(rho)}})->describe());
  ASSERT_TRUE(f);
  const double am = (2 * rho - 1) / (rho + 1), af = rho / (rho + 1);
  EXPECT_NEAR(f->alpha_m, am, 1e-14);
  EXPECT_NEAR(f->alpha_f, af, 1e-14);
  EXPECT_NEAR(f->gamma, 0.5 - am + af, 1e-14);
  EXPECT_NEAR(f->beta, 0.25 * (1 - am + af) * (1 - am + af), 1e-14);
  f = closed_form(make("hht", {{"rho_inf", str(rho)}})->describe());
  ASSERT_TRUE(f);
  const double af_hht = (1 - rho) / (1 + rho);
  EXPECT_EQ(f->alpha_m, 0.0);
  EXPECT_NEAR(f->alpha_f, af_hht, 1e-14);
  EXPECT_NEAR(f->gamma, 0.5 + af_hht, 1e-14);
  EXPECT_NEAR(f->beta, 0.25 * (1 + af_hht) * (1 + af_hht), 1e-14);
  f = closed_form(make("central_difference", measurement_params("central_difference", {}))->describe());
  ASSERT_TRUE(f);
  EXPECT_EQ(f->family, ClosedForm::Family::CentralDifference);
  EXPECT_FALSE(closed_form(make("ida", {})->describe()));
  EXPECT_FALSE(closed_form(make("gsl", {})->describe()));
}

TEST(SpectralClosedForm, MeasurementStepsCentralDifferenceFreely) {
  // dt_policy = free is added only where the integrator declares it and the user did not set it.
  const auto& specs = integrators().specs("central_difference");
  const ParamSet p = measurement_params("central_difference", {});
  if (find_spec(specs, "dt_policy") >= 0) {
    EXPECT_EQ(p.at("dt_policy"), "free");
    EXPECT_EQ(measurement_params("central", {{"dt-policy", "cap"}}), (ParamSet{{"dt-policy", "cap"}}));
  } else {
    EXPECT_TRUE(p.empty());
  }
  EXPECT_EQ(measurement_params("newmark", {{"gamma", "0.6"}}), (ParamSet{{"gamma", "0.6"}}));
  EXPECT_THROW(measurement_params("no_such_integrator", {}), InputError);
  // Above the stability limit Ω = 2: ρ from the closed form, measured.
  const Spectrum s = measure_spectrum("central_difference", {}, 0.0, {3.0});
  ASSERT_EQ(s.rows.size(), 1u);
  ASSERT_TRUE(s.rows[0].closed_form);
  const double expected_rho = (7 + std::sqrt(45.0)) / 2;  // λ² + 7λ + 1 = 0
  EXPECT_NEAR(s.rows[0].measured.rho, expected_rho, 1e-12 * expected_rho);
  EXPECT_NEAR(s.rows[0].closed_form->rho, expected_rho, 1e-12 * expected_rho);
  EXPECT_TRUE(std::isnan(s.rows[0].measured.xi_bar));
}

TEST(SpectralClosedForm, NewmarkSpectrumAgainstTraceDeterminantForm) {
  const double gamma = 0.6, beta = 0.25 * (0.5 + gamma) * (0.5 + gamma);
  const std::vector<double> O = {0.01, 0.1, 1.0, 10.0};
  const Spectrum s = measure_spectrum("newmark", {{"alpha", "0.6"}}, 0.0, O);
  EXPECT_EQ(s.integrator, "newmark");
  EXPECT_EQ(s.description.at("gamma"), "0.6");
  ASSERT_EQ(s.rows.size(), O.size());
  for (std::size_t i = 0; i < O.size(); ++i) {
    const Props e = props(newmark_undamped_roots(O[i], gamma, beta), O[i]);
    const Point& r = s.rows[i];
    EXPECT_EQ(r.omega_h, O[i]);
    ASSERT_TRUE(r.closed_form) << "Omega " << O[i];
    // PE = Ω/θ − 1 loses digits to cancellation at small Ω: a relative 1e-9 plus 1e-10.
    for (const Props& p : {r.measured, *r.closed_form}) {
      EXPECT_NEAR(p.rho, e.rho, 1e-12) << "Omega " << O[i];
      EXPECT_NEAR(p.xi_bar, e.xi_bar, 1e-9 * e.xi_bar + 1e-10) << "Omega " << O[i];
      EXPECT_NEAR(p.pe, e.pe, 1e-9 * std::abs(e.pe) + 1e-10) << "Omega " << O[i];
    }
  }
  const double rho_inf = (3 - 2 * gamma) / (1 + 2 * gamma);
  EXPECT_EQ(s.rho_inf.omega_h, kOmegaInfinity);
  EXPECT_NEAR(s.rho_inf.measured.rho, rho_inf, 1e-9);
  ASSERT_TRUE(s.rho_inf.closed_form);
  EXPECT_NEAR(s.rho_inf.closed_form->rho, rho_inf, 1e-9);
  // Bad input is an InputError.
  EXPECT_THROW(measure_spectrum("newmark", {}, -0.1, {1.0}), InputError);
  EXPECT_THROW(measure_spectrum("newmark", {}, 0.0, {0.0}), InputError);
  EXPECT_THROW(measure_spectrum("newmark", {{"gama", "0.6"}}, 0.0, {1.0}), InputError);
}

}  // namespace
}  // namespace para
