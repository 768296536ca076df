#include "para/fe/membrane.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "para/status.hpp"

namespace para {

namespace {

template <int NN>
[[gnu::always_inline]] inline void base_vectors(const Eigen::Matrix<double, NN, 2>& dH,
                                                const std::array<Vec3, NN>& x, Vec3& g1, Vec3& g2) {
  g1.setZero();
  g2.setZero();
  for (int N = 0; N < NN; ++N) {
    g1 += dH(N, 0) * x[N];
    g2 += dH(N, 1) * x[N];
  }
}

/// The law's n and W at e, and its D only when a tangent is wanted (stress() is evaluate()'s n
/// and W bit for bit, so the two paths give one residual).
double respond(const MembraneMaterial& mat, const Mat2& A_contra, const Vec3& e, bool tangent, Vec3& n,
               Mat3& D) {
  return tangent ? mat.evaluate(A_contra, e, n, D) : mat.stress(A_contra, e, n);
}

/// Green strain in Voigt form [γ11, γ22, 2γ12], γ_αβ = ½(g_α·g_β − A_αβ).
Vec3 green_strain(const Mat2& A, const Vec3& g1, const Vec3& g2) {
  return {0.5 * (g1.dot(g1) - A(0, 0)), 0.5 * (g2.dot(g2) - A(1, 1)), g1.dot(g2) - A(0, 1)};
}

}  // namespace

template <int NN>
MembraneGeometry<NN> MembraneGeometry<NN>::make(const std::array<Vec3, NN>& Y, const std::string& where,
                                                double prestretch) {
  if (!(std::isfinite(prestretch) && prestretch > 0))
    throw InputError(where + ": prestretch must be > 0 (got " + std::to_string(prestretch) + ")");
  const double s = prestretch, s2 = prestretch * prestretch;
  MembraneGeometry g;
  double h2 = 0;  // squared longest edge: the scale of the degeneracy test
  for (int a = 0; a < NN; ++a) h2 = std::max(h2, (Y[(a + 1) % NN] - Y[a]).squaredNorm());
  const double tol = 1e-10 * h2;
  auto check = [&](double sqrtA, const char* at) {
    if (!(sqrtA > tol)) throw InputError(where + ": degenerate membrane element (zero area at " + at + ")");
  };
  VecN H;
  MatN2 dH;
  Vec3 G1, G2;
  for (int q = 0; q < Rule::kStiffness; ++q) {
    const auto& pt = Rule::stiffness_points[q];
    Rule::shape(pt[0], pt[1], H, dH);
    base_vectors<NN>(dH, Y, G1, G2);
    Mat2 A;
    A << G1.dot(G1), G1.dot(G2), G1.dot(G2), G2.dot(G2);
    const double sqrtA = G1.cross(G2).norm();
    check(sqrtA, "a quadrature point");
    const Mat2 A0 = A / s2;  // the stress-free metric
    g.stiffness[q] = {dH, Vec3(G1 / s), Vec3(G2 / s), A0, A0.inverse(), pt[2] * sqrtA / s2};
  }
  for (int q = 0; q < Rule::kLoad; ++q) {
    const auto& pt = Rule::load_points[q];
    Rule::shape(pt[0], pt[1], H, dH);
    base_vectors<NN>(dH, Y, G1, G2);
    const double sqrtA = G1.cross(G2).norm();
    check(sqrtA, "a quadrature point");
    g.load[q] = {H, dH, pt[2], pt[2] * sqrtA / s2};
    if constexpr (NN == 3) g.load_weight += pt[2] * H;  // only the triangle's g₁ × g₂ is constant
    g.area += pt[2] * sqrtA / s2;
  }
  if constexpr (NN == 4) {
    // A bow-tie or re-entrant quadrilateral has a corner where the surface normal flips.
    const Vec3 n0 = (Y[1] - Y[0]).cross(Y[3] - Y[0]);
    for (int a = 0; a < 4; ++a) {
      const Vec3 na = (Y[(a + 1) % 4] - Y[a]).cross(Y[(a + 3) % 4] - Y[a]);
      if (!(na.norm() > tol) || !(na.dot(n0) > 0))
        throw InputError(where + ": degenerate or inverted quadrilateral (corner " + std::to_string(a) + ")");
    }
  }
  return g;
}

/// δe = B w, δγ_αβ = sym(g_α·δg_β(w)) in Voigt form, for base vectors (a1, a2) (g_α for B; v,α
/// for B_v = ∂(B v)/∂x).
template <int NN, typename Dh>
void strain_variation(const Dh& dH, const Vec3& a1, const Vec3& a2, Eigen::Matrix<double, 3, 3 * NN>& B) {
  for (int N = 0; N < NN; ++N) {
    B.template block<1, 3>(0, 3 * N) = dH(N, 0) * a1.transpose();
    B.template block<1, 3>(1, 3 * N) = dH(N, 1) * a2.transpose();
    B.template block<1, 3>(2, 3 * N) = (dH(N, 0) * a2 + dH(N, 1) * a1).transpose();
  }
}

/// R_N += (s^11 H_N,1 + s^12 H_N,2) a_1 + (s^22 H_N,2 + s^12 H_N,1) a_2 for s = w n: the product
/// Bᵀ s of strain_variation's B(a_1, a_2) without forming B (18 operations a node instead of 42).
template <int NN, typename Dh>
[[gnu::always_inline]] inline void add_internal_force(const Dh& dH, const Vec3& a1, const Vec3& a2,
                                                      const Vec3& s, MembraneVec<NN>& R) {
  for (int N = 0; N < NN; ++N) {
    const double c1 = s[0] * dH(N, 0) + s[2] * dH(N, 1), c2 = s[1] * dH(N, 1) + s[2] * dH(N, 0);
    R.template segment<3>(3 * N) += c1 * a1 + c2 * a2;
  }
}

/// K += w (L R) for L (3NN × 3) and R (3 × 3NN): the full product, for the Kelvin–Voigt element
/// (its Ku with the rate term and the discrete gradient's B_mᵀ dn B_b are not symmetric; its Kv
/// is, but shares the loop). The quadrilateral's 12 × 3 · 3 × 12
/// product is coefficient-based (GEMM's packing costs more than its 432 multiply–adds); the
/// triangle's is GEMM.
template <int NN>
void add_scaled_product(const Eigen::Matrix<double, 3 * NN, 3>& L, const Eigen::Matrix<double, 3, 3 * NN>& R,
                        double w, MembraneMat<NN>& K) {
  if constexpr (NN == 4)
    K.noalias() += w * L.lazyProduct(R);
  else
    K.noalias() += w * (L * R);
}

/// The upper triangle of K += w Bᵀ D B for a symmetric D (BtD = Bᵀ D): 78 of the 144 (quad4) or
/// 45 of the 81 (tri3) coefficients, each the same 3-term sum as the full product's; the lower
/// triangle is mirrored once per element (mirror_upper). Every law's D is symmetric (the Hessian
/// of its energy; tested), so the tangent is exactly symmetric instead of up to round-off.
template <int NN>
void add_symmetric_product(const Eigen::Matrix<double, 3 * NN, 3>& BtD,
                           const Eigen::Matrix<double, 3, 3 * NN>& B, double w, MembraneMat<NN>& K) {
  K.template triangularView<Eigen::Upper>() += w * BtD.lazyProduct(B);
}

/// K's strictly lower triangle from its upper one.
template <int NN>
void mirror_upper(MembraneMat<NN>& K) {
  for (int j = 0; j < 3 * NN; ++j)
    for (int i = j + 1; i < 3 * NN; ++i) K(i, j) = K(j, i);
}

/// K_NM += w n^αβ H_N,α H_M,β I₃: the geometric stiffness of the stress resultant n (with
/// `upper_only`, the blocks N ≤ M only: the upper triangle with add_symmetric_product).
template <int NN, typename Dh>
void add_geometric_stiffness(const Dh& dH, const Vec3& n, double w, MembraneMat<NN>& K,
                             bool upper_only = false) {
  for (int N = 0; N < NN; ++N)
    for (int M = upper_only ? N : 0; M < NN; ++M) {
      const double s = n[0] * dH(N, 0) * dH(M, 0) + n[1] * dH(N, 1) * dH(M, 1) +
                       n[2] * (dH(N, 0) * dH(M, 1) + dH(N, 1) * dH(M, 0));
      K.template block<3, 3>(3 * N, 3 * M).diagonal().array() += w * s;
    }
}

template <int NN>
double membrane_internal(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                         const std::array<Vec3, NN>& x, MembraneVec<NN>& R, MembraneMat<NN>* K) {
  R.setZero();
  if (K) K->setZero();
  double energy = 0;
  Eigen::Matrix<double, 3, 3 * NN> B;
  Vec3 g1, g2, e, n;
  Mat3 D;
  for (const auto& p : g.stiffness) {
    base_vectors<NN>(p.dH, x, g1, g2);
    // Green strain against the stored reference metric A_αβ.
    e = green_strain(p.A, g1, g2);
    energy += p.w_sqrtA * respond(mat, p.A_contra, e, K != nullptr, n, D);
    add_internal_force<NN>(p.dH, g1, g2, p.w_sqrtA * n, R);
    if (K) {
      strain_variation<NN>(p.dH, g1, g2, B);
      assert(D == D.transpose() && "MembraneMaterial::evaluate: D must be symmetric");
      const Eigen::Matrix<double, 3 * NN, 3> BtD = B.transpose() * D;
      add_symmetric_product<NN>(BtD, B, p.w_sqrtA, *K);
      add_geometric_stiffness<NN>(p.dH, n, p.w_sqrtA, *K, /*upper_only=*/true);
    }
  }
  if (K) mirror_upper<NN>(*K);
  return energy;
}

template <int NN>
double membrane_internal_damped(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                                const std::array<Vec3, NN>& x, const MembraneVec<NN>& v, double lambda,
                                MembraneVec<NN>& R, MembraneVec<NN>& R_damp, MembraneMat<NN>* Ku,
                                MembraneMat<NN>* Kv, bool rate_term) {
  R.setZero();
  R_damp.setZero();
  if (Ku) Ku->setZero();
  if (Kv) Kv->setZero();
  double energy = 0;
  Eigen::Matrix<double, 3, 3 * NN> B, Bv;
  Vec3 g1, g2, h1, h2, e, n, n_el;
  Mat3 D;
  for (const auto& p : g.stiffness) {
    base_vectors<NN>(p.dH, x, g1, g2);
    h1.setZero();
    h2.setZero();
    for (int N = 0; N < NN; ++N) {
      h1 += p.dH(N, 0) * v.template segment<3>(3 * N);  // v_,α
      h2 += p.dH(N, 1) * v.template segment<3>(3 * N);
    }
    e = green_strain(p.A, g1, g2);
    const Vec3 e_rate(g1.dot(h1), g2.dot(h2), g1.dot(h2) + g2.dot(h1));  // ė = B v
    energy += p.w_sqrtA * mat.stress(p.A_contra, e, n_el);
    respond(mat, p.A_contra, e + lambda * e_rate, Ku || Kv, n, D);
    add_internal_force<NN>(p.dH, g1, g2, p.w_sqrtA * n, R);
    add_internal_force<NN>(p.dH, g1, g2, p.w_sqrtA * (n - n_el), R_damp);
    if (Ku || Kv) {
      strain_variation<NN>(p.dH, g1, g2, B);
      strain_variation<NN>(p.dH, h1, h2, Bv);
      const Eigen::Matrix<double, 3 * NN, 3> BtD = B.transpose() * D;
      if (Kv) add_scaled_product<NN>(BtD, B, p.w_sqrtA * lambda, *Kv);
      if (Ku) {
        if (rate_term)
          add_scaled_product<NN>(BtD, B + lambda * Bv, p.w_sqrtA, *Ku);
        else
          add_scaled_product<NN>(BtD, B, p.w_sqrtA, *Ku);
        add_geometric_stiffness<NN>(p.dH, n, p.w_sqrtA, *Ku);
      }
    }
  }
  return energy;
}

template <int NN>
double membrane_energy(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                       const std::array<Vec3, NN>& x) {
  double energy = 0;
  Vec3 g1, g2, e, n;
  for (const auto& p : g.stiffness) {
    base_vectors<NN>(p.dH, x, g1, g2);
    e = green_strain(p.A, g1, g2);
    energy += p.w_sqrtA * mat.stress(p.A_contra, e, n);
  }
  return energy;
}

template <int NN>
double membrane_max_green_strain(const MembraneGeometry<NN>& g, const std::array<Vec3, NN>& x) {
  double emax = -std::numeric_limits<double>::infinity();
  Vec3 g1, g2;
  for (const auto& p : g.stiffness) {
    base_vectors<NN>(p.dH, x, g1, g2);
    const Mat2& A = p.A;
    Mat2 gam;
    gam << 0.5 * (g1.dot(g1) - A(0, 0)), 0.5 * (g1.dot(g2) - A(0, 1)), 0.5 * (g1.dot(g2) - A(0, 1)),
        0.5 * (g2.dot(g2) - A(1, 1));
    const Mat2 mixed = p.A_contra * gam;  // γ^α_β: its eigenvalues are the principal strains
    const double tr = mixed.trace(), det = mixed.determinant();
    const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
    emax = std::max(emax, 0.5 * tr + disc);
  }
  return emax;
}

template <int NN>
std::array<Mat3, MembraneRule<NN>::kStiffness> membrane_stress(const MembraneGeometry<NN>& g,
                                                               const MembraneMaterial& mat,
                                                               const std::array<Vec3, NN>& x) {
  std::array<Mat3, MembraneRule<NN>::kStiffness> S;
  Vec3 g1, g2, e, n;
  for (int q = 0; q < MembraneRule<NN>::kStiffness; ++q) {
    const auto& p = g.stiffness[q];
    base_vectors<NN>(p.dH, x, g1, g2);
    e = green_strain(p.A, g1, g2);
    mat.stress(p.A_contra, e, n);
    S[q] = n[0] * p.G1 * p.G1.transpose() + n[1] * p.G2 * p.G2.transpose() +
           n[2] * (p.G1 * p.G2.transpose() + p.G2 * p.G1.transpose());
  }
  return S;
}

namespace {

/// Principal values (descending) and unit directions of a symmetric tensor T lying in the plane
/// spanned by t1, t2 (a tensor of the form Σ c_ij t_i ⊗ t_j).
void plane_principal(const Mat3& T, const Vec3& t1, const Vec3& t2, double value[2], Vec3 direction[2]) {
  const Vec3 e1 = t1.normalized();
  const Vec3 e2 = (t2 - t2.dot(e1) * e1).normalized();
  Mat2 T2;
  T2 << e1.dot(T * e1), e1.dot(T * e2), e2.dot(T * e1), e2.dot(T * e2);
  const Eigen::SelfAdjointEigenSolver<Mat2> eig(T2);  // ascending eigenvalues
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d c = eig.eigenvectors().col(1 - k);
    value[k] = eig.eigenvalues()[1 - k];
    direction[k] = (c[0] * e1 + c[1] * e2).normalized();
  }
}

}  // namespace

template <int NN>
MembraneStressState membrane_stress_state(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                                          const std::array<Vec3, NN>& x) {
  MembraneStressState out;
  Mat3 sigma = Mat3::Zero(), green = Mat3::Zero();
  Vec3 g1, g2, e, n, mean_g1 = Vec3::Zero(), mean_g2 = Vec3::Zero(), mean_G1 = Vec3::Zero(),
                     mean_G2 = Vec3::Zero();
  double area = 0, ref_area = 0, state_area[3] = {0, 0, 0};
  bool has_state = true;
  for (const auto& p : g.stiffness) {
    base_vectors<NN>(p.dH, x, g1, g2);
    e = green_strain(p.A, g1, g2);
    mat.stress(p.A_contra, e, n);
    const double w = p.w_sqrtA;  // w_q √A
    const int st = mat.state_code(p.A_contra, e);
    if (st >= 0 && st < 3)
      state_area[st] += w;
    else
      has_state = false;
    sigma += w * (n[0] * g1 * g1.transpose() + n[1] * g2 * g2.transpose() +
                  n[2] * (g1 * g2.transpose() + g2 * g1.transpose()));
    // γ_αβ G^α ⊗ G^β with G^α = A^αβ G_β; e[2] = 2γ12.
    const Vec3 H1 = p.A_contra(0, 0) * p.G1 + p.A_contra(0, 1) * p.G2;
    const Vec3 H2 = p.A_contra(1, 0) * p.G1 + p.A_contra(1, 1) * p.G2;
    green += w * (e[0] * H1 * H1.transpose() + e[1] * H2 * H2.transpose() +
                  0.5 * e[2] * (H1 * H2.transpose() + H2 * H1.transpose()));
    area += w * g1.cross(g2).norm() / p.G1.cross(p.G2).norm();  // w_q √a
    ref_area += w;
    mean_g1 += g1, mean_g2 += g2, mean_G1 += p.G1, mean_G2 += p.G2;
  }
  out.current_area = area;
  if (has_state) {
    out.law_state = 0;
    for (int k = 1; k < 3; ++k)
      if (state_area[k] >= state_area[out.law_state]) out.law_state = k;
  }
  if (area > 0) plane_principal(sigma / area, mean_g1, mean_g2, out.stress, out.stress_direction);
  plane_principal(green / ref_area, mean_G1, mean_G2, out.strain, out.strain_direction);
  return out;
}

template <int NN>
Eigen::Matrix<double, NN, NN> membrane_mass(const MembraneGeometry<NN>& g, double rho_h) {
  Eigen::Matrix<double, NN, NN> m = Eigen::Matrix<double, NN, NN>::Zero();
  // s (H_N H_M), not (s H_N) H_M: exactly symmetric, as PatternMatrix::multiply_symmetric needs.
  for (const auto& p : g.load) {
    const double s = rho_h * p.w_sqrtA;
    for (int N = 0; N < NN; ++N)
      for (int M = 0; M < NN; ++M) m(N, M) += s * (p.H[N] * p.H[M]);
  }
  return m;
}

template <int NN>
void membrane_pressure(const MembraneGeometry<NN>& g, double pressure, const std::array<Vec3, NN>& x,
                       MembraneVec<NN>& F, MembraneMat<NN>* Kp) {
  if constexpr (NN == 3) {
    // Linear shape functions: g₁, g₂ and so g₁ × g₂ are constant, F_N = p (Σ_q w_q H_N) g₁ × g₂ and
    // ∂F_N/∂x_M = p (Σ_q w_q H_N) [H_M,2 g₁ − H_M,1 g₂]×.
    Vec3 g1, g2;
    const auto& dH = g.load[0].dH;
    base_vectors<NN>(dH, x, g1, g2);
    const Vec3 nrm = g1.cross(g2);
    for (int N = 0; N < NN; ++N) F.template segment<3>(3 * N) = (pressure * g.load_weight[N]) * nrm;
    if (Kp)
      for (int M = 0; M < NN; ++M) {
        const Vec3 c = dH(M, 1) * g1 - dH(M, 0) * g2;
        for (int N = 0; N < NN; ++N)
          Kp->template block<3, 3>(3 * N, 3 * M) = skew((pressure * g.load_weight[N]) * c);
      }
  } else {
    F.setZero();
    // ∂F_N/∂x_M = Σ_q p w_q H_N [H_M,2 g_1 − H_M,1 g_2]× = [k_NM]×: the skew vectors k_NM are summed
    // over the points, and each block written once.
    std::array<Vec3, NN * NN> k;
    if (Kp) k.fill(Vec3::Zero());
    Vec3 g1, g2;
    for (const auto& p : g.load) {
      base_vectors<NN>(p.dH, x, g1, g2);
      const Vec3 nrm = g1.cross(g2);
      const double pw = pressure * p.w;
      for (int N = 0; N < NN; ++N) F.template segment<3>(3 * N) += (pw * p.H[N]) * nrm;
      if (Kp) {
        std::array<Vec3, NN> c;  // H_M,2 g_1 − H_M,1 g_2
        for (int M = 0; M < NN; ++M) c[M] = p.dH(M, 1) * g1 - p.dH(M, 0) * g2;
        for (int N = 0; N < NN; ++N) {
          const double pwH = pw * p.H[N];
          for (int M = 0; M < NN; ++M) k[N * NN + M] += pwH * c[M];
        }
      }
    }
    if (Kp)
      for (int N = 0; N < NN; ++N)
        for (int M = 0; M < NN; ++M) Kp->template block<3, 3>(3 * N, 3 * M) = skew(k[N * NN + M]);
  }
}

namespace {

/// The points s ∈ (0, 1) where the law's state (MembraneMaterial::state_code) changes along
/// e(s) = e_a + s Δe: 16 samples, each change bisected to 1e-13 (a change and its return within
/// one sample interval is not seen; the discrete gradient's correction keeps it exact anyway).
int state_breaks(const MembraneMaterial& mat, const Mat2& Ac, const Vec3& ea, const Vec3& de,
                 std::array<double, 16>& breaks) {
  constexpr int kSamples = 16;
  int n = 0, prev = mat.state_code(Ac, ea);
  if (prev < 0) return 0;
  for (int k = 1; k <= kSamples; ++k) {
    const double s1 = static_cast<double>(k) / kSamples;
    const int st = mat.state_code(Ac, ea + s1 * de);
    if (st != prev) {
      double lo = s1 - 1.0 / kSamples, hi = s1;
      while (hi - lo > 1e-13) {
        const double mid = 0.5 * (lo + hi);
        (mat.state_code(Ac, ea + mid * de) == prev ? lo : hi) = mid;
      }
      breaks[static_cast<std::size_t>(n++)] = 0.5 * (lo + hi);
      prev = st;
    }
  }
  return n;
}

/// Five-point Gauss–Legendre of ∫ n ds and ∫ s D ds over [s0, s1] of e(s) = e_a + s Δe.
void gauss5(const MembraneMaterial& mat, const Mat2& Ac, const Vec3& ea, const Vec3& de, double s0, double s1,
            Vec3& n_int, Mat3& sD_int) {
  static const double r1 = std::sqrt(5.0 - 2.0 * std::sqrt(10.0 / 7.0)) / 3.0;
  static const double r2 = std::sqrt(5.0 + 2.0 * std::sqrt(10.0 / 7.0)) / 3.0;
  static const double w1 = (322.0 + 13.0 * std::sqrt(70.0)) / 900.0,
                      w2 = (322.0 - 13.0 * std::sqrt(70.0)) / 900.0;
  const double xs[5] = {-r2, -r1, 0.0, r1, r2}, ws[5] = {w2, w1, 128.0 / 225.0, w1, w2};
  const double mid = 0.5 * (s0 + s1), half = 0.5 * (s1 - s0);
  n_int.setZero();
  sD_int.setZero();
  Vec3 n;
  Mat3 D;
  for (int q = 0; q < 5; ++q) {
    const double s = mid + half * xs[q];
    mat.evaluate(Ac, ea + s * de, n, D);
    n_int += (half * ws[q]) * n;
    sD_int += (half * ws[q] * s) * D;
  }
}

/// Adds ∫ n ds and ∫ s D ds over [s0, s1] (one state: n smooth) to n_avg, J_avg: Gauss on halves
/// until the work ∫ n·Δe ds of the halves matches the whole's to `tol` (J; halved per level,
/// depth ≤ 6: near e = 0 the wrinkled stress turns with the principal direction).
void average_stress(const MembraneMaterial& mat, const Mat2& Ac, const Vec3& ea, const Vec3& de, double s0,
                    double s1, double tol, Vec3& n_avg, Mat3& J_avg, int depth = 0) {
  Vec3 n_whole, n_left, n_right;
  Mat3 J_whole, J_left, J_right;
  gauss5(mat, Ac, ea, de, s0, s1, n_whole, J_whole);
  const double sm = 0.5 * (s0 + s1);
  gauss5(mat, Ac, ea, de, s0, sm, n_left, J_left);
  gauss5(mat, Ac, ea, de, sm, s1, n_right, J_right);
  if (depth >= 6 || std::abs((n_left + n_right - n_whole).dot(de)) <= tol) {
    n_avg += n_left + n_right;
    J_avg += J_left + J_right;
    return;
  }
  average_stress(mat, Ac, ea, de, s0, sm, 0.5 * tol, n_avg, J_avg, depth + 1);
  average_stress(mat, Ac, ea, de, sm, s1, 0.5 * tol, n_avg, J_avg, depth + 1);
}

}  // namespace

template <int NN>
double membrane_discrete_gradient(const MembraneGeometry<NN>& g, const MembraneMaterial& mat,
                                  const std::array<Vec3, NN>& xa, const std::array<Vec3, NN>& xb,
                                  MembraneVec<NN>& R, MembraneMat<NN>* K, double dissipation) {
  R.setZero();
  if (K) K->setZero();
  std::array<Vec3, NN> xm;
  for (int N = 0; N < NN; ++N) xm[N] = 0.5 * (xa[N] + xb[N]);
  double energy_change = 0;
  Eigen::Matrix<double, 3, 3 * NN> Bm, Bb;
  Vec3 a1, a2, b1, b2, m1, m2, na, nb, nq;
  Mat3 Da, Db, Dq;
  std::array<double, 16> breaks;
  for (const auto& p : g.stiffness) {
    base_vectors<NN>(p.dH, xa, a1, a2);
    base_vectors<NN>(p.dH, xb, b1, b2);
    base_vectors<NN>(p.dH, xm, m1, m2);
    const Vec3 ea = green_strain(p.A, a1, a2), eb = green_strain(p.A, b1, b2);
    const Vec3 de = eb - ea;
    // D at the ends and at the midpoint only for the tangent.
    const double Wa = respond(mat, p.A_contra, ea, K != nullptr, na, Da);
    const double Wb = respond(mat, p.A_contra, eb, K != nullptr, nb, Db);
    energy_change += p.w_sqrtA * (Wb - Wa);
    // The stress averaged along the strain segment (the averaged-vector-field discrete gradient,
    // Quispel & McLaren 2008), n_avg = ∫₀¹ n(e_a + s Δe) ds, whose work on Δe is W_b − W_a, and
    // ∂n_avg/∂e_b = ∫₀¹ s D ds. Where W is one quadratic form between the ends n is linear in s:
    // n(ē) and ½ D(ē), exact (St Venant–Kirchhoff: Simo–Tarnow). Elsewhere Gauss on each piece
    // between the law's state changes: exact on taut and slack pieces (n linear), adaptive to
    // 1e-9 of the work on wrinkled ones (n smooth there, curved where E1 → 0). An average of
    // admissible stresses, n_avg is admissible (never compressive for the tension-field law), and
    // the remainder below makes the balance exact. Gonzalez's n(ē) + c Δe, with
    // c = (W_b − W_a − n(ē)·Δe)/|Δe|² of the order of the tangent's jump, is not admissible, and
    // Newton cycled on it where a step's strains crossed the taut/wrinkled boundary (the cross).
    Vec3 n_avg = Vec3::Zero();
    Mat3 J_avg = Mat3::Zero();
    const bool quadratic = mat.quadratic_between(p.A_contra, ea, eb);
    if (quadratic) {
      respond(mat, p.A_contra, ea + 0.5 * de, K != nullptr, n_avg, Dq);
      if (K) J_avg = 0.5 * Dq;
    } else {
      const int n_breaks = state_breaks(mat, p.A_contra, ea, de, breaks);
      const double work_scale = std::abs(na.dot(de)) + std::abs(nb.dot(de)) + std::abs(Wa) + std::abs(Wb);
      double s0 = 0;
      for (int piece = 0; piece <= n_breaks; ++piece) {
        const double s1 = piece < n_breaks ? breaks[static_cast<std::size_t>(piece)] : 1.0;
        average_stress(mat, p.A_contra, ea, de, s0, s1, 1e-9 * work_scale * (s1 - s0), n_avg, J_avg);
        s0 = s1;
      }
    }
    // The quadrature's remainder, c Δe with c = (W_b − W_a − n_avg·Δe)/|Δe|², makes the balance
    // exact; c is of the quadrature's size (left out where |Δe| < 1e-4 |e|, ≈ ε^¼, as round-off).
    const double de2 = de.squaredNorm();
    const bool correct = !quadratic && de2 > 1e-8 * std::max({ea.squaredNorm(), eb.squaredNorm(), 1e-30});
    const double c = correct ? (Wb - Wa - n_avg.dot(de)) / de2 : 0.0;
    // The energy-decaying variant's stress α (n_b − n_a) (docs/energy-momentum.md §7).
    const Vec3 n_alg = n_avg + c * de + dissipation * (nb - na);
    add_internal_force<NN>(p.dH, m1, m2, p.w_sqrtA * n_alg, R);
    if (K) {
      strain_variation<NN>(p.dH, m1, m2, Bm);
      // ∂R/∂x_b = ∫ [B_mᵀ (J_avg + α D_b) B_b + ½ G(n_alg)] √A dξ (the state changes' motion with
      // e_b does not enter: n is continuous across them).
      Mat3 dn = J_avg + dissipation * Db;
      if (correct) {  // ∂c/∂e_b = (n_b − n_avg − J_avgᵀ Δe − 2 c Δe)/|Δe|²
        const Vec3 dc = (nb - n_avg - J_avg.transpose() * de - 2 * c * de) / de2;
        dn += de * dc.transpose();
        dn.diagonal().array() += c;
      }
      strain_variation<NN>(p.dH, b1, b2, Bb);
      const Eigen::Matrix<double, 3 * NN, 3> BmtDn = Bm.transpose() * dn;
      add_scaled_product<NN>(BmtDn, Bb, p.w_sqrtA, *K);
      add_geometric_stiffness<NN>(p.dH, n_alg, 0.5 * p.w_sqrtA, *K);
    }
  }
  return energy_change;
}

#define PARA_INSTANTIATE_MEMBRANE(NN)                                                                       \
  template struct MembraneGeometry<NN>;                                                                     \
  template double membrane_internal<NN>(const MembraneGeometry<NN>&, const MembraneMaterial&,               \
                                        const std::array<Vec3, NN>&, MembraneVec<NN>&, MembraneMat<NN>*);   \
  template double membrane_internal_damped<NN>(const MembraneGeometry<NN>&, const MembraneMaterial&,        \
                                               const std::array<Vec3, NN>&, const MembraneVec<NN>&, double, \
                                               MembraneVec<NN>&, MembraneVec<NN>&, MembraneMat<NN>*,        \
                                               MembraneMat<NN>*, bool);                                     \
  template double membrane_energy<NN>(const MembraneGeometry<NN>&, const MembraneMaterial&,                 \
                                      const std::array<Vec3, NN>&);                                         \
  template double membrane_discrete_gradient<NN>(const MembraneGeometry<NN>&, const MembraneMaterial&,      \
                                                 const std::array<Vec3, NN>&, const std::array<Vec3, NN>&,  \
                                                 MembraneVec<NN>&, MembraneMat<NN>*, double);               \
  template double membrane_max_green_strain<NN>(const MembraneGeometry<NN>&, const std::array<Vec3, NN>&);  \
  template std::array<Mat3, MembraneRule<NN>::kStiffness> membrane_stress<NN>(                              \
      const MembraneGeometry<NN>&, const MembraneMaterial&, const std::array<Vec3, NN>&);                   \
  template MembraneStressState membrane_stress_state<NN>(                                                   \
      const MembraneGeometry<NN>&, const MembraneMaterial&, const std::array<Vec3, NN>&);                   \
  template Eigen::Matrix<double, NN, NN> membrane_mass<NN>(const MembraneGeometry<NN>&, double);            \
  template void membrane_pressure<NN>(const MembraneGeometry<NN>&, double, const std::array<Vec3, NN>&,     \
                                      MembraneVec<NN>&, MembraneMat<NN>*);

PARA_INSTANTIATE_MEMBRANE(3)
PARA_INSTANTIATE_MEMBRANE(4)

}  // namespace para
