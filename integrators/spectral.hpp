#pragma once
// Spectral properties of the integrators on a linear SDOF m ü + c u̇ + k u = 0
// (m = 1, k = ω², c = 2ξω, Ω = ωh): the amplification matrix A, x_{n+1} = A x_n with
// x = (u, h v, h² a), is MEASURED by stepping a real integrator object from the three unit
// states, and compared with the roots of the characteristic polynomials derived below by hand
// (and checked with a computer algebra system). docs/integrators.md §1.10 has reference values.
//
// Closed forms:
//  * Newmark-type schemes in the Chung–Hulbert form (Newmark: α_m = α_f = 0; HHT: α_m = 0):
//      u₁ = u₀ + y₀ + (½ − β) z₀ + β z₁,   y₁ = y₀ + (1 − γ) z₀ + γ z₁          (y = hv, z = h²a)
//      (1 − α_m) z₁ + α_m z₀ + Ω²[(1 − α_f) u₁ + α_f u₀] + 2ξΩ[(1 − α_f) y₁ + α_f y₀] = 0
//    give det(λI − A) ∝ c₃λ³ + c₂λ² + c₁λ + c₀ with the coefficients in `gen_alpha_poly`.
//    For Newmark (α = 0, ξ = 0) this reduces to λ(λ² − tr λ + det) with
//      tr = (2 − (γ + ½ − 2β)Ω²)/(1 + βΩ²),   det = (1 + (½ − γ + β)Ω²)/(1 + βΩ²).
//  * Central difference with the damping force lagged at v_{n+½}:
//      λ(λ² + (Ω² + 2ξΩ − 2)λ + (1 − 2ξΩ)) = 0,  stable iff Ω ≤ 2(√(1 + ξ²) − ξ).
//  * Derived properties of the principal root λ₁ = ρ₁ e^{iθ}: ξ̄ = −ln ρ₁ / θ, PE = Ω/θ − 1.
//  * Ω → ∞: Newmark with β = ¼(½ + γ)² has ρ∞ = (3 − 2γ)/(1 + 2γ); HHT and generalized-α
//    have ρ∞ equal to their parameter (generalized-α approaches it as Ω^{−2/3}).
//  * Ω → 0: Newmark ξ̄ ≈ (γ − ½)Ω/2; for γ = ½, PE ≈ (β/2 − 1/24)Ω².
#include <complex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "para/integrator.hpp"
#include "para/linear_model.hpp"

namespace para::spectral {

using cd = std::complex<double>;

/// A step or an init() of the measured integrator did not return Ok (the note says why).
class MeasurementError : public std::runtime_error {
 public:
  explicit MeasurementError(const std::string& what) : std::runtime_error(what) {}
};

/// The SDOF m = 1, c = 2ξω, k = ω².
LinearModel sdof(double omega, double xi);

/// A measured column by column: after init() from (u, v, a) = (1, 0, 0), step
/// (u, v, a) = (e₀, e₁/h, e₂/h²) once with step size h and record (u, hv, h²a).
/// Throws MeasurementError if init() or a step is not Ok.
Eigen::Matrix3d measured_amplification(Integrator& integ, const Model& model, double h);

/// The three eigenvalues of A.
std::vector<cd> eigenvalues(const Eigen::Matrix3d& A);

/// The invariants of A: tr A, the sum of its principal 2×2 minors, det A.
Eigen::Vector3d invariants(const Eigen::Matrix3d& A);

/// c₃λ³ + c₂λ² + c₁λ + c₀, a characteristic polynomial det(λI − A) up to the factor c₃.
struct Poly {
  double c3 = 1, c2 = 0, c1 = 0, c0 = 0;
  /// The invariants of A: (−c₂, c₁, −c₀)/c₃.
  Eigen::Vector3d invariants() const { return {-c2 / c3, c1 / c3, -c0 / c3}; }
  /// Roots (eigenvalues of the companion matrix).
  std::vector<cd> roots() const;
};

/// The characteristic polynomial of the Chung–Hulbert family (see the file comment) at Ω, ξ.
Poly gen_alpha_poly(double O, double xi, double am, double af, double g, double b);

/// Its Ω → ∞ limit (the Ω² terms; α_m drops out): for generalized-α and HHT a triple root at −ρ∞.
Poly gen_alpha_poly_infinity(double af, double g, double b);

/// Central difference with lagged damping: λ³ + (Ω² + 2ξΩ − 2)λ² + (1 − 2ξΩ)λ.
Poly central_difference_poly(double O, double xi);

struct Props {
  double rho = 0;     ///< spectral radius ρ = max |λ|
  double xi_bar = 0;  ///< algorithmic damping ratio −ln ρ₁/θ of the principal root (NaN if none)
  double pe = 0;      ///< relative period error Ω/θ − 1 (NaN if no principal root)
};

/// Props of the roots `ev` at Ω; the principal root is the root with Im λ > 0 of largest modulus.
Props props(const std::vector<cd>& ev, double O);

/// The closed form that describes an integrator, chosen from its describe().
struct ClosedForm {
  enum class Family { GeneralizedAlpha, CentralDifference };
  Family family = Family::GeneralizedAlpha;
  double alpha_m = 0, alpha_f = 0, gamma = 0, beta = 0;  ///< Chung–Hulbert form (GeneralizedAlpha)
  /// The characteristic polynomial at Ω, ξ.
  Poly poly(double O, double xi) const;
};

/// newmark (α_m = α_f = 0, its gamma and beta), generalized_alpha and hht (their alpha_m,
/// alpha_f, gamma, beta) → GeneralizedAlpha; central_difference → CentralDifference; any other
/// integrator → none. `description` is the integrator's describe() (its "integrator" key names
/// it). Throws std::logic_error if a value the family needs is missing or not a number.
std::optional<ClosedForm> closed_form(const ParamSet& description);

/// `given` for the registry's integrator `name`, plus dt_policy = free if that integrator
/// declares a dt_policy parameter and `given` does not set it: the measurement steps at any Ω,
/// above a stability limit too. Throws InputError on an unknown integrator.
ParamSet measurement_params(const std::string& name, const ParamSet& given);

/// One Ω: the measured props and, if the integrator has one, the closed form's.
struct Point {
  double omega_h = 0;
  Props measured;
  std::optional<Props> closed_form;
};

/// Ω at which ρ∞ is measured.
inline constexpr double kOmegaInfinity = 1e6;

struct Spectrum {
  std::string integrator;  ///< the registered name
  ParamSet description;    ///< describe() after the first measurement
  double xi = 0;
  std::vector<Point> rows;  ///< one per requested Ω
  Point rho_inf;            ///< at Ω = kOmegaInfinity
};

/// Makes `name` through the registry with measurement_params(name, given) (a fresh object per Ω),
/// measures A on sdof(1, xi) at every Ω of `omegas` and at kOmegaInfinity, and evaluates the
/// closed form chosen by closed_form(). Throws InputError on bad parameters or a Ω or ξ that is
/// not finite (Ω ≤ 0, ξ < 0 too), MeasurementError if a step fails.
Spectrum measure_spectrum(const std::string& name, const ParamSet& given, double xi,
                          const std::vector<double>& omegas);

}  // namespace para::spectral
