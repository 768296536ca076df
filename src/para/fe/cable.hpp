#pragma once
/// Two-node tension-only cable (docs/formulation.md §4):
///   d = x₂ − x₁, l = |d|, ε = (l² − L0²)/(2L0²), S = EA ε if ε > 0 else 0,
///   R₂ = −R₁ = (S/L0) d,  K₂₂ = K₁₁ = −K₁₂ = −K₂₁ = (EA/L0³) d dᵀ + (S/L0) I  (taut only),
///   Π = ½ EA L0 ε² (taut),  ∂Π/∂L0 = ½ EA ε² − EA ε l²/L0²  (energy put in by changing L0).
/// With tension_only = false the same element is a bar that also carries compression: S = EA ε
/// for every ε, and the formulas above hold in both signs (the geometric term (S/L0) I is then
/// negative: a compressed bar softens transversely and can buckle). Local DOFs: [x₁, x₂].
#include <algorithm>
#include <cmath>

#include "para/types.hpp"

namespace para {

using CableVec = Eigen::Matrix<double, 6, 1>;
using CableMat = Eigen::Matrix<double, 6, 6>;

struct CableResponse {
  double strain = 0;           ///< Green strain ε
  double tension = 0;          ///< S = EA ε⁺ (2nd P-K force, N); the true axial force is S l/L0
  double energy = 0;           ///< Π (J)
  double dPi_dL0 = 0;          ///< ∂Π/∂L0 at fixed x (N)
  bool taut = false;           ///< ε > 0 (or ε NaN: the NaN reaches R)
  bool carries_force = false;  ///< taut, or a bar (tension_only = false)
};

/// Internal force R and, if K != nullptr, the tangent (overwritten; zero while a cable is slack).
[[gnu::always_inline]] inline CableResponse cable_internal(const Vec3& x1, const Vec3& x2, double EA,
                                                           double L0, CableVec& R, CableMat* K,
                                                           bool tension_only = true) {
  const Vec3 d = x2 - x1;
  const double l2 = d.squaredNorm(), L02 = L0 * L0;
  CableResponse c;
  c.strain = 0.5 * (l2 - L02) / L02;
  c.taut = !(c.strain <= 0);  // a NaN strain counts as taut: it reaches R and the residual's finiteness check
  c.carries_force = c.taut || !tension_only;
  if (!c.carries_force) {
    R.setZero();
    if (K) K->setZero();
    return c;
  }
  c.tension = EA * c.strain;
  c.energy = 0.5 * EA * L0 * c.strain * c.strain;
  c.dPi_dL0 = 0.5 * EA * c.strain * c.strain - EA * c.strain * l2 / L02;
  const Vec3 f = (c.tension / L0) * d;
  R.head<3>() = -f;
  R.tail<3>() = f;
  if (K) {
    Mat3 k = (EA / (L02 * L0)) * (d * d.transpose());
    k.diagonal().array() += c.tension / L0;
    K->topLeftCorner<3, 3>() = k;
    K->bottomRightCorner<3, 3>() = k;
    K->topRightCorner<3, 3>() = -k;
    K->bottomLeftCorner<3, 3>() = -k;
  }
  return c;
}

/// The discrete gradient of the cable's energy Π = ½ EA L0 (ε⁺)² between two configurations a
/// and b (Gonzalez 1996), for an energy-conserving step: with d_m = (d_a + d_b)/2,
///   R₂ = −R₁ = (Q/L0²) d_m,   Q = (Π_b − Π_a)/(ε_b − ε_a)
/// across the slack/taut switch, and on one branch Π'(ε̄) = EA L0 ε̄⁺, which is that quotient exactly.
/// ε = (|d|² − L0²)/(2L0²) is quadratic in x, so ε_b − ε_a = d_m·(d_b − d_a)/L0² and R·Δx = Π_b − Π_a
/// exactly, also when the cable goes from slack to taut or back within the step (where the
/// midpoint force of the trapezoidal rule gains or loses energy). R is along d_m: equal, opposite
/// and collinear, so linear and angular momentum are kept. With tension_only = false the bar's
/// Π = ½ EA L0 ε² in both signs. Writes R and, if non-null, K = ∂R/∂x_b (overwritten;
///   ∂Q/∂ε_b = (Π'(ε_b) − Q)/(ε_b − ε_a) across the switch, ½ Π''(ε̄) on one branch);
/// returns Π_b − Π_a. `dissipation` α ≥ 0 adds α (Π'(ε_b) − Π'(ε_a)) to Q (the energy-decaying
/// variant): it removes α (ε_b − ε_a)(Π'(ε_b) − Π'(ε_a)) ≥ 0 and keeps both momenta.
inline double cable_discrete_gradient(const Vec3& x1a, const Vec3& x2a, const Vec3& x1b, const Vec3& x2b,
                                      double EA, double L0, CableVec& R, CableMat* K,
                                      bool tension_only = true, double dissipation = 0) {
  const double L02 = L0 * L0;
  const Vec3 da = x2a - x1a, db = x2b - x1b, dm = 0.5 * (da + db);
  const double ea = 0.5 * (da.squaredNorm() - L02) / L02, eb = 0.5 * (db.squaredNorm() - L02) / L02;
  auto energy = [&](double e) { return (e > 0 || !tension_only) ? 0.5 * EA * L0 * e * e : 0.0; };
  auto slope = [&](double e) { return (e > 0 || !tension_only) ? EA * L0 * e : 0.0; };
  const double Pa = energy(ea), Pb = energy(eb), de = eb - ea, ebar = 0.5 * (ea + eb);
  // The secant only across the slack/taut switch: on one branch Π is quadratic (or 0) and the
  // secant is Π'(ε̄) exactly, which the quotient would return with the round-off ε Π/|Δε|.
  const bool secant = tension_only && (ea > 0) != (eb > 0);
  const double Q = (secant ? (Pb - Pa) / de : slope(ebar)) + dissipation * (slope(eb) - slope(ea));
  const Vec3 f = (Q / L02) * dm;
  R.head<3>() = -f;
  R.tail<3>() = f;
  if (K) {
    const double Q_dg = Q - dissipation * (slope(eb) - slope(ea));
    const double dQ =
        (secant ? (slope(eb) - Q_dg) / de : ((ebar > 0 || !tension_only) ? 0.5 * EA * L0 : 0.0)) +
        dissipation * ((eb > 0 || !tension_only) ? EA * L0 : 0.0);
    // ∂f/∂d_b = (dQ/L0²) d_m (∂ε_b/∂d_b)ᵀ + (Q/L0²) ½ I,  ∂ε_b/∂d_b = d_b/L0².
    Mat3 k = (dQ / (L02 * L02)) * (dm * db.transpose());
    k.diagonal().array() += 0.5 * Q / L02;
    K->topLeftCorner<3, 3>() = k;
    K->bottomRightCorner<3, 3>() = k;
    K->topRightCorner<3, 3>() = -k;
    K->bottomLeftCorner<3, 3>() = -k;
  }
  return Pb - Pa;
}

/// The cable with Kelvin–Voigt (strain-rate) damping and a tension cutoff on the total force
/// (docs/formulation.md §6), for stiffness-proportional damping λ > 0:
///   ε̇ = (d·Δv)/L0²  (Δv = v₂ − v₁),   S = max(0, EA (ε + λ ε̇)),   R₂ = −R₁ = (S/L0) d,
///   ∂R₂/∂d  = k_u = (EA/L0³) d (d + λ Δv)ᵀ + (S/L0) I,   ∂R₂/∂Δv = k_v = (λ EA/L0³) d dᵀ   (S > 0),
/// both zero where S = 0. S is continuous in (x, v): a slack cable that is pulled taut picks up its
/// force continuously, where λ K(u) v jumps by λ EA ε̇ at ε = 0 (and Newton cycles across it). The
/// elastic part is cable_internal's S_el = EA ε⁺; the rest, ((S − S_el)/L0) d, is the damping
/// force (ledger: f_damp), and its power (S − S_el) L0 ε̇ is ≥ 0 in every case (S_el ≤ S when
/// ε̇ > 0, S ≤ S_el when ε̇ < 0). At λ = 0 this is cable_internal. Local DOFs: [x₁, x₂].
struct DampedCableResponse {
  CableResponse elastic;       ///< cable_internal's response (strain, S_el, energy, ∂Π/∂L0)
  double tension = 0;          ///< S = max(0, EA (ε + λ ε̇)) (N); a bar: EA (ε + λ ε̇)
  bool carries_force = false;  ///< S > 0, or a bar
};

/// Total force R (elastic + damping), the damping part R_damp, and if Ku/Kv are non-null
/// ∂R/∂x and ∂R/∂v (overwritten; zero where S = 0). `rate_term = false` leaves the
/// nonsymmetric (EA λ/L0³) d Δvᵀ out of Ku (for a symmetric linear solver; Newton iterates on it).
inline DampedCableResponse cable_internal_damped(const Vec3& x1, const Vec3& x2, const Vec3& v1,
                                                 const Vec3& v2, double EA, double L0, double lambda,
                                                 CableVec& R, CableVec& R_damp, CableMat* Ku, CableMat* Kv,
                                                 bool rate_term = true, bool tension_only = true) {
  DampedCableResponse c;
  CableVec R_el;
  c.elastic = cable_internal(x1, x2, EA, L0, R_el, nullptr, tension_only);
  const Vec3 d = x2 - x1, dv = v2 - v1;
  const double L02 = L0 * L0;
  const double strain_rate = d.dot(dv) / L02;
  const double S = EA * (c.elastic.strain + lambda * strain_rate);
  c.carries_force = S > 0 || !tension_only;  // a bar: S in both signs, no cutoff
  c.tension = c.carries_force ? S : 0.0;
  const Vec3 f = (c.tension / L0) * d;
  R.head<3>() = -f;
  R.tail<3>() = f;
  R_damp = R - R_el;
  const auto put = [](CableMat& K, const Mat3& k) {
    K.topLeftCorner<3, 3>() = k;
    K.bottomRightCorner<3, 3>() = k;
    K.topRightCorner<3, 3>() = -k;
    K.bottomLeftCorner<3, 3>() = -k;
  };
  if (!c.carries_force) {
    if (Ku) Ku->setZero();
    if (Kv) Kv->setZero();
    return c;
  }
  const double k0 = EA / (L02 * L0);
  if (Ku) {
    Mat3 k = k0 * (d * (rate_term ? Vec3(d + lambda * dv) : d).transpose());
    k.diagonal().array() += c.tension / L0;
    put(*Ku, k);
  }
  if (Kv) put(*Kv, (lambda * k0) * (d * d.transpose()));
  return c;
}

/// Quadratic drag on a point body (docs/formulation.md §5), w = v − wind, c = ½ ρ_air C_D S:
///   F = −c |w| w,   ∂F/∂v = −c (|w| I + w wᵀ/|w|).
inline Vec3 point_drag(double c, const Vec3& w, Mat3* dF_dv) {
  const double s = w.norm();
  if (dF_dv) {
    *dF_dv = Mat3::Zero();
    if (s > 0) {
      *dF_dv = -c * (w * w.transpose()) / s;
      dF_dv->diagonal().array() -= c * s;
    }
  }
  return -c * s * w;
}

/// Normal-flow drag on a cable (docs/formulation.md §5), c = ½ ρ_air C_D,n d_c, w the mean velocity of
/// the two nodes relative to the air, e = d/l, w_n = (I − e eᵀ) w:
///   F = −c l |w_n| w_n  (half to each node).
/// Returns F and, if requested, ∂F/∂w and ∂F/∂d (the exact dependence on the cable direction and
/// length; d = x₂ − x₁).
inline Vec3 cable_drag(double c, const Vec3& d, const Vec3& w, Mat3* dF_dw, Mat3* dF_dd) {
  const double l = d.norm();
  const Vec3 e = d / l;
  const Mat3 P = Mat3::Identity() - e * e.transpose();
  const Vec3 wn = P * w;
  const double s = wn.norm();
  // T = ∂(|w_n| w_n)/∂w_n = |w_n| I + w_n w_nᵀ/|w_n| (zero at w_n = 0, where |w_n| w_n is C¹).
  Mat3 T = Mat3::Zero();
  if (s > 0) {
    T = (wn * wn.transpose()) / s;
    T.diagonal().array() += s;
  }
  if (dF_dw) *dF_dw = -c * l * T * P;
  if (dF_dd) {
    // dl = eᵀ dd,  de = P dd / l,  dw_n = −((e·w) I + e wᵀ) de.
    Mat3 dwn_de = -(e.dot(w)) * Mat3::Identity() - e * w.transpose();
    *dF_dd = -c * (s * wn * e.transpose() + T * dwn_de * P);
  }
  return -c * l * s * wn;
}

}  // namespace para
