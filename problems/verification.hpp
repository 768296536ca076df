#pragma once
/// Verification problems with known answers (docs/problems.md "Verification problems"):
///   sdof               linear spring–mass(–damper): period 2π/ω_d and the free response
///   terminal_velocity  a point mass under gravity and quadratic drag: v_t = √(2mg/(ρ C_D S))
///   taut_string        a chain of cables under tension T between fixed ends: f_n = n/(2L) √(T/μ)
///   pendulum           one stiff cable and a mass released from horizontal: T = 4 √(L/g) K(sin θ₀/2)
///   catenary           a cable hanging under its own weight: Irvine's elastic-catenary sag
///   hencky             a clamped circular membrane under pressure: Hencky's centre deflection
/// Each problem states its parameters (with ranges) and references; they are registered in the
/// problem registry by register_verification_problems().
#include "para/params.hpp"
#include "para/problem.hpp"

namespace para {

/// Adds the verification problems to `r`.
void register_verification_problems(Registry<Problem>& r);

/// Closed forms used by the problems (exposed for tests and studies).
namespace closed_form {
/// Period of a rigid pendulum of length L released from rest at angle θ₀ (rad) from the vertical.
double pendulum_period(double length, double gravity, double theta0);
/// Horizontal tension H (N) and midspan sag (m) of an elastic catenary with level supports
/// (Irvine 1981, "Cable Structures", §2.2): span = H L0/EA + (2H/w) asinh(w L0 / 2H),
/// sag = (H/w)(√(1 + (w L0/2H)²) − 1) + w L0²/(8 EA), with w the weight per unstretched length.
struct Catenary {
  double horizontal_tension;
  double sag;
};
Catenary elastic_catenary(double span, double cut_length, double weight_per_length, double EA);
/// Hencky's clamped circular membrane under uniform pressure q (Hencky 1915; the series as
/// corrected by Chien and by Fichter, NASA TP-3658, 1997): Föppl membrane theory, u_r(a) = 0.
/// w0 = c(ν) a (q a / (E h))^{1/3} with c(0.3) ≈ 0.662; σ_r(0) = σ_θ(0) = b0 (E q² a²/h²)^{1/3}.
struct Hencky {
  double b0;                 ///< series constant: σ_r(0) / (E q² a²/h²)^{1/3}
  double centre_deflection;  ///< w0 (m)
  double centre_stress;      ///< σ_r(0) (Pa)
};
Hencky hencky_membrane(double radius, double thickness, double E, double nu, double pressure);
}  // namespace closed_form

}  // namespace para
