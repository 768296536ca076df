#pragma once
/// The flop bound of an explicit step's element work: the floating-point operations its kernels
/// perform as written, over this machine's scalar peak (docs/performance.md §4).
///
/// Counted from the source as written (src/para/fe/membrane.cpp, material.cpp, cable.hpp),
/// residual only (no tangent), in the portable build (no FMA: a multiply and an add are two
/// operations; with PARA_NATIVE they fuse), with NN the element's nodes:
///   membrane internal force, per stiffness point: base vectors g_α = Σ H_N,α x_N 12 NN; Green
///   strain 20; St Venant–Kirchhoff's D from its six distinct entries 20, n = D e 15, ½ n·e 6;
///   the energy 2; s = w n 3; R_N += (s¹¹H_N,1 + s¹²H_N,2) g₁ + (s²²H_N,2 + s¹²H_N,1) g₂ 18 NN
///   (add_internal_force)  → 30 NN + 66;
///   follower pressure, per load point: base vectors 12 NN; g₁ × g₂ 9; p w 1; F_N += (p w H_N) n
///   7 NN  → 19 NN + 10; the triangle's g₁ × g₂ is constant, one evaluation: base vectors 12 NN,
///   g₁ × g₂ 9, F_N = (p Σ_q w_q H_N) n 4 NN  → 16 NN + 9;
///   a taut cable: d, |d|², L0², ε, S, Π, ∂Π/∂L0, f = (S/L0) d  → 28 (12 when slack).
/// tri3: 1 stiffness point and the constant normal, 156 + 57 = 213; quad4: 4 and 4 points,
/// 744 + 344 = 1 088. (Before the residual path without B, the closed-form D and the triangle's
/// one normal: 54 NN + 106 a stiffness point, 19 NN + 10 a triangle's load point; tri3 469,
/// quad4 1 632.)
#include <cstddef>

namespace para::bench {

constexpr double membrane_internal_flops(int nodes, int points) {
  return points * (30.0 * nodes + 66);
}
constexpr double membrane_pressure_flops(int nodes, int points) {
  return points * (19.0 * nodes + 10);
}
constexpr double constant_normal_pressure_flops(int nodes) {
  return 16.0 * nodes + 9;
}
constexpr double kTri3Flops = membrane_internal_flops(3, 1) + constant_normal_pressure_flops(3);
constexpr double kQuad4Flops = membrane_internal_flops(4, 4) + membrane_pressure_flops(4, 4);
constexpr double kTautCableFlops = 28;
static_assert(kTri3Flops == 213 && kQuad4Flops == 1088);

/// The element kernels' operations of one residual pass over a scene of these elements (every
/// cable taut: the upper bound).
constexpr double explicit_kernel_flops(std::size_t tri3, std::size_t quad4, std::size_t cables) {
  return static_cast<double>(tri3) * kTri3Flops + static_cast<double>(quad4) * kQuad4Flops +
         static_cast<double>(cables) * kTautCableFlops;
}

/// This machine's scalar double-precision peak (flop/s of thread CPU time, as the benchmarks
/// count theirs), measured once per process: fourteen independent chains x ← x·m + c (a multiply
/// and an add each), each kept in its own register by an empty asm so that the compiler neither
/// packs them into SIMD nor shortens the loop (8 chains reach 9.6 GFLOP/s here, 14 chains 14.2:
/// about four operations a cycle, two multiply and two add pipes). The best of 5.
double scalar_peak_flops();

}  // namespace para::bench
