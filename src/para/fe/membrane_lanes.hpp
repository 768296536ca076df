#pragma once
/// The residual (St Venant–Kirchhoff or the tension field, with or without Kelvin–Voigt damping) and
/// the tangent (without it) of two membrane elements at once, one element in each lane of an SSE2
/// register (docs/performance.md §4, "Two elements in the two lanes"; membrane_lanes_tangent below): per lane
/// the internal force of membrane_internal less the follower pressure of membrane_pressure,
///   R_N = Σ_q w√A (s¹¹H_N,1 + s¹²H_N,2) g₁ + (s²²H_N,2 + s¹²H_N,1) g₂,   n = D(A^αβ) e,  s = w√A n,
///   F_N = Σ_q p w_q H_N (g₁ × g₂)   (the triangle: p (Σ_q w_q H_N) g₁ × g₂, its normal constant),
/// with each lane doing the scalar kernels' IEEE operations in their order (no FMA in the portable
/// build), so each lane's R − F is the scalar R − F bit for bit (tests:
/// Membrane.TwoLanesAreTheScalarKernelsBitForBit, JacobianFd.TwoLanePassesAreTheScalarElementPassBitForBit;
/// skipped with -march=native, whose FMA contracts the two paths differently). The quadrilateral's load
/// points are its stiffness points, so its pressure takes the base vectors the internal force formed: the
/// same values.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>

#include "para/fe/material.hpp"
#include "para/fe/membrane.hpp"

namespace para {

/// Two doubles, one per element: GCC's vector extension, SSE2's packed double operations.
using Lanes = double __attribute__((vector_size(16)));
using LaneMask = std::int64_t __attribute__((vector_size(16)));

/// The rule's shape functions at its points, the same for every element of NN nodes (MembraneGeometry
/// stores its own copy per element; MembraneLaneRule::matches checks that they are these).
template <int NN>
struct MembraneLaneRule {
  using Rule = MembraneRule<NN>;
  std::array<Eigen::Matrix<double, NN, 2>, Rule::kStiffness> dH;
  std::array<Eigen::Matrix<double, NN, 1>, Rule::kLoad> H;
  std::array<double, Rule::kLoad> w{};
  Eigen::Matrix<double, NN, 1> load_weight;  ///< the triangle's Σ_q w_q H_N

  static MembraneLaneRule of(const MembraneGeometry<NN>& g) {
    MembraneLaneRule r;
    for (int q = 0; q < Rule::kStiffness; ++q) r.dH[q] = g.stiffness[q].dH;
    for (int q = 0; q < Rule::kLoad; ++q) r.H[q] = g.load[q].H, r.w[q] = g.load[q].w;
    r.load_weight = g.load_weight;
    return r;
  }
  /// g's shape data equal this rule's bit for bit (and, what the kernel relies on, the load points'
  /// dH the stiffness points': the triangle's one constant dH, the quadrilateral's shared points).
  bool matches(const MembraneGeometry<NN>& g) const {
    auto same = [](const auto& a, const auto& b) {
      return std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
    };
    for (int q = 0; q < Rule::kStiffness; ++q)
      if (!same(dH[q], g.stiffness[q].dH)) return false;
    for (int q = 0; q < Rule::kLoad; ++q) {
      if (!same(H[q], g.load[q].H) || std::memcmp(&w[q], &g.load[q].w, sizeof(double)) != 0) return false;
      if (!same(g.load[q].dH, g.stiffness[NN == 3 ? 0 : q].dH)) return false;
    }
    return same(load_weight, g.load_weight);
  }
};

/// Two elements' reference data, lane 0 the first, lane 1 the second.
template <int NN>
struct MembraneLanePair {
  struct Point {
    Lanes A11, A22, A12;  ///< A_αβ (the stress-free metric)
    Lanes a, b, c;        ///< A^11, A^12, A^22
    Lanes b21;            ///< A^21 (A^12 as the inverse stores it)
    Lanes w_sqrtA;
  };
  std::array<Point, MembraneRule<NN>::kStiffness> point;
  /// Both lanes St Venant–Kirchhoff, or both the tension field (TensionFieldMembrane) on its taut law.
  bool tension_field = false;
  Lanes lambda_h{}, mu_h{}, l2m{},
      two_mu_h{};  ///< the (taut) laws' λh, μh, λh + 2μh, 2μh (as StVenantKirchhoff forms them)
  Lanes nu{}, hE{}, rho{}, one_minus_rho{};  ///< the tension field's ν, hE, residual stiffness ρ and 1 − ρ
  LaneMask mixes = {0, 0};                   ///< ρ > 0: W = (1 − ρ) W + ρ W_SVK where not taut

  /// The pair of elements g0 (lane 0) and g1 (lane 1), or nothing unless both laws are St
  /// Venant–Kirchhoff or both the tension field.
  static std::optional<MembraneLanePair> of(const MembraneGeometry<NN>& g0, const MembraneMaterial& law0,
                                            const MembraneGeometry<NN>& g1, const MembraneMaterial& law1) {
    const auto *tf0 = dynamic_cast<const TensionFieldMembrane*>(&law0),
               *tf1 = dynamic_cast<const TensionFieldMembrane*>(&law1);
    const auto *svk0 = tf0 ? &tf0->taut_law() : dynamic_cast<const StVenantKirchhoff*>(&law0),
               *svk1 = tf1 ? &tf1->taut_law() : dynamic_cast<const StVenantKirchhoff*>(&law1);
    if (!svk0 || !svk1 || !tf0 != !tf1) return std::nullopt;
    const StVenantKirchhoff &m0 = *svk0, &m1 = *svk1;
    MembraneLanePair p;
    for (int q = 0; q < MembraneRule<NN>::kStiffness; ++q) {
      const auto& s0 = g0.stiffness[q];
      const auto& s1 = g1.stiffness[q];
      auto& pt = p.point[q];
      pt.A11 = Lanes{s0.A(0, 0), s1.A(0, 0)};
      pt.A22 = Lanes{s0.A(1, 1), s1.A(1, 1)};
      pt.A12 = Lanes{s0.A(0, 1), s1.A(0, 1)};
      pt.a = Lanes{s0.A_contra(0, 0), s1.A_contra(0, 0)};
      pt.b = Lanes{s0.A_contra(0, 1), s1.A_contra(0, 1)};
      pt.c = Lanes{s0.A_contra(1, 1), s1.A_contra(1, 1)};
      pt.b21 = Lanes{s0.A_contra(1, 0), s1.A_contra(1, 0)};
      pt.w_sqrtA = Lanes{s0.w_sqrtA, s1.w_sqrtA};
    }
    p.lambda_h = Lanes{m0.lambda_h(), m1.lambda_h()};
    p.mu_h = Lanes{m0.mu_h(), m1.mu_h()};
    p.l2m = Lanes{m0.lambda_h() + 2 * m0.mu_h(), m1.lambda_h() + 2 * m1.mu_h()};
    p.two_mu_h = Lanes{2 * m0.mu_h(), 2 * m1.mu_h()};
    if (tf0) {
      p.tension_field = true;
      p.nu = Lanes{m0.poisson_ratio(), m1.poisson_ratio()};
      p.hE = Lanes{m0.youngs_modulus() * m0.thickness(), m1.youngs_modulus() * m1.thickness()};
      const double rho0 = tf0->residual_stiffness(), rho1 = tf1->residual_stiffness();
      p.rho = Lanes{rho0, rho1};
      p.one_minus_rho = Lanes{1 - rho0, 1 - rho1};
      p.mixes = LaneMask{rho0 > 0 ? -1L : 0L, rho1 > 0 ? -1L : 0L};
    }
    return p;
  }
};

/// Lane by lane: a where m, b elsewhere (bitwise).
inline Lanes select(LaneMask m, Lanes a, Lanes b) {
  return (Lanes)(((LaneMask)a & m) | ((LaneMask)b & ~m));
}

/// The law's n (and, with kEnergy, W) at Voigt strain e for both lanes: St Venant–Kirchhoff's
/// D(A^αβ) e (StVenantKirchhoff::evaluate, in Eigen's order: D e's first two rows left to right, the
/// last (D₃₂e₂ + D₃₃e₃) + D₃₁e₁), or with kTensionField TensionFieldMembrane::respond: its taut,
/// wrinkled and slack stresses each formed and the lane's own selected (the selects for
/// std::max(0, r²) and for ρ > 0 mirror the scalar law's branches where no test input tells them
/// apart: r² below 0 by round-off, or (1 − 0) n + 0 · n_SVK with n_SVK not finite).
template <int NN, bool kEnergy, bool kTensionField>
[[gnu::always_inline]] inline void lane_stress(const MembraneLanePair<NN>& pair,
                                               const typename MembraneLanePair<NN>::Point& pt, Lanes e0,
                                               Lanes e1, Lanes e2, Lanes n[3], Lanes& W) {
  const Lanes zero = {0.0, 0.0};
  const Lanes b2 = pt.b * pt.b, ac = pt.a * pt.c;
  const Lanes D00 = pair.l2m * (pt.a * pt.a), D11 = pair.l2m * (pt.c * pt.c);
  const Lanes D02 = pair.l2m * (pt.a * pt.b), D12 = pair.l2m * (pt.b * pt.c);
  const Lanes D01 = pair.lambda_h * ac + pair.two_mu_h * b2;
  const Lanes D22 = pair.lambda_h * b2 + pair.mu_h * (ac + b2);
  n[0] = D00 * e0 + D01 * e1 + D02 * e2;
  n[1] = D01 * e0 + D11 * e1 + D12 * e2;
  n[2] = (D12 * e1 + D22 * e2) + D02 * e0;
  W = zero;
  if constexpr (kEnergy) W = 0.5 * (n[0] * e0 + n[1] * e1 + n[2] * e2);
  if constexpr (kTensionField) {
    // Principal strains E1 ≥ E2 of γ^α_β (principal_green_strains), then the state's stress.
    const Lanes g12 = 0.5 * e2;
    const Lanes m11 = pt.a * e0 + pt.b * g12, m12 = pt.a * g12 + pt.b * e1;
    const Lanes m21 = pt.b21 * e0 + pt.c * g12, m22 = pt.b21 * g12 + pt.c * e1;
    const Lanes half_diff = 0.5 * (m11 - m22);
    const Lanes r2 = half_diff * half_diff + m12 * m21;
    const Lanes r2_plus = select(zero < r2, r2, zero);  // std::max(0.0, r²)
    const Lanes r = {std::sqrt(r2_plus[0]), std::sqrt(r2_plus[1])};
    const Lanes mean = 0.5 * (m11 + m22);
    const Lanes E1 = mean + r, E2 = mean - r;
    const LaneMask stretched = E1 > zero, taut = stretched & (E2 + pair.nu * E1 > zero);
    // Wrinkled: n = hE E1 (½ a + q/(2r)), q = ½ I1 a − det(A^αβ) [γ22, γ11, −γ12], W = ½ hE E1².
    const Lanes half_diff_E = 0.5 * (E1 - E2), I1 = E1 + E2, detA = pt.a * pt.c - pt.b21 * pt.b;
    const Lanes av[3] = {pt.a, pt.c, pt.b}, ev[3] = {e1, e0, -0.5 * e2};
    const Lanes half_I1 = 0.5 * I1, two_r = 2 * half_diff_E, hE_E1 = pair.hE * E1;
    for (int i = 0; i < 3; ++i) {
      const Lanes qi = half_I1 * av[i] - detA * ev[i];
      Lanes n_state = select(stretched, hE_E1 * (0.5 * av[i] + qi / two_r), zero);  // slack: 0
      n_state = select(pair.mixes, pair.one_minus_rho * n_state + pair.rho * n[i], n_state);
      n[i] = select(taut, n[i], n_state);
    }
    if constexpr (kEnergy) {
      Lanes W_state = select(stretched, 0.5 * pair.hE * E1 * E1, zero);
      W_state = select(pair.mixes, pair.one_minus_rho * W_state + pair.rho * W, W_state);
      W = select(taut, W, W_state);
    }
  }
}

/// a · b of two 3-vectors, both lanes, summed left to right (Eigen's Vector3d::dot).
inline Lanes lane_dot(const Lanes* a, const Lanes* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// g_α = Σ_N H_N,α x_N and the Green strain (Voigt, 2γ12) against the pair's A_αβ at one point, both
/// lanes (base_vectors and green_strain of membrane.cpp, in their order).
template <int NN>
[[gnu::always_inline]] inline void lane_base_vectors_and_strain(
    const Eigen::Matrix<double, NN, 2>& dH, const typename MembraneLanePair<NN>::Point& pt,
    const std::array<std::array<Lanes, 3>, NN>& x, Lanes g1[3], Lanes g2[3], Lanes& e0, Lanes& e1,
    Lanes& e2) {
  const Lanes zero = {0.0, 0.0};
  for (int i = 0; i < 3; ++i) g1[i] = zero, g2[i] = zero;
  for (int N = 0; N < NN; ++N)
    for (int i = 0; i < 3; ++i) {
      g1[i] = g1[i] + dH(N, 0) * x[N][i];
      g2[i] = g2[i] + dH(N, 1) * x[N][i];
    }
  e0 = 0.5 * (lane_dot(g1, g1) - pt.A11), e1 = 0.5 * (lane_dot(g2, g2) - pt.A22),
  e2 = lane_dot(g1, g2) - pt.A12;
}

/// What membrane_lanes_residual reads besides positions with kDamped: the lanes' nodal velocities
/// v[N][i] and λ (Kelvin–Voigt, membrane_internal_damped: the law at e + λ ė, ė = B v).
template <int NN>
struct LaneDamping {
  const std::array<std::array<Lanes, 3>, NN>* v = nullptr;
  double lambda = 0;
  std::array<Lanes, 3 * NN>* R_damp = nullptr;  ///< written: R − the force of n(e) alone
};

/// R = internal force − follower pressure of the pair at nodal positions x[N][i] (lane k: element
/// k), the pressure p of each lane applied where `loaded` (R itself elsewhere, not R − 0 · F, which
/// is NaN where F is not finite); F the pressure force (valid where loaded). With kEnergy, W = the
/// strain energy Σ_q w√A W(e) (membrane_internal's return). kTensionField: the pair's law is the
/// tension field (lane_stress). kDamped: Kelvin–Voigt damping (LaneDamping; the ordering of
/// membrane_internal_damped, its R_damp too).
template <int NN, bool kEnergy = false, bool kTensionField = false, bool kDamped = false>
[[gnu::always_inline]] inline void membrane_lanes_residual(
    const MembraneLaneRule<NN>& rule, const MembraneLanePair<NN>& pair,
    const std::array<std::array<Lanes, 3>, NN>& x, Lanes p, LaneMask loaded, std::array<Lanes, 3 * NN>& R,
    std::array<Lanes, 3 * NN>& F, Lanes* W = nullptr, const LaneDamping<NN>& damping = {}) {
  using Rule = MembraneRule<NN>;
  static_assert(NN == 3 || Rule::kLoad == Rule::kStiffness,
                "the quadrilateral's load points are its stiffness points");
  const Lanes zero = {0.0, 0.0};
  Lanes energy = zero;
  R.fill(zero);
  F.fill(zero);
  if constexpr (kDamped) damping.R_damp->fill(zero);
  for (int q = 0; q < Rule::kStiffness; ++q) {
    const auto& dH = rule.dH[q];
    const auto& pt = pair.point[q];
    Lanes g1[3], g2[3], e0, e1, e2;  // the law's n at the Green strain
    lane_base_vectors_and_strain<NN>(dH, pt, x, g1, g2, e0, e1, e2);
    Lanes n[3], W_point;
    lane_stress<NN, kEnergy, kTensionField>(pair, pt, e0, e1, e2, n, W_point);
    Lanes n_damp[3] = {zero, zero, zero};
    if constexpr (kDamped) {  // n at e + λ ė, ė = (g₁·v,₁, g₂·v,₂, g₁·v,₂ + g₂·v,₁); n − n(e) the damping
                              // part
      const auto& v = *damping.v;
      Lanes h1[3] = {zero, zero, zero}, h2[3] = {zero, zero, zero};
      for (int N = 0; N < NN; ++N)
        for (int i = 0; i < 3; ++i) {
          h1[i] = h1[i] + dH(N, 0) * v[N][i];
          h2[i] = h2[i] + dH(N, 1) * v[N][i];
        }
      const double lambda = damping.lambda;
      const Lanes r0 = lane_dot(g1, h1), r1 = lane_dot(g2, h2), r2 = lane_dot(g1, h2) + lane_dot(g2, h1);
      Lanes n_total[3], W_unused;
      lane_stress<NN, false, kTensionField>(pair, pt, e0 + lambda * r0, e1 + lambda * r1, e2 + lambda * r2,
                                            n_total, W_unused);
      for (int i = 0; i < 3; ++i) n_damp[i] = n_total[i] - n[i], n[i] = n_total[i];
    }
    if constexpr (kEnergy) energy = energy + pt.w_sqrtA * W_point;
    const Lanes s0 = pt.w_sqrtA * n[0], s1 = pt.w_sqrtA * n[1], s2 = pt.w_sqrtA * n[2];
    for (int N = 0; N < NN; ++N) {
      const Lanes c1 = s0 * dH(N, 0) + s2 * dH(N, 1), c2 = s1 * dH(N, 1) + s2 * dH(N, 0);
      for (int i = 0; i < 3; ++i) R[3 * N + i] = R[3 * N + i] + (c1 * g1[i] + c2 * g2[i]);
    }
    if constexpr (kDamped) {
      auto& Rd = *damping.R_damp;
      const Lanes d0 = pt.w_sqrtA * n_damp[0], d1 = pt.w_sqrtA * n_damp[1], d2 = pt.w_sqrtA * n_damp[2];
      for (int N = 0; N < NN; ++N) {
        const Lanes c1 = d0 * dH(N, 0) + d2 * dH(N, 1), c2 = d1 * dH(N, 1) + d2 * dH(N, 0);
        for (int i = 0; i < 3; ++i) Rd[3 * N + i] = Rd[3 * N + i] + (c1 * g1[i] + c2 * g2[i]);
      }
    }
    {  // the load at this point (the triangle: its one normal; the quadrilateral: its load point q)
      const Lanes nrm[3] = {g1[1] * g2[2] - g1[2] * g2[1], g1[2] * g2[0] - g1[0] * g2[2],
                            g1[0] * g2[1] - g1[1] * g2[0]};
      if constexpr (NN == 3) {
        for (int N = 0; N < NN; ++N)
          for (int i = 0; i < 3; ++i) F[3 * N + i] = (p * rule.load_weight[N]) * nrm[i];
      } else {
        const Lanes pw = p * rule.w[q];
        for (int N = 0; N < NN; ++N)
          for (int i = 0; i < 3; ++i) F[3 * N + i] = F[3 * N + i] + (pw * rule.H[q][N]) * nrm[i];
      }
    }
  }
  for (int k = 0; k < 3 * NN; ++k)  // bitwise select: R − F where loaded, R elsewhere
    R[k] = select(loaded, R[k] - F[k], R[k]);
  if constexpr (kEnergy) *W = energy;
}

/// The residual R − F of membrane_lanes_residual with its tangent, both lanes at once:
///   K = c_u (K_int − K_p),  K_int = Σ_q w√A (Bᵀ D B + n^αβ H_N,α H_M,β I₃),  (K_p)_NM = [k_NM]×,
/// what StructuralModel's element pass forms from membrane_internal (K), `K *= c_u` and
/// membrane_pressure (K − c_u K_p where loaded, with `load_stiffness`). The law is each lane's own
/// (`law[k]->evaluate`, scalar: n, D and W); every product is formed in both lanes in the scalar
/// kernels' order: Bᵀ D's coefficients (B₀ᵢD₀ⱼ + B₁ᵢD₁ⱼ) + B₂ᵢD₂ⱼ (Eigen's SSE2-vectorised sum of a
/// contiguous row of three), the upper triangle's w ((BᵀD)ᵢ₀B₀ⱼ + ((BᵀD)ᵢ₁B₁ⱼ + (BᵀD)ᵢ₂B₂ⱼ)) (its
/// unvectorised sum of a strided row), mirrored once. Those orders are the portable SSE2 build's
/// (a build that vectorises otherwise sums the first differently: the tests would fail there, as
/// they skip under FMA; Membrane.TwoLanesAreTheScalarKernelsBitForBit, JacobianFd.TwoLanePasses…).
/// K is column-major, 3NN × 3NN; W (if asked) the strain energy Σ_q w√A W(e).
template <int NN>
void membrane_lanes_tangent(const MembraneLaneRule<NN>& rule, const MembraneLanePair<NN>& pair,
                            const std::array<const MembraneMaterial*, 2>& law,
                            const std::array<std::array<Lanes, 3>, NN>& x, Lanes p, LaneMask loaded,
                            double c_u, bool load_stiffness, std::array<Lanes, 3 * NN>& R,
                            std::array<Lanes, 3 * NN>& F, std::array<Lanes, 9 * NN * NN>& K,
                            Lanes* W = nullptr) {
  using Rule = MembraneRule<NN>;
  static_assert(NN == 3 || Rule::kLoad == Rule::kStiffness,
                "the quadrilateral's load points are its stiffness points");
  constexpr int n = 3 * NN;
  const Lanes zero = {0.0, 0.0};
  Lanes energy = zero;
  R.fill(zero);
  F.fill(zero);
  K.fill(zero);
  std::array<std::array<Lanes, 3>, NN * NN> kp;                // the load stiffness' skew vectors k_NM
  if (NN == 4 && load_stiffness) kp.fill({zero, zero, zero});  // summed over the points (the triangle: set)
  for (int q = 0; q < Rule::kStiffness; ++q) {
    const auto& dH = rule.dH[q];
    const auto& pt = pair.point[q];
    Lanes g1[3], g2[3], e0, e1, e2;
    lane_base_vectors_and_strain<NN>(dH, pt, x, g1, g2, e0, e1, e2);
    // Each lane's law, scalar: n, D and W at its strain.
    Lanes nl[3], D[3][3], W_point;
    for (int k = 0; k < 2; ++k) {
      Mat2 A_contra;
      A_contra << pt.a[k], pt.b[k], pt.b21[k], pt.c[k];
      Vec3 nk;
      Mat3 Dk;
      W_point[k] = law[static_cast<std::size_t>(k)]->evaluate(A_contra, Vec3(e0[k], e1[k], e2[k]), nk, Dk);
      for (int i = 0; i < 3; ++i) {
        nl[i][k] = nk[i];
        for (int j = 0; j < 3; ++j) D[i][j][k] = Dk(i, j);
      }
    }
    energy = energy + pt.w_sqrtA * W_point;
    const Lanes w = pt.w_sqrtA;
    const Lanes s0 = w * nl[0], s1 = w * nl[1], s2 = w * nl[2];
    for (int N = 0; N < NN; ++N) {
      const Lanes c1 = s0 * dH(N, 0) + s2 * dH(N, 1), c2 = s1 * dH(N, 1) + s2 * dH(N, 0);
      for (int i = 0; i < 3; ++i) R[3 * N + i] = R[3 * N + i] + (c1 * g1[i] + c2 * g2[i]);
    }
    // B (strain_variation) and Bᵀ D.
    Lanes B[3][n], BtD[n][3];
    for (int N = 0; N < NN; ++N)
      for (int i = 0; i < 3; ++i) {
        B[0][3 * N + i] = dH(N, 0) * g1[i];
        B[1][3 * N + i] = dH(N, 1) * g2[i];
        B[2][3 * N + i] = dH(N, 0) * g2[i] + dH(N, 1) * g1[i];
      }
    for (int r = 0; r < n; ++r)
      for (int j = 0; j < 3; ++j) BtD[r][j] = (B[0][r] * D[0][j] + B[1][r] * D[1][j]) + B[2][r] * D[2][j];
    for (int j = 0; j < n; ++j)
      for (int i = 0; i <= j; ++i) {
        Lanes& kij = K[static_cast<std::size_t>(i + n * j)];
        kij = kij + w * (BtD[i][0] * B[0][j] + (BtD[i][1] * B[1][j] + BtD[i][2] * B[2][j]));
      }
    // The geometric stiffness, blocks N ≤ M (add_geometric_stiffness).
    for (int N = 0; N < NN; ++N)
      for (int M = N; M < NN; ++M) {
        const Lanes s = nl[0] * dH(N, 0) * dH(M, 0) + nl[1] * dH(N, 1) * dH(M, 1) +
                        nl[2] * (dH(N, 0) * dH(M, 1) + dH(N, 1) * dH(M, 0));
        for (int d = 0; d < 3; ++d) {
          Lanes& kij = K[static_cast<std::size_t>(3 * N + d + n * (3 * M + d))];
          kij = kij + w * s;
        }
      }
    // The follower pressure at this point (membrane_pressure).
    const Lanes nrm[3] = {g1[1] * g2[2] - g1[2] * g2[1], g1[2] * g2[0] - g1[0] * g2[2],
                          g1[0] * g2[1] - g1[1] * g2[0]};
    Lanes c[NN][3];  // H_M,2 g_1 − H_M,1 g_2
    if (load_stiffness)
      for (int M = 0; M < NN; ++M)
        for (int i = 0; i < 3; ++i) c[M][i] = dH(M, 1) * g1[i] - dH(M, 0) * g2[i];
    if constexpr (NN == 3) {
      for (int N = 0; N < NN; ++N) {
        const Lanes pwN = p * rule.load_weight[N];
        for (int i = 0; i < 3; ++i) F[3 * N + i] = pwN * nrm[i];
        if (load_stiffness)
          for (int M = 0; M < NN; ++M)
            for (int i = 0; i < 3; ++i) kp[N * NN + M][i] = pwN * c[M][i];
      }
    } else {
      const Lanes pw = p * rule.w[q];
      for (int N = 0; N < NN; ++N) {
        const Lanes pwH = pw * rule.H[q][N];
        for (int i = 0; i < 3; ++i) F[3 * N + i] = F[3 * N + i] + pwH * nrm[i];
        if (load_stiffness)
          for (int M = 0; M < NN; ++M)
            for (int i = 0; i < 3; ++i) kp[N * NN + M][i] = kp[N * NN + M][i] + pwH * c[M][i];
      }
    }
  }
  for (int j = 0; j < n; ++j)  // mirror_upper, then K *= c_u
    for (int i = j + 1; i < n; ++i)
      K[static_cast<std::size_t>(i + n * j)] = K[static_cast<std::size_t>(j + n * i)];
  for (auto& kij : K) kij = kij * c_u;
  for (int k = 0; k < n; ++k)  // bitwise select: R − F where loaded, R elsewhere
    R[k] = select(loaded, R[k] - F[k], R[k]);
  if (load_stiffness)  // K − c_u [k_NM]× where loaded
    for (int N = 0; N < NN; ++N)
      for (int M = 0; M < NN; ++M) {
        const auto& v = kp[N * NN + M];
        const Lanes skew[3][3] = {{zero, -v[2], v[1]}, {v[2], zero, -v[0]}, {-v[1], v[0], zero}};
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            Lanes& kij = K[static_cast<std::size_t>(3 * N + a + n * (3 * M + b))];
            kij = select(loaded, kij - c_u * skew[a][b], kij);
          }
      }
  if (W) *W = energy;
}

}  // namespace para
