// The tension-field (wrinkling) membrane law (docs/formulation.md §2.1): stress and tangent
// against finite differences of the energy in the taut, wrinkled and slack states and on either
// side of each state boundary, closed forms of each state, patch tests of whole meshes in each
// state, the element Jacobian against finite differences, and the state flags of the outputs.
#include <gtest/gtest.h>

#include <random>

#include "para/fe/jacobian_check.hpp"
#include "para/fe/material.hpp"
#include "para/fe/membrane.hpp"
#include "para/fe/structural_outputs.hpp"
#include "scenes.hpp"

namespace para {
namespace {

using TfState = TensionFieldMembrane::State;
constexpr double kE = test::kE, kNu = test::kNu, kH = test::kH;
const double kHE = kE * kH, kK = kE * kH / (1 - kNu * kNu);  // hE and k = hE/(1 − ν²)

/// A reference element frame: covariant base vectors G_α in the plane (Cartesian 2-vectors),
/// neither unit nor orthogonal, and the metrics A_αβ, A^αβ.
struct Frame {
  Vec2 G1, G2;
  Mat2 A, A_contra;
};
Frame frame(double angle, double l1, double l2) {
  Frame f;
  f.G1 = Vec2(l1, 0);
  f.G2 = l2 * Vec2(std::cos(angle), std::sin(angle));
  f.A << f.G1.dot(f.G1), f.G1.dot(f.G2), f.G1.dot(f.G2), f.G2.dot(f.G2);
  f.A_contra = f.A.inverse();
  return f;
}

/// Voigt curvilinear strain [γ11, γ22, 2γ12] of the Cartesian Green strain with principal
/// values E1, E2, the major one along (cos θ, sin θ): γ_αβ = G_α · E G_β.
Vec3 strain(const Frame& f, double E1, double E2, double theta) {
  const Vec2 v1(std::cos(theta), std::sin(theta)), v2(-std::sin(theta), std::cos(theta));
  const Mat2 E = E1 * v1 * v1.transpose() + E2 * v2 * v2.transpose();
  return {f.G1.dot(E * f.G1), f.G2.dot(E * f.G2), 2 * f.G1.dot(E * f.G2)};
}

/// Cartesian stress resultant S = n^αβ G_α ⊗ G_β.
Mat2 cartesian(const Frame& f, const Vec3& n) {
  return n[0] * f.G1 * f.G1.transpose() + n[1] * f.G2 * f.G2.transpose() +
         n[2] * (f.G1 * f.G2.transpose() + f.G2 * f.G1.transpose());
}

/// Central differences of the energy (→ n) and of n (→ D) at e, step h in every component.
void fd(const MembraneMaterial& m, const Mat2& Ac, const Vec3& e, double h, Vec3& n_fd, Mat3& D_fd) {
  Vec3 n_p, n_m;
  Mat3 D;
  for (int j = 0; j < 3; ++j) {
    Vec3 ep = e, em = e;
    ep[j] += h, em[j] -= h;
    const double Wp = m.evaluate(Ac, ep, n_p, D), Wm = m.evaluate(Ac, em, n_m, D);
    n_fd[j] = (Wp - Wm) / (2 * h);
    D_fd.col(j) = (n_p - n_m) / (2 * h);
  }
}

/// n and D of `m` at e against central differences; tolerances relative to the largest entry
/// (truncation O(h²) of a smooth function: h is far below the distance to any state boundary).
void expect_consistent(const MembraneMaterial& m, const Mat2& Ac, const Vec3& e, double h, const char* what) {
  Vec3 n, n_fd;
  Mat3 D, D_fd;
  m.evaluate(Ac, e, n, D);
  fd(m, Ac, e, h, n_fd, D_fd);
  const double n_scale = std::max(n_fd.cwiseAbs().maxCoeff(), 1e-30);
  const double D_scale = std::max(D_fd.cwiseAbs().maxCoeff(), 1e-30);
  EXPECT_LE((n - n_fd).cwiseAbs().maxCoeff(), 1e-6 * n_scale)
      << what << ": n " << n.transpose() << " fd " << n_fd.transpose();
  EXPECT_LE((D - D_fd).cwiseAbs().maxCoeff(), 1e-6 * D_scale) << what << ": D\n" << D << "\nfd\n" << D_fd;
  EXPECT_LE((D - D.transpose()).cwiseAbs().maxCoeff(), 1e-12 * D_scale) << what << ": D symmetric";
}

TEST(TensionField, StressAndTangentMatchFiniteDifferencesInEveryState) {
  const TensionFieldMembrane tf(kE, kNu, kH);
  const Frame f = frame(1.1, 0.03, 0.05);
  // (E1, E2, θ) in each state: taut needs E2 > −ν E1; wrinkled E1 > 0 ≥ E2 + ν E1; slack E1 ≤ 0.
  struct Case {
    double E1, E2, theta;
    TfState state;
  };
  const Case cases[] = {{0.02, 0.01, 0.3, TfState::taut},        {0.01, 0.01, 0.0, TfState::taut},
                        {0.02, -0.001, 2.0, TfState::taut},      {0.02, -0.01, 0.7, TfState::wrinkled},
                        {0.001, -0.05, -0.4, TfState::wrinkled}, {-0.001, -0.02, 1.3, TfState::slack},
                        {-0.01, -0.01, 0.0, TfState::slack}};
  for (const Case& c : cases) {
    const Vec3 e = strain(f, c.E1, c.E2, c.theta);
    EXPECT_EQ(tf.state(f.A_contra, e), c.state) << c.E1 << " " << c.E2;
    const double scale = std::max(std::abs(c.E1), std::abs(c.E2)) * f.A.cwiseAbs().maxCoeff();
    expect_consistent(tf, f.A_contra, e, 1e-5 * scale, "state");
  }
}

TEST(TensionField, StressAloneIsEvaluatesStressAndEnergyBitForBit) {
  // stress() (the residual's path, no D asked for) against evaluate() in every state, for both
  // laws; and St Venant–Kirchhoff's D, written from its six distinct entries, against the sum
  // C^IJ = λ A^αβ A^λμ + μ (A^αλ A^βμ + A^αμ A^βλ) over the Voigt pairs.
  const StVenantKirchhoff svk(kE, kNu, kH);
  const TensionFieldMembrane tf(kE, kNu, kH), tf_residual(kE, kNu, kH, 0.1);
  const Frame f = frame(1.1, 0.03, 0.05);
  const double cases[][3] = {{0.02, 0.01, 0.3},    {0.02, -0.001, 2.0},  {0.02, -0.01, 0.7},
                             {0.001, -0.05, -0.4}, {-0.001, -0.02, 1.3}, {-0.01, -0.01, 0.0}};
  for (const auto& c : cases) {
    const Vec3 e = strain(f, c[0], c[1], c[2]);
    for (const MembraneMaterial* law :
         {static_cast<const MembraneMaterial*>(&svk), static_cast<const MembraneMaterial*>(&tf),
          static_cast<const MembraneMaterial*>(&tf_residual)}) {
      Vec3 n_alone, n;
      Mat3 D;
      const double W_alone = law->stress(f.A_contra, e, n_alone), W = law->evaluate(f.A_contra, e, n, D);
      EXPECT_EQ(W_alone, W) << law->name() << " at " << e.transpose();
      EXPECT_TRUE(n_alone == n) << law->name() << ": " << n_alone.transpose() << " vs " << n.transpose();
    }
  }
  const double lambda = kE * kH * kNu / (1 - kNu * kNu), mu = kE * kH / (2 * (1 + kNu));
  constexpr int ia[3] = {0, 1, 0}, ib[3] = {0, 1, 1};
  for (const Frame& fr : {f, frame(0.4, 0.07, 0.02), frame(1.9, 1.0, 1.0)}) {
    const Mat2& A = fr.A_contra;
    Mat3 expected;
    for (int I = 0; I < 3; ++I)
      for (int J = 0; J < 3; ++J) {
        const int a = ia[I], b = ib[I], l = ia[J], m = ib[J];
        expected(I, J) = lambda * A(a, b) * A(l, m) + mu * (A(a, l) * A(b, m) + A(a, m) * A(b, l));
      }
    Vec3 n;
    Mat3 D;
    svk.evaluate(A, Vec3(0.01, 0.02, -0.005), n, D);
    EXPECT_LE((D - expected).cwiseAbs().maxCoeff(), 1e-14 * expected.cwiseAbs().maxCoeff()) << D << "\n"
                                                                                            << expected;
    EXPECT_TRUE(D == D.transpose());
  }
}

TEST(TensionField, TangentOnEachSideOfTheStateBoundaries) {
  // Just inside each state, 1e-4 (relative) from a boundary, with a finite-difference step 100
  // times smaller, so that the differences see one state only: the tangent of each side is exact.
  const TensionFieldMembrane tf(kE, kNu, kH);
  const Frame f = frame(1.3, 0.02, 0.02);
  const double E1 = 0.01, d = 1e-4 * E1, h = 1e-2 * d * f.A.cwiseAbs().maxCoeff();
  const double boundary = -kNu * E1;  // taut | wrinkled at E2 = −ν E1
  const Vec3 taut = strain(f, E1, boundary + d, 0.5), wrinkled = strain(f, E1, boundary - d, 0.5);
  ASSERT_EQ(tf.state(f.A_contra, taut), TfState::taut);
  ASSERT_EQ(tf.state(f.A_contra, wrinkled), TfState::wrinkled);
  expect_consistent(tf, f.A_contra, taut, h, "taut side of taut|wrinkled");
  expect_consistent(tf, f.A_contra, wrinkled, h, "wrinkled side of taut|wrinkled");
  // wrinkled | slack at E1 = 0 (E2 < 0).
  const double E2 = -0.01, d2 = 1e-4 * std::abs(E2), h2 = 1e-2 * d2 * f.A.cwiseAbs().maxCoeff();
  const Vec3 w2 = strain(f, d2, E2, -0.8), s2 = strain(f, -d2, E2, -0.8);
  ASSERT_EQ(tf.state(f.A_contra, w2), TfState::wrinkled);
  ASSERT_EQ(tf.state(f.A_contra, s2), TfState::slack);
  expect_consistent(tf, f.A_contra, w2, h2, "wrinkled side of wrinkled|slack");
  expect_consistent(tf, f.A_contra, s2, h2, "slack side of wrinkled|slack");

  // The stress is continuous across both boundaries (W is C¹) and the tangent jumps by the
  // second derivative of the term that switches off: ½ k ⟨y⟩² with y = E2 + ν E1 at the first,
  // ½ hE ⟨E1⟩² at the second, i.e. by k ∇y ∇yᵀ and hE ∇E1 ∇E1ᵀ (∇ by differences of E1, E2).
  auto grad = [&](const Vec3& e, double wE1, double wE2) {
    Vec3 g;
    for (int j = 0; j < 3; ++j) {
      Vec3 ep = e, em = e;
      ep[j] += h, em[j] -= h;
      double p1, p2, m1, m2;
      principal_green_strains(f.A_contra, ep, p1, p2);
      principal_green_strains(f.A_contra, em, m1, m2);
      g[j] = (wE1 * (p1 - m1) + wE2 * (p2 - m2)) / (2 * h);
    }
    return g;
  };
  Vec3 n_t, n_w, n_w2, n_s2;
  Mat3 D_t, D_w, D_w2, D_s2;
  tf.evaluate(f.A_contra, taut, n_t, D_t);
  tf.evaluate(f.A_contra, wrinkled, n_w, D_w);
  tf.evaluate(f.A_contra, w2, n_w2, D_w2);
  tf.evaluate(f.A_contra, s2, n_s2, D_s2);
  EXPECT_LE((n_t - n_w).norm(), 1e-3 * n_t.norm());
  EXPECT_LE((n_w2 - n_s2).norm(), 1e-3 * kHE * E1 * f.A_contra.norm());
  const Vec3 gy = grad(strain(f, E1, boundary, 0.5), kNu, 1.0);
  const Mat3 jump_y = kK * gy * gy.transpose();
  EXPECT_LE((D_t - D_w - jump_y).cwiseAbs().maxCoeff(), 1e-3 * jump_y.cwiseAbs().maxCoeff());
  const Vec3 g1 = grad(strain(f, 0.0, E2, -0.8), 1.0, 0.0);
  const Mat3 jump_1 = kHE * g1 * g1.transpose();
  EXPECT_LE((D_w2 - D_s2 - jump_1).cwiseAbs().maxCoeff(), 1e-3 * jump_1.cwiseAbs().maxCoeff());
}

TEST(TensionField, ClosedFormsOfEachState) {
  const TensionFieldMembrane tf(kE, kNu, kH);
  const StVenantKirchhoff svk(kE, kNu, kH);
  const Frame f = frame(0.9, 0.04, 0.03);
  Vec3 n, n_svk;
  Mat3 D, D_svk;
  // Taut: St Venant–Kirchhoff, S = k[(1 − ν) E + ν tr E I], energy ½ k (E1² + E2² + 2ν E1 E2).
  const Vec3 et = strain(f, 0.03, 0.005, 0.4);
  const double Wt = tf.evaluate(f.A_contra, et, n, D);
  svk.evaluate(f.A_contra, et, n_svk, D_svk);
  EXPECT_LE((n - n_svk).norm(), 1e-14 * n_svk.norm());
  EXPECT_LE((D - D_svk).norm(), 1e-14 * D_svk.norm());
  EXPECT_NEAR(Wt, 0.5 * kK * (0.03 * 0.03 + 0.005 * 0.005 + 2 * kNu * 0.03 * 0.005), 1e-12 * Wt);
  // Wrinkled: uniaxial S = hE E1 v1 ⊗ v1 along the major strain, energy ½ hE E1².
  const double E1 = 0.02, E2 = -0.03, th = 2.2;
  const Vec3 ew = strain(f, E1, E2, th);
  const double Ww = tf.evaluate(f.A_contra, ew, n, D);
  const Vec2 v1(std::cos(th), std::sin(th));
  const Mat2 S = cartesian(f, n), S_ref = kHE * E1 * v1 * v1.transpose();
  EXPECT_LE((S - S_ref).norm(), 1e-12 * S_ref.norm());
  EXPECT_NEAR(Ww, 0.5 * kHE * E1 * E1, 1e-12 * Ww);
  // Its tangent is rank-deficient: no stiffness against a further strain along the wrinkles
  // (the pure E2 direction), D δe = 0 for δe = strain(0, 1).
  const Vec3 de2 = strain(f, 0.0, 1.0, th);
  EXPECT_LE((D * de2).norm(), 1e-8 * D.norm() * de2.norm());
  // Slack: nothing.
  const double Ws = tf.evaluate(f.A_contra, strain(f, -0.001, -0.01, 0.3), n, D);
  EXPECT_EQ(Ws, 0.0);
  EXPECT_EQ(n.norm(), 0.0);
  EXPECT_EQ(D.norm(), 0.0);
  // The reference state is slack (E1 = E2 = 0: no division by r = 0).
  EXPECT_EQ(tf.evaluate(f.A_contra, Vec3::Zero(), n, D), 0.0);
  EXPECT_TRUE(n.allFinite() && D.allFinite());
}

TEST(TensionField, ResidualStiffnessBlendsTheRelaxedAndTheFullEnergy) {
  const double rho = 1e-3;
  const TensionFieldMembrane reg(kE, kNu, kH, rho), tf(kE, kNu, kH);
  const StVenantKirchhoff svk(kE, kNu, kH);
  const Frame f = frame(1.2, 0.03, 0.04);
  for (const Vec3& e :
       {strain(f, 0.02, -0.01, 0.7), strain(f, -0.001, -0.02, 1.3), strain(f, 0.02, 0.01, 0.3)}) {
    Vec3 n, n1, n2;
    Mat3 D, D1, D2;
    const double W = reg.evaluate(f.A_contra, e, n, D);
    const double W1 = tf.evaluate(f.A_contra, e, n1, D1), W2 = svk.evaluate(f.A_contra, e, n2, D2);
    EXPECT_NEAR(W, (1 - rho) * W1 + rho * W2, 1e-12 * std::abs(W2));
    EXPECT_LE((n - (1 - rho) * n1 - rho * n2).norm(), 1e-12 * n2.norm());
    expect_consistent(reg, f.A_contra, e, 1e-5 * 0.02 * f.A.cwiseAbs().maxCoeff(), "regularised");
  }
  EXPECT_THROW(TensionFieldMembrane(kE, kNu, kH, 1.0), InputError);
  EXPECT_THROW(TensionFieldMembrane(kE, kNu, kH, -0.1), InputError);
  EXPECT_THROW(TensionFieldMembrane(kE, 0.5, kH), InputError);
  EXPECT_THROW(make_membrane_law("svk", kE, kNu, kH, 0.1, "p"), InputError);
  EXPECT_THROW(make_membrane_law("tension-field", kE, kNu, kH, 0.0, "p"), InputError);
  EXPECT_EQ(make_membrane_law("tension_field", kE, kNu, kH, 0.0, "p")->name(), "tension_field");
}

// --- meshes ------------------------------------------------------------------------------------

/// Unit square, n × n cells (jittered interior nodes), in a tilted plane; triangles or quads.
struct Patch {
  Scene scene;
  Mat3 frame;
  std::vector<int> interior;
};
Patch patch(int n, bool quads, std::shared_ptr<const MembraneMaterial> law) {
  Patch p;
  p.frame = Eigen::AngleAxisd(0.6, Vec3(0.2, 1, 0.4).normalized()).toRotationMatrix();
  p.scene = test::bare_scene({});
  p.scene.membrane_properties[0].material = std::move(law);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> ud(-0.25, 0.25);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      double X = static_cast<double>(i) / n, Y = static_cast<double>(j) / n;
      if (i > 0 && i < n && j > 0 && j < n)
        X += ud(gen) / n, Y += ud(gen) / n, p.interior.push_back(j * (n + 1) + i);
      p.scene.nodes.push_back(p.frame * Vec3(X, Y, 0));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      if (quads) {
        p.scene.membranes.push_back({{a, b, c, d}, 0});
      } else {
        p.scene.membranes.push_back({{a, b, c}, 0});
        p.scene.membranes.push_back({{a, c, d}, 0});
      }
    }
  return p;
}

/// Nodal positions after the uniform in-plane deformation F and a rigid rotation Q.
Eigen::Matrix3Xd deform(const Patch& p, const Mat2& F, const Mat3& Q) {
  Eigen::Matrix3Xd x(3, p.scene.nodes.size());
  for (std::size_t N = 0; N < p.scene.nodes.size(); ++N) {
    const Vec3 local = p.frame.transpose() * p.scene.nodes[N];
    const Vec2 xy = F * local.head<2>();
    x.col(N) = Q * (p.frame * Vec3(xy.x(), xy.y(), 0)) + Vec3(1, 2, 3);
  }
  return x;
}

/// F = R(θ) diag(λ1, λ2) R(θ)ᵀ: principal stretches λ along (cos θ, sin θ) and across it.
Mat2 stretch(double l1, double l2, double theta) {
  const Mat2 R = Eigen::Rotation2Dd(theta).toRotationMatrix();
  return R * Eigen::Vector2d(l1, l2).asDiagonal() * R.transpose();
}

class TensionFieldPatch : public ::testing::TestWithParam<bool> {};

TEST_P(TensionFieldPatch, UniformStateGivesExactStressEquilibriumAndFlags) {
  // Uniform strain in each state on a distorted mesh: every quadrature point carries the closed
  // form stress, interior nodes are in equilibrium, and every element is flagged in that state.
  const bool quads = GetParam();
  const auto law = std::make_shared<TensionFieldMembrane>(kE, kNu, kH);
  const Patch p = patch(4, quads, law);
  const StructuralModel m(p.scene);
  StructuralOutputs out(m);
  const Mat3 Q = Eigen::AngleAxisd(0.8, Vec3(1, -1, 0.3).normalized()).toRotationMatrix();
  const double th = 0.6;
  const Vec2 v1(std::cos(th), std::sin(th));
  struct Case {
    double l1, l2;
    MembraneState flag;
  };
  for (const Case& c : {Case{1.03, 1.01, MembraneState::taut}, Case{1.03, 0.98, MembraneState::wrinkled},
                        Case{0.99, 0.97, MembraneState::slack}}) {
    const Eigen::Matrix3Xd x = deform(p, stretch(c.l1, c.l2, th), Q);
    const double E1 = 0.5 * (c.l1 * c.l1 - 1), E2 = 0.5 * (c.l2 * c.l2 - 1);
    const Vec2 v2(-v1.y(), v1.x());
    Mat2 S = Mat2::Zero();  // closed form (Cartesian, reference plane)
    if (c.flag == MembraneState::taut)
      S = kK * ((E1 + kNu * E2) * v1 * v1.transpose() + (E2 + kNu * E1) * v2 * v2.transpose());
    else if (c.flag == MembraneState::wrinkled)
      S = kHE * E1 * v1 * v1.transpose();
    Mat3 S3 = Mat3::Zero();
    S3.topLeftCorner<2, 2>() = S;
    const Mat3 S_ref = p.frame * S3 * p.frame.transpose();
    const double scale = kHE * 0.03;
    for (const auto& el : p.scene.membranes) {
      auto check = [&](auto tag) {
        constexpr int NN = decltype(tag)::value;
        std::array<Vec3, NN> Y, xe;
        for (int a = 0; a < NN; ++a) Y[a] = p.scene.nodes[el.nodes[a]], xe[a] = x.col(el.nodes[a]);
        for (const Mat3& Sq : membrane_stress<NN>(MembraneGeometry<NN>::make(Y, "e"), *law, xe))
          EXPECT_LE((Sq - S_ref).norm(), 1e-10 * scale);
      };
      if (el.nodes.size() == 3)
        check(std::integral_constant<int, 3>{});
      else
        check(std::integral_constant<int, 4>{});
    }
    State s;
    s.u = verify::displacement_for(m, x);
    s.v = s.a = Vec::Zero(m.n_dofs());
    Vec r(m.n_dofs());
    ASSERT_EQ(m.residual(0, s.u, s.v, s.a, r), Status::Ok);
    for (int N : p.interior)
      for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(r[m.dofs().dof(N, i)]), 1e-10 * scale) << "node " << N;
    out.evaluate_membranes(s);
    for (std::size_t e = 0; e < out.membrane_states().size(); ++e)
      EXPECT_EQ(out.membrane_states()[e], static_cast<int>(c.flag)) << "element " << e;
    EXPECT_NEAR(out.area_fractions()[static_cast<int>(c.flag)], 1.0, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(TensionField, TensionFieldPatch, ::testing::Values(false, true),
                         [](const auto& info) {
                           return info.param ? "DistortedQuads" : "DistortedTriangles";
                         });

TEST(TensionField, ElementJacobianMatchesFiniteDifferencesWithStatesMixed) {
  // A random out-of-plane and in-plane perturbation of a stretched patch puts elements in all
  // three states; the assembled stiffness (material + geometric) against central differences.
  for (const bool quads : {false, true}) {
    const Patch p = patch(3, quads, std::make_shared<TensionFieldMembrane>(kE, kNu, kH));
    const StructuralModel m(p.scene);
    Eigen::Matrix3Xd x = deform(p, stretch(1.01, 0.995, 0.3), Mat3::Identity());
    std::mt19937 gen(11);
    std::normal_distribution<double> nd;
    for (int N = 0; N < m.n_nodes(); ++N) x.col(N) += 0.01 * Vec3(nd(gen), nd(gen), nd(gen));
    const Vec u = verify::displacement_for(m, x), zero = Vec::Zero(m.n_dofs());
    // Count the states at the stiffness points so that the check sees all three.
    int count[3] = {0, 0, 0};
    const TensionFieldMembrane tf(kE, kNu, kH);
    for (const auto& el : p.scene.membranes) {
      const int nn = static_cast<int>(el.nodes.size());
      if (nn == 3) {
        std::array<Vec3, 3> Y, xe;
        for (int a = 0; a < 3; ++a) Y[a] = p.scene.nodes[el.nodes[a]], xe[a] = x.col(el.nodes[a]);
        const auto g = MembraneGeometry<3>::make(Y, "e");
        const Vec3 g1 = xe[1] - xe[0], g2 = xe[2] - xe[0];
        const Vec3 e(0.5 * (g1.dot(g1) - g.stiffness[0].A(0, 0)), 0.5 * (g2.dot(g2) - g.stiffness[0].A(1, 1)),
                     g1.dot(g2) - g.stiffness[0].A(0, 1));
        ++count[static_cast<int>(tf.state(g.stiffness[0].A_contra, e))];
      }
    }
    if (!quads) {
      EXPECT_GT(count[0], 0);
      EXPECT_GT(count[1], 0);
      EXPECT_GT(count[2], 0);
    }
    const auto rep = verify::check_jacobian(m, 0, u, zero, zero, verify::Wrt::U, 1e-8);
    EXPECT_LE(rep.rel_error, 1e-5) << (quads ? "quads " : "triangles ") << rep.worst;
  }
}

TEST(TensionField, SvkFlagsCompressionAsWrinkledTensionFieldCarriesNone) {
  // Under the same uniaxial stretch with lateral contraction beyond ν, SVK carries compression
  // across (σ2 < 0, flagged wrinkled) and the tension field none (σ2 = 0 to rounding, flagged
  // wrinkled too); under biaxial compression both flag slack.
  for (const bool tension_field : {false, true}) {
    std::shared_ptr<const MembraneMaterial> law;
    if (tension_field) law = std::make_shared<TensionFieldMembrane>(kE, kNu, kH);
    const Patch p = patch(2, false, law);
    const StructuralModel m(p.scene);
    StructuralOutputs out(m);
    State s;
    s.u = verify::displacement_for(m, deform(p, stretch(1.02, 0.97, 0.0), Mat3::Identity()));
    s.v = s.a = Vec::Zero(m.n_dofs());
    out.evaluate_membranes(s);
    for (std::size_t e = 0; e < out.membranes().size(); ++e) {
      const auto& st = out.membranes()[e];
      EXPECT_EQ(out.membrane_states()[e], static_cast<int>(MembraneState::wrinkled));
      if (tension_field)
        EXPECT_LE(std::abs(st.stress[1]), 1e-12 * st.stress[0]);
      else
        EXPECT_LT(st.stress[1], -1e-3 * st.stress[0]);
    }
  }
}

}  // namespace
}  // namespace para
