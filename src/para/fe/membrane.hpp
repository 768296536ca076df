#pragma once
/// Isoparametric membrane elements, total Lagrangian (docs/formulation.md §2–3; paper Eqs. 5–15):
///   g_α = H_N,α x_N,  γ_αβ = ½(g_α·g_β − G_α·G_β),  n^αβ = C^αβλμ γ_λμ,
///   R_N = ∫ n^αβ H_N,α g_β √A dξ,
///   K_NM = ∫ [ n^αβ H_N,α H_M,β I + (H_N,α g_β) C^αβλμ (H_M,λ g_μ)ᵀ ] √A dξ,
///   M_NM = ρh ∫ H_N H_M √A dξ · I,
///   follower pressure F_N = ∫ p H_N (g_1 × g_2) dξ,
///   load stiffness ∂F_N/∂x_M = ∫ p H_N (H_M,2 [g_1]× − H_M,1 [g_2]×) dξ.
/// NN = 3: linear triangle (1-point stiffness, exact for constant strain; 3-point Gauss–Hammer
/// for mass and loads). NN = 4: bilinear quadrilateral, 2×2 Gauss for everything.
/// Local DOF 3N + i is component i of node N.
#include <array>
#include <string>

#include "para/fe/material.hpp"
#include "para/types.hpp"

namespace para {

template <int NN>
struct MembraneRule;

template <>
struct MembraneRule<3> {
  static constexpr int kStiffness = 1, kLoad = 3;
  static void shape(double s, double t, Eigen::Matrix<double, 3, 1>& H, Eigen::Matrix<double, 3, 2>& dH) {
    H << 1 - s - t, s, t;
    dH << -1, -1, 1, 0, 0, 1;
  }
  static constexpr std::array<std::array<double, 3>, 1> stiffness_points{{{1.0 / 3, 1.0 / 3, 0.5}}};
  static constexpr std::array<std::array<double, 3>, 3> load_points{
      {{1.0 / 6, 1.0 / 6, 1.0 / 6}, {2.0 / 3, 1.0 / 6, 1.0 / 6}, {1.0 / 6, 2.0 / 3, 1.0 / 6}}};
};

template <>
struct MembraneRule<4> {
  static constexpr int kStiffness = 4, kLoad = 4;
  static void shape(double s, double t, Eigen::Matrix<double, 4, 1>& H, Eigen::Matrix<double, 4, 2>& dH) {
    H << 0.25 * (1 - s) * (1 - t), 0.25 * (1 + s) * (1 - t), 0.25 * (1 + s) * (1 + t),
        0.25 * (1 - s) * (1 + t);
    dH << -0.25 * (1 - t), -0.25 * (1 - s), 0.25 * (1 - t), -0.25 * (1 + s), 0.25 * (1 + t), 0.25 * (1 + s),
        -0.25 * (1 + t), 0.25 * (1 - s);
  }
  static constexpr double g = 0.57735026918962576451;  // 1/√3
  static constexpr std::array<std::array<double, 3>, 4> stiffness_points{
      {{-g, -g, 1.0}, {g, -g, 1.0}, {g, g, 1.0}, {-g, g, 1.0}}};
  static constexpr std::array<std::array<double, 3>, 4> load_points = stiffness_points;
};

/// Reference-configuration data of one membrane element, computed once at set-up.
template <int NN>
struct MembraneGeometry {
  using Rule = MembraneRule<NN>;
  using VecN = Eigen::Matrix<double, NN, 1>;
  using MatN2 = Eigen::Matrix<double, NN, 2>;
  struct StiffnessPoint {
    MatN2 dH;
    Vec3 G1, G2;     ///< reference base vectors G_α
    Mat2 A;          ///< A_αβ
    Mat2 A_contra;   ///< A^αβ
    double w_sqrtA;  ///< quadrature weight × √A
  };
  struct LoadPoint {
    VecN H;
    MatN2 dH;
    double w;        ///< quadrature weight (natural domain)
    double w_sqrtA;  ///< quadrature weight × √A
  };
  std::array<StiffnessPoint, Rule::kStiffness> stiffness;
  std::array<LoadPoint, Rule::kLoad> load;
  /// Σ_q w_q H_N(ξ_q): the follower pressure's nodal weights where g₁ × g₂ is constant over the
  /// element (the linear triangle: F_N = p (Σ_q w_q H_N) g₁ × g₂, one cross product instead of three).
  /// Zero for the quadrilateral, whose pressure is summed point by point.
  VecN load_weight = VecN::Zero();
  double area = 0;  ///< reference area ∫ √A dξ

  /// Throws InputError (naming `where`) if the element is degenerate or inverted in the
  /// reference configuration (zero or negative √A at a quadrature point or a corner).
  /// `prestretch` s > 0: the mesh Y is the fabric stretched isotropically by s from its stress-free
  /// (cut) state, whose metric A_αβ/s², base vectors G_α/s and area are what is stored: at u = 0
  /// the element carries the Green strain ½(s² − 1) in every direction, and its mass and gravity
  /// come from the stress-free area (ρ h A/s²), as a cable's from its cut length.
  static MembraneGeometry make(const std::array<Vec3, NN>& Y, const std::string& where,
                               double prestretch = 1.0);
};

template <int NN>
using MembraneVec = Eigen::Matrix<double, 3 * NN, 1>;
template <int NN>
using MembraneMat = Eigen::Matrix<double, 3 * NN, 3 * NN>;

/// Internal force R (3NN) and strain energy; writes the tangent into K if K != nullptr (exactly
/// symmetric: its upper triangle, mirrored; the law's D must be symmetric). x holds the current
/// nodal positions.
template <int NN>
double membrane_internal(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                         const std::array<Vec3, NN>& x, MembraneVec<NN>& R, MembraneMat<NN>* K);

/// The membrane with Kelvin–Voigt (strain-rate) damping (docs/formulation.md §6): the law is
/// evaluated at the strain advanced by λ times its rate,
///   ė = B(x) v   (Green strain rate, ė_αβ = sym(g_α·v_,β): objective),   e* = e + λ ė,
///   R = ∫ Bᵀ n(e*) √A dξ,
///   ∂R/∂x = ∫ [Bᵀ D(e*) (B + λ B_v) + G(n(e*))] √A dξ,    ∂R/∂v = λ ∫ Bᵀ D(e*) B √A dξ,
/// with B_v = ∂(B v)/∂x (B with g_α replaced by v_,α) and G(n) the geometric stiffness of n. For
/// St Venant–Kirchhoff n(e*) = n(e) + λ D ė, i.e. λ K_mat v, Rayleigh's material part; for the
/// tension-field law the damping stress obeys the law too (no compressive viscous stress, and
/// n is continuous across the taut/wrinkled/slack boundaries). The damping part
/// R_damp = R − ∫ Bᵀ n(e) √A dξ goes to the ledger. Writes R, R_damp and, if non-null, Ku and Kv
/// (overwritten); returns the elastic strain energy ∫ W(e) √A dξ. `rate_term = false` leaves the
/// nonsymmetric λ Bᵀ D B_v out of Ku (symmetric linear solver; Newton iterates on it).
template <int NN>
double membrane_internal_damped(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                                const std::array<Vec3, NN>& x, const MembraneVec<NN>& v, double lambda,
                                MembraneVec<NN>& R, MembraneVec<NN>& R_damp, MembraneMat<NN>* Ku,
                                MembraneMat<NN>* Kv, bool rate_term = true);

/// The discrete gradient of the strain energy Π between two configurations xa and xb, for an
/// energy-conserving step (docs/energy-momentum.md §2). At each stiffness point, with the Green
/// strains e_a, e_b and Δe = e_b − e_a, the stress averaged along the strain segment (the
/// averaged-vector-field discrete gradient),
///   n_alg = ∫₀¹ n(e_a + s Δe) ds + c Δe,   R = ∫ B(x_m)ᵀ n_alg √A dξ,   x_m = (xa + xb)/2:
/// where W is one quadratic form between the ends (MembraneMaterial::quadratic_between; St
/// Venant–Kirchhoff always) the midpoint n(ē), Simo & Tarnow's stress, exact; elsewhere Gauss on
/// the pieces between the law's state changes, with c = (W_b − W_a − n_avg·Δe)/|Δe|² the
/// quadrature's remainder (0 where |Δe| < 1e-4 |e|). The Green strain is quadratic in x, so
/// Δe = B(x_m)(xb − xa) exactly and R·(xb − xa) = Π(xb) − Π(xa) for any law (with the element's
/// quadrature), across its taut/wrinkled/slack boundaries too.
/// R is the gradient of an invariant energy evaluated at x_m with a symmetric n_alg, so
/// Σ_N R_N = 0 and Σ_N x_m,N × R_N = 0 (linear and angular momentum). Writes R and, if non-null,
/// K = ∂R/∂xb (overwritten; not symmetric); returns Π(xb) − Π(xa).
/// `dissipation` α ≥ 0 adds the stress α (n(e_b) − n(e_a)) (the energy-decaying variant,
/// docs/energy-momentum.md §7): it removes α Δe·(n(e_b) − n(e_a)) ≥ 0 per stiffness point (the
/// laws' energies are convex, so n is monotone) and keeps both momenta.
template <int NN>
double membrane_discrete_gradient(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                                  const std::array<Vec3, NN>& xa, const std::array<Vec3, NN>& xb,
                                  MembraneVec<NN>& R, MembraneMat<NN>* K, double dissipation = 0);

template <int NN>
double membrane_energy(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                       const std::array<Vec3, NN>& x);

/// Largest principal Green strain over the quadrature points (physical, not natural, components).
template <int NN>
double membrane_max_green_strain(const MembraneGeometry<NN>& g, const std::array<Vec3, NN>& x);

/// Second Piola–Kirchhoff stress resultant (N/m) at each stiffness quadrature point as a
/// Cartesian tensor on the reference surface, S = n^αβ G_α ⊗ G_β.
template <int NN>
std::array<Mat3, MembraneRule<NN>::kStiffness> membrane_stress(const MembraneGeometry<NN>& g,
                                                               const MembraneMaterial& mat,
                                                               const std::array<Vec3, NN>& x);

/// What an engineer reads off one membrane element: the element-mean principal Cauchy stress
/// resultants and Green strains with their directions.
struct MembraneStressState {
  double stress[2] = {0, 0};  ///< σ1 ≥ σ2 (N/m), per unit current length
  Vec3 stress_direction[2];   ///< unit principal directions of σ (current configuration)
  double strain[2] = {0, 0};  ///< principal Green strains E1 ≥ E2
  Vec3 strain_direction[2];   ///< their unit directions (reference configuration)
  double current_area = 0;    ///< a = ∫ |g1 × g2| dξ (m²)
  /// The law's state (MembraneMaterial::state_code) covering most of the element's reference
  /// area over its stiffness points, ties to the more relaxed one; −1 if the law has none.
  int law_state = -1;
};

/// Mean Cauchy stress resultant over the current area and mean Green strain over the reference
/// area, at the stiffness points (a triangle has one: exact):
///   σ = (1/a) Σ_q w_q √A n^αβ g_α ⊗ g_β   (σ = J⁻¹ F S Fᵀ, F G_α = g_α, J = √a/√A),
///   E = (1/A) Σ_q w_q √A γ_αβ G^α ⊗ G^β   (G^α = A^αβ G_β),
/// each decomposed in its tangent plane (spanned by the mean g_α, resp. G_α).
template <int NN>
MembraneStressState membrane_stress_state(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                                          const std::array<Vec3, NN>& x);

/// Scalar consistent mass ρh ∫ H_N H_M √A dξ (NN × NN; multiply by I₃ per block).
template <int NN>
Eigen::Matrix<double, NN, NN> membrane_mass(const MembraneGeometry<NN>& g, double rho_h);

/// Follower pressure force F (3NN) for net pressure p; writes ∂F/∂x into Kp if non-null.
template <int NN>
void membrane_pressure(const MembraneGeometry<NN>& g, double p, const std::array<Vec3, NN>& x,
                       MembraneVec<NN>& F, MembraneMat<NN>* Kp);

}  // namespace para
