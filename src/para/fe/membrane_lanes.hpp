#pragma once
/// The explicit residual of two St Venant–Kirchhoff membrane elements at once, one element in each
/// lane of an SSE2 register (docs/performance.md §4, "Two elements in the two lanes"): per lane
/// the internal force of membrane_internal less the follower pressure of membrane_pressure,
///   R_N = Σ_q w√A (s¹¹H_N,1 + s¹²H_N,2) g₁ + (s²²H_N,2 + s¹²H_N,1) g₂,   n = D(A^αβ) e,  s = w√A n,
///   F_N = Σ_q p w_q H_N (g₁ × g₂)   (the triangle: p (Σ_q w_q H_N) g₁ × g₂, its normal constant),
/// with each lane doing the scalar kernels' IEEE operations in their order (no FMA in the portable
/// build), so each lane's R − F is the scalar R − F bit for bit (tests: JacobianFd's
/// MembraneLanesAreTheScalarKernelsBitForBit). The quadrilateral's load points are its stiffness
/// points, so its pressure takes the base vectors the internal force formed: the same values.
#include <array>
#include <cstring>

#include "para/fe/material.hpp"
#include "para/fe/membrane.hpp"

namespace para {

/// Two doubles, one per element: GCC's vector extension, SSE2's packed double operations.
using Lanes = double __attribute__((vector_size(16)));
using LaneMask = long __attribute__((vector_size(16)));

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
    Lanes w_sqrtA;
  };
  std::array<Point, MembraneRule<NN>::kStiffness> point;
  Lanes lambda_h, mu_h, l2m, two_mu_h;  ///< the laws' λh, μh, λh + 2μh, 2μh (as StVenantKirchhoff forms them)

  static MembraneLanePair of(const MembraneGeometry<NN>& g0, const StVenantKirchhoff& m0,
                             const MembraneGeometry<NN>& g1, const StVenantKirchhoff& m1) {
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
      pt.w_sqrtA = Lanes{s0.w_sqrtA, s1.w_sqrtA};
    }
    p.lambda_h = Lanes{m0.lambda_h(), m1.lambda_h()};
    p.mu_h = Lanes{m0.mu_h(), m1.mu_h()};
    p.l2m = Lanes{m0.lambda_h() + 2 * m0.mu_h(), m1.lambda_h() + 2 * m1.mu_h()};
    p.two_mu_h = Lanes{2 * m0.mu_h(), 2 * m1.mu_h()};
    return p;
  }
};

/// R = internal force − follower pressure of the pair at nodal positions x[N][i] (lane k: element
/// k), the pressure p of each lane applied where `loaded` (as membrane_pressure's caller skips an
/// unloaded face: R itself, not R − 0, which would turn −0 into +0); F the pressure force (valid
/// where loaded). With kEnergy, W = the strain energy Σ_q w√A ½ n·e (membrane_internal's return).
template <int NN, bool kEnergy = false>
[[gnu::always_inline]] inline void membrane_lanes_residual(const MembraneLaneRule<NN>& rule,
                                                           const MembraneLanePair<NN>& pair,
                                                           const std::array<std::array<Lanes, 3>, NN>& x,
                                                           Lanes p, LaneMask loaded,
                                                           std::array<Lanes, 3 * NN>& R,
                                                           std::array<Lanes, 3 * NN>& F, Lanes* W = nullptr) {
  using Rule = MembraneRule<NN>;
  static_assert(NN == 3 || Rule::kLoad == Rule::kStiffness,
                "the quadrilateral's load points are its stiffness points");
  const Lanes zero = {0.0, 0.0};
  Lanes energy = zero;
  R.fill(zero);
  F.fill(zero);
  auto dot = [](const Lanes* a, const Lanes* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  for (int q = 0; q < Rule::kStiffness; ++q) {
    const auto& dH = rule.dH[q];
    const auto& pt = pair.point[q];
    Lanes g1[3] = {zero, zero, zero}, g2[3] = {zero, zero, zero};
    for (int N = 0; N < NN; ++N)
      for (int i = 0; i < 3; ++i) {
        g1[i] = g1[i] + dH(N, 0) * x[N][i];
        g2[i] = g2[i] + dH(N, 1) * x[N][i];
      }
    // Green strain (Voigt, 2γ12) and St Venant–Kirchhoff's D(A^αβ) e (StVenantKirchhoff::evaluate).
    const Lanes e0 = 0.5 * (dot(g1, g1) - pt.A11), e1 = 0.5 * (dot(g2, g2) - pt.A22),
                e2 = dot(g1, g2) - pt.A12;
    const Lanes b2 = pt.b * pt.b, ac = pt.a * pt.c;
    const Lanes D00 = pair.l2m * (pt.a * pt.a), D11 = pair.l2m * (pt.c * pt.c);
    const Lanes D02 = pair.l2m * (pt.a * pt.b), D12 = pair.l2m * (pt.b * pt.c);
    const Lanes D01 = pair.lambda_h * ac + pair.two_mu_h * b2;
    const Lanes D22 = pair.lambda_h * b2 + pair.mu_h * (ac + b2);
    // n = D e in Eigen's order: its first two rows left to right, the last (D₃₂e₂ + D₃₃e₃) + D₃₁e₁.
    const Lanes n0 = D00 * e0 + D01 * e1 + D02 * e2, n1 = D01 * e0 + D11 * e1 + D12 * e2,
                n2 = (D12 * e1 + D22 * e2) + D02 * e0;
    if constexpr (kEnergy) energy = energy + pt.w_sqrtA * (0.5 * (n0 * e0 + n1 * e1 + n2 * e2));
    const Lanes s0 = pt.w_sqrtA * n0, s1 = pt.w_sqrtA * n1, s2 = pt.w_sqrtA * n2;
    for (int N = 0; N < NN; ++N) {
      const Lanes c1 = s0 * dH(N, 0) + s2 * dH(N, 1), c2 = s1 * dH(N, 1) + s2 * dH(N, 0);
      for (int i = 0; i < 3; ++i) R[3 * N + i] = R[3 * N + i] + (c1 * g1[i] + c2 * g2[i]);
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
    R[k] = (Lanes)(((LaneMask)(R[k] - F[k]) & loaded) | ((LaneMask)R[k] & ~loaded));
  if constexpr (kEnergy) *W = energy;
}

}  // namespace para
