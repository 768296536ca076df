// Membrane and cable mechanics against closed forms (docs/formulation.md §§2–4): internal force as the
// gradient of the strain energy, rigid-motion invariance, patch tests, mass totals, cable law.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <type_traits>
#include <utility>

#include "demo_scene.hpp"
#include "para/fe/cable.hpp"
#include "para/fe/jacobian_check.hpp"
#include "para/fe/material.hpp"
#include "para/fe/membrane.hpp"
#include "para/fe/membrane_lanes.hpp"
#include "scenes.hpp"

namespace para {
namespace {

/// Unit square [0,1]² in a tilted plane, n × n cells, interior nodes jittered; quads or triangles.
struct PlanarPatch {
  Scene scene;
  Mat3 frame;  ///< columns: in-plane e1, e2 and the normal
  std::vector<int> interior, right_edge;
};

PlanarPatch planar_patch(int n, bool quads, double jitter, unsigned seed) {
  PlanarPatch p;
  p.frame = Eigen::AngleAxisd(0.4, Vec3(1, 2, 0.5).normalized()).toRotationMatrix();
  p.scene = test::bare_scene({});
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> ud(-jitter, jitter);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      double X = static_cast<double>(i) / n, Y = static_cast<double>(j) / n;
      const bool inner = i > 0 && i < n && j > 0 && j < n;
      if (inner) X += ud(gen) / n, Y += ud(gen) / n;
      if (inner) p.interior.push_back(j * (n + 1) + i);
      if (i == n) p.right_edge.push_back(j * (n + 1) + i);
      p.scene.nodes.push_back(p.frame * Vec3(X, Y, 0));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      if (quads) {
        p.scene.membranes.push_back({{a, b, c, d}, 0});
      } else if ((i + j) % 2 == 0) {
        p.scene.membranes.push_back({{a, b, c}, 0});
        p.scene.membranes.push_back({{a, c, d}, 0});
      } else {
        p.scene.membranes.push_back({{a, b, d}, 0});
        p.scene.membranes.push_back({{b, c, d}, 0});
      }
    }
  return p;
}

/// Positions after the in-plane deformation gradient F (2×2) and a rigid motion (Q, c).
Eigen::Matrix3Xd deform(const PlanarPatch& p, const Mat2& F, const Mat3& Q, const Vec3& c) {
  Eigen::Matrix3Xd x(3, p.scene.nodes.size());
  for (std::size_t N = 0; N < p.scene.nodes.size(); ++N) {
    const Vec3 local = p.frame.transpose() * p.scene.nodes[N];
    const Vec2 xy = F * local.head<2>();
    x.col(N) = Q * (p.frame * Vec3(xy.x(), xy.y(), 0)) + c;
  }
  return x;
}

class PatchTest : public ::testing::TestWithParam<bool> {};

TEST_P(PatchTest, UniformStretchGivesExactUniformStressResultant) {
  const bool quads = GetParam();
  const PlanarPatch p = planar_patch(4, quads, 0.3, 21);
  const StructuralModel m(p.scene);
  Mat2 F;
  F << 1.04, 0.015, -0.01, 0.97;  // stretch, compression and shear
  const Mat3 Q = Eigen::AngleAxisd(1.1, Vec3(0.3, -1, 0.2).normalized()).toRotationMatrix();
  const Eigen::Matrix3Xd x = deform(p, F, Q, Vec3(0.5, -2, 3));

  // Closed form (§2): E = ½(FᵀF − I); plane stress S = h E/(1−ν²) [(1−ν) E + ν tr(E) I].
  const Mat2 E = 0.5 * (F.transpose() * F - Mat2::Identity());
  const double k = test::kH * test::kE / (1 - test::kNu * test::kNu);
  const Mat2 S = k * ((1 - test::kNu) * E + test::kNu * E.trace() * Mat2::Identity());
  Mat3 S3 = Mat3::Zero();
  S3.topLeftCorner<2, 2>() = S;
  const Mat3 S_ref = p.frame * S3 * p.frame.transpose();  // on the reference surface

  const StVenantKirchhoff mat(test::kE, test::kNu, test::kH);
  for (const auto& el : p.scene.membranes) {
    if (el.nodes.size() == 3) {
      const std::array<Vec3, 3> Y{p.scene.nodes[el.nodes[0]], p.scene.nodes[el.nodes[1]],
                                  p.scene.nodes[el.nodes[2]]};
      const std::array<Vec3, 3> xe{x.col(el.nodes[0]), x.col(el.nodes[1]), x.col(el.nodes[2])};
      for (const Mat3& Sq : membrane_stress<3>(MembraneGeometry<3>::make(Y, "t"), mat, xe))
        EXPECT_LE((Sq - S_ref).norm(), 1e-10 * S_ref.norm());
    } else {
      std::array<Vec3, 4> Y, xe;
      for (int a = 0; a < 4; ++a) Y[a] = p.scene.nodes[el.nodes[a]], xe[a] = x.col(el.nodes[a]);
      for (const Mat3& Sq : membrane_stress<4>(MembraneGeometry<4>::make(Y, "q"), mat, xe))
        EXPECT_LE((Sq - S_ref).norm(), 1e-10 * S_ref.norm());
    }
  }

  // Equilibrium: interior nodal forces vanish; the right edge carries the traction P·e1 (length 1)
  // with P = F S the first Piola–Kirchhoff resultant, rotated into place.
  const Vec u = verify::displacement_for(m, x);
  const Vec zero = Vec::Zero(m.n_dofs());
  Vec r(m.n_dofs());
  ASSERT_EQ(m.residual(0, u, zero, zero, r), Status::Ok);
  const double scale = r.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0);
  for (int N : p.interior)
    for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(r[m.dofs().dof(N, i)]), 1e-10 * scale) << "node " << N;
  Vec3 edge_force = Vec3::Zero();
  for (int N : p.right_edge)
    for (int i = 0; i < 3; ++i) edge_force[i] += r[m.dofs().dof(N, i)];
  const Vec2 P1 = F * S.col(0);
  const Vec3 expected = Q * (p.frame * Vec3(P1.x(), P1.y(), 0));
  EXPECT_LE((edge_force - expected).norm(), 1e-10 * expected.norm());
}

INSTANTIATE_TEST_SUITE_P(Membrane, PatchTest, ::testing::Values(false, true), [](const auto& info) {
  return info.param ? "DistortedQuads" : "DistortedTriangles";
});

/// Scene with triangles, quads and cables cut at their node distance: strain-free at u = 0.
Scene mixed_strain_free_scene() {
  Scene s = demo_scene({.cells = 4, .line_segments = 2});
  for (auto& c : s.cables) c.cut_length = (s.nodes[c.nodes[1]] - s.nodes[c.nodes[0]]).norm();
  s.pressure_groups.clear();
  s.gravity.setZero();
  s.air.density = 0;
  s.damping = {};
  return s;
}

TEST(Membrane, RigidMotionGivesNoForceAndNoStrainEnergy) {
  const StructuralModel m(mixed_strain_free_scene());
  const Mat3 Q = Eigen::AngleAxisd(2.5, Vec3(1, -0.4, 0.7).normalized()).toRotationMatrix();
  Eigen::Matrix3Xd x(3, m.n_nodes());
  for (int N = 0; N < m.n_nodes(); ++N) x.col(N) = Q * m.scene().nodes[N] + Vec3(3, -7, 11);
  const Vec u = verify::displacement_for(m, x);
  const Vec zero = Vec::Zero(m.n_dofs());
  Vec r(m.n_dofs());
  ASSERT_EQ(m.residual(0, u, zero, zero, r), Status::Ok);
  EnergyParts e;
  m.energy_parts(0, u, zero, e);
  // Scale: the force and energy of a 1 % stretch of the same model.
  Vec r1(m.n_dofs());
  EnergyParts e1;
  m.residual(0, verify::displacement_for(m, 1.01 * x), zero, zero, r1);
  m.energy_parts(0, verify::displacement_for(m, 1.01 * x), zero, e1);
  EXPECT_LE(r.cwiseAbs().maxCoeff(), 1e-11 * r1.cwiseAbs().maxCoeff());
  EXPECT_LE(std::abs(e.strain()), 1e-11 * e1.strain());
  EXPECT_GT(e1.strain_membrane, 0);
  EXPECT_GT(e1.strain_cable, 0);
}

TEST(Membrane, InternalForceIsTheGradientOfStrainEnergy) {
  const StructuralModel m(mixed_strain_free_scene());
  std::mt19937 gen(5);
  std::normal_distribution<double> nd;
  const Mat3 Q = verify::random_rotation(gen, 1.2);
  Eigen::Matrix3Xd x(3, m.n_nodes());
  for (int N = 0; N < m.n_nodes(); ++N)
    x.col(N) = Q * (1.01 * m.scene().nodes[N]) + 0.003 * Vec3(nd(gen), nd(gen), nd(gen));
  const Vec u = verify::displacement_for(m, x);
  const Vec zero = Vec::Zero(m.n_dofs());
  Vec r(m.n_dofs());
  ASSERT_EQ(m.residual(0, u, zero, zero, r), Status::Ok);
  // Central differences of Π with h = 1e-7 m.
  const double h = 1e-7;
  Vec up = u, grad(m.n_dofs());
  EnergyParts ep, em;
  for (int j = 0; j < m.n_dofs(); ++j) {
    up[j] = u[j] + h;
    m.energy_parts(0, up, zero, ep);
    up[j] = u[j] - h;
    m.energy_parts(0, up, zero, em);
    up[j] = u[j];
    grad[j] = (ep.strain() - em.strain()) / (2 * h);
  }
  EXPECT_LE((grad - r).cwiseAbs().maxCoeff(), 1e-6 * r.cwiseAbs().maxCoeff());
}

double polygon_area(const Scene& s, const MembraneElement& e) {
  const Vec3 a = s.nodes[e.nodes[0]], b = s.nodes[e.nodes[1]], c = s.nodes[e.nodes[2]];
  if (e.nodes.size() == 3) return 0.5 * (b - a).cross(c - a).norm();
  const Vec3 d = s.nodes[e.nodes[3]];
  return 0.5 * (c - a).cross(d - b).norm();  // planar quadrilateral
}

class MassTest : public ::testing::TestWithParam<std::pair<bool, bool>> {};

TEST_P(MassTest, TotalsAndPositiveDefiniteness) {
  Scene s = demo_scene({.cells = 4, .line_segments = 3});
  s.lumped_cable_mass = GetParam().first;
  s.lumped_mass = GetParam().second;
  double expected = 0;
  for (const auto& e : s.membranes) {
    const auto& p = s.membrane_properties[e.property];
    expected += p.density * p.thickness * polygon_area(s, e);
  }
  for (const auto& c : s.cables) expected += s.cable_properties[c.property].linear_density * c.cut_length;
  for (const auto& pm : s.point_masses) expected += pm.mass;
  const StructuralModel m(s);
  EXPECT_NEAR(m.total_mass(), expected, 1e-12 * expected);
  PatternMatrix M(m.pattern());
  m.mass(M);
  const MatX Md = M.to_dense();
  Vec ones_x = Vec::Zero(m.n_dofs());
  for (int N = 0; N < m.n_nodes(); ++N) ones_x[m.dofs().dof(N, 0)] = 1.0;
  EXPECT_NEAR(ones_x.dot(Md * ones_x), expected, 1e-12 * expected);
  Vec ml;
  m.lumped_mass(ml);
  EXPECT_NEAR(ml.dot(ones_x), expected, 1e-12 * expected);
  EXPECT_LE((Md - Md.transpose()).cwiseAbs().maxCoeff(), 1e-14 * Md.cwiseAbs().maxCoeff());
  Eigen::SelfAdjointEigenSolver<MatX> eig(Md);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  // Gravity acts on all of it: the total external z-force is −m g (pressure off).
  Scene no_p = s;
  no_p.pressure_groups.clear();
  const StructuralModel mg(no_p);
  EnergyParts e;
  const Vec zero = Vec::Zero(mg.n_dofs());
  mg.energy_parts(0, zero, zero, e);
  double fz = 0;
  for (int d = 0; d < mg.n_dofs(); ++d)
    if (mg.dofs().owner(d)[1] == 2) fz += e.f_ext[d];
  EXPECT_NEAR(fz, expected * s.gravity.z(), 1e-12 * expected * 9.81);
}

INSTANTIATE_TEST_SUITE_P(Membrane, MassTest,
                         ::testing::Values(std::pair{true, false}, std::pair{false, false},
                                           std::pair{false, true}),
                         [](const auto& info) {
                           return std::string(info.param.first ? "LumpedCable" : "ConsistentCable") +
                                  (info.param.second ? "LumpedModel" : "ConsistentModel");
                         });

TEST(Cable, SlackCarriesNothingTautFollowsTheLaw) {
  const double EA = test::kE * test::kCableArea;
  const Vec3 x1(0.1, -0.2, 0.3), x2(0.7, 0.2, -0.1);
  const double l = (x2 - x1).norm();
  CableVec R;
  CableMat K;
  for (double L0 : {l, 1.001 * l, 1.5 * l}) {  // l ≤ L0: slack
    const auto c = cable_internal(x1, x2, EA, L0, R, &K);
    EXPECT_FALSE(c.taut);
    EXPECT_EQ(R.norm(), 0.0);
    EXPECT_EQ(K.norm(), 0.0);
    EXPECT_EQ(c.energy, 0.0);
  }
  const double L0 = 0.98 * l;
  const auto c = cable_internal(x1, x2, EA, L0, R, &K);
  ASSERT_TRUE(c.taut);
  const double eps = (l * l - L0 * L0) / (2 * L0 * L0);
  // True axial force N = EA ε l / L0 along the cable, equal and opposite at the ends.
  EXPECT_NEAR(R.tail<3>().norm(), EA * eps * l / L0, 1e-12 * EA * eps);
  EXPECT_LE((R.tail<3>().normalized() - (x2 - x1).normalized()).norm(), 1e-14);
  EXPECT_LE((R.head<3>() + R.tail<3>()).norm(), 1e-12 * R.norm());
  // Changing L0 changes the force as predicted, and ∂Π/∂L0 is the derivative of Π.
  const double L0b = 0.97 * l, eps_b = (l * l - L0b * L0b) / (2 * L0b * L0b);
  CableVec Rb;
  cable_internal(x1, x2, EA, L0b, Rb, nullptr);
  EXPECT_NEAR(Rb.tail<3>().norm(), EA * eps_b * l / L0b, 1e-12 * EA * eps_b);
  CableVec tmp;
  const double h = 1e-7 * L0;
  const double dPi = (cable_internal(x1, x2, EA, L0 + h, tmp, nullptr).energy -
                      cable_internal(x1, x2, EA, L0 - h, tmp, nullptr).energy) /
                     (2 * h);
  EXPECT_NEAR(c.dPi_dL0, dPi, 1e-6 * std::abs(dPi));
  EXPECT_LT(c.dPi_dL0, 0);  // lengthening a taut cable releases energy
}

TEST(Cable, CutLengthScheduleChangesTheModelForce) {
  Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(1.0, 0, 0)});
  s.cables.push_back({{0, 1}, 0, 0.99, 0});
  s.schedules.push_back(TimeFunction({0, 10}, {1.0, 0.98}, "L0"));
  s.fixed = {{true, true, true}, {false, false, false}};
  const StructuralModel m(s);
  const Vec zero = Vec::Zero(3);
  Vec r(3);
  const double EA = test::kE * test::kCableArea;
  for (double t : {0.0, 5.0, 10.0, 20.0}) {
    const double L0 = 0.99 * (t >= 10 ? 0.98 : 1.0 - 0.002 * t);
    m.residual(t, zero, zero, zero, r);
    const double eps = (1.0 - L0 * L0) / (2 * L0 * L0);
    EXPECT_NEAR(r[0], EA * eps / L0, 1e-10 * EA * eps) << "t = " << t;
  }
  // Cable mass comes from the cut length at t = 0 (a reeled line keeps its mass).
  EXPECT_NEAR(m.total_mass(), test::kRho * test::kCableArea * 0.99, 1e-15);
}

/// One element stretched by F (in its plane), rotated, moved out of plane and jittered, with a
/// random velocity of size `speed`.
template <int NN>
struct ElementProbe {
  MembraneGeometry<NN> g;
  std::array<Vec3, NN> x;
  MembraneVec<NN> v;
};

template <int NN>
ElementProbe<NN> element_probe(const Mat3& F, unsigned seed, double speed, const char* what) {
  std::array<Vec3, NN> Y;
  if constexpr (NN == 3)
    Y = {Vec3(0, 0, 0), Vec3(0.3, 0, 0), Vec3(0.1, 0.25, 0.02)};
  else
    Y = {Vec3(0, 0, 0), Vec3(0.3, -0.02, 0.01), Vec3(0.35, 0.27, -0.03), Vec3(-0.03, 0.22, 0)};
  ElementProbe<NN> p{MembraneGeometry<NN>::make(Y, what), {}, {}};
  std::mt19937 gen(seed);
  std::normal_distribution<double> nd;
  const Mat3 Q = verify::random_rotation(gen, 1.9);
  for (int N = 0; N < NN; ++N) {
    p.x[N] = Q * (F * Y[N]) + Vec3(0.5, -0.2, 0.1) + 1e-4 * Vec3(nd(gen), nd(gen), nd(gen));
    p.v.template segment<3>(3 * N) = speed * Vec3(nd(gen), nd(gen), nd(gen));
  }
  return p;
}

/// The law's state at each stiffness point for the strain e + λ ė (what the damped force uses).
template <int NN>
std::vector<int> damped_states(const ElementProbe<NN>& q, const MembraneMaterial& mat, double lambda) {
  std::vector<int> states;
  for (const auto& p : q.g.stiffness) {
    Vec3 g1 = Vec3::Zero(), g2 = Vec3::Zero(), h1 = Vec3::Zero(), h2 = Vec3::Zero();
    for (int N = 0; N < NN; ++N) {
      g1 += p.dH(N, 0) * q.x[N], g2 += p.dH(N, 1) * q.x[N];
      h1 += p.dH(N, 0) * q.v.template segment<3>(3 * N), h2 += p.dH(N, 1) * q.v.template segment<3>(3 * N);
    }
    const Vec3 e(0.5 * (g1.dot(g1) - p.A(0, 0)), 0.5 * (g2.dot(g2) - p.A(1, 1)), g1.dot(g2) - p.A(0, 1));
    const Vec3 rate(g1.dot(h1), g2.dot(h2), g1.dot(h2) + g2.dot(h1));
    states.push_back(mat.state_code(p.A_contra, e + lambda * rate));
  }
  return states;
}

/// The Kelvin–Voigt membrane force (membrane_internal_damped): ∂R/∂x and ∂R/∂v against central
/// differences of R; at λ = 0 it is membrane_internal; the damping part R − R_el dissipates
/// (R_damp·v ≥ 0); the tangent without the rate term is symmetric and differs from the full one.
template <int NN>
void expect_damped_membrane_ok(const MembraneMaterial& mat, const Mat3& F, unsigned seed, const char* what,
                               std::vector<int>* states = nullptr) {
  const double lambda = 1e-3;
  const auto q = element_probe<NN>(F, seed, 1.0, what);
  MembraneVec<NN> R, Rd, Rp, Rm, tmp;
  MembraneMat<NN> Ku, Kv, Ku_sym, Ku_fd, Kv_fd;
  const double energy = membrane_internal_damped<NN>(q.g, mat, q.x, q.v, lambda, R, Rd, &Ku, &Kv);
  const double hx = 1e-7, hv = 1e-5;
  for (int j = 0; j < 3 * NN; ++j) {
    auto xp = q.x, xm = q.x;
    xp[j / 3][j % 3] += hx;
    xm[j / 3][j % 3] -= hx;
    membrane_internal_damped<NN>(q.g, mat, xp, q.v, lambda, Rp, tmp, nullptr, nullptr);
    membrane_internal_damped<NN>(q.g, mat, xm, q.v, lambda, Rm, tmp, nullptr, nullptr);
    Ku_fd.col(j) = (Rp - Rm) / (2 * hx);
    auto vp = q.v, vm = q.v;
    vp[j] += hv;
    vm[j] -= hv;
    membrane_internal_damped<NN>(q.g, mat, q.x, vp, lambda, Rp, tmp, nullptr, nullptr);
    membrane_internal_damped<NN>(q.g, mat, q.x, vm, lambda, Rm, tmp, nullptr, nullptr);
    Kv_fd.col(j) = (Rp - Rm) / (2 * hv);
  }
  const double su = Ku_fd.cwiseAbs().maxCoeff(), sv = Kv_fd.cwiseAbs().maxCoeff();
  EXPECT_GT(su, 0.0) << what;
  EXPECT_LE((Ku - Ku_fd).cwiseAbs().maxCoeff(), 1e-6 * su) << what << "\n" << Ku << "\nfd\n" << Ku_fd;
  EXPECT_GT(sv, 0.0) << what;
  EXPECT_LE((Kv - Kv_fd).cwiseAbs().maxCoeff(), 1e-6 * sv) << what << " (d/dv)\n" << Kv << "\nfd\n" << Kv_fd;
  // λ = 0: the undamped element, no damping part.
  MembraneVec<NN> R0, Rd0, R_el;
  MembraneMat<NN> K0, K_el;
  const double e0 = membrane_internal_damped<NN>(q.g, mat, q.x, q.v, 0.0, R0, Rd0, &K0, nullptr);
  const double e_el = membrane_internal<NN>(q.g, mat, q.x, R_el, &K_el);
  EXPECT_EQ(e0, e_el) << what;
  EXPECT_EQ(energy, e_el) << what << ": the energy is the elastic one";
  EXPECT_LE((R0 - R_el).cwiseAbs().maxCoeff(), 1e-14 * R_el.cwiseAbs().maxCoeff()) << what;
  EXPECT_LE((K0 - K_el).cwiseAbs().maxCoeff(), 1e-14 * K_el.cwiseAbs().maxCoeff()) << what;
  EXPECT_EQ(Rd0.cwiseAbs().maxCoeff(), 0.0) << what;
  EXPECT_LE((R - Rd - R_el).cwiseAbs().maxCoeff(), 1e-12 * R.cwiseAbs().maxCoeff())
      << what << ": R = R_el + R_damp";
  EXPECT_GE(Rd.dot(q.v), 0.0) << what << ": the damping force dissipates";
  // Symmetric-solver variant: the rate term λ Bᵀ D B_v left out.
  membrane_internal_damped<NN>(q.g, mat, q.x, q.v, lambda, R, Rd, &Ku_sym, nullptr, false);
  EXPECT_LE((Ku_sym - Ku_sym.transpose()).cwiseAbs().maxCoeff(), 1e-12 * su) << what;
  EXPECT_GT((Ku - Ku_sym).cwiseAbs().maxCoeff(), 1e-4 * su) << what << ": the rate term matters here";
  if (states) *states = damped_states<NN>(q, mat, lambda);
}

Mat3 in_plane_stretch(double a, double b, double shear) {
  Mat3 F = Mat3::Identity();
  F(0, 0) = a, F(1, 1) = b, F(0, 1) = shear;
  return F;
}

TEST(Membrane, KelvinVoigtForceAndTangentsSvk) {
  const StVenantKirchhoff svk(test::kE, test::kNu, test::kH);
  for (const auto& [F, what] : {std::pair{in_plane_stretch(1.04, 0.98, 0.03), "stretched/compressed"},
                                std::pair{in_plane_stretch(0.95, 0.97, -0.02), "compressed"},
                                std::pair{in_plane_stretch(1.2, 1.1, 0.1), "large strain"}}) {
    expect_damped_membrane_ok<3>(svk, F, 21, what);
    expect_damped_membrane_ok<4>(svk, F, 22, what);
  }
  // SVK: n(e + λ ė) = n(e) + λ D ė, so the damping force λ ∫ Bᵀ D B v √A dξ is linear in v and in λ.
  const auto q = element_probe<3>(in_plane_stretch(1.04, 0.98, 0.03), 31, 1.0, "svk linear");
  MembraneVec<3> R, Rd1, Rd2, Rd3;
  membrane_internal_damped<3>(q.g, svk, q.x, q.v, 1e-3, R, Rd1, nullptr, nullptr);
  membrane_internal_damped<3>(q.g, svk, q.x, MembraneVec<3>(2.5 * q.v), 1e-3, R, Rd2, nullptr, nullptr);
  membrane_internal_damped<3>(q.g, svk, q.x, q.v, 2.5e-3, R, Rd3, nullptr, nullptr);
  EXPECT_LE((Rd2 - 2.5 * Rd1).cwiseAbs().maxCoeff(), 1e-12 * Rd2.cwiseAbs().maxCoeff());
  EXPECT_LE((Rd3 - 2.5 * Rd1).cwiseAbs().maxCoeff(), 1e-12 * Rd3.cwiseAbs().maxCoeff());
}

TEST(Membrane, KelvinVoigtForceAndTangentsTensionField) {
  // Taut and wrinkled at every stiffness point of the strain e + λ ė (the differences never cross
  // a boundary); with and without a residual stiffness; slack (with ρ > 0, else all is zero).
  for (const double rho : {0.0, 0.1}) {
    const TensionFieldMembrane tf(test::kE, test::kNu, test::kH, rho);
    std::vector<int> states;
    const Mat3 taut = in_plane_stretch(1.03, 1.02, 0.01), wrinkled = in_plane_stretch(1.03, 0.97, 0.02);
    expect_damped_membrane_ok<3>(tf, taut, 23, "tension field taut (tri)", &states);
    for (int st : states) EXPECT_EQ(st, 0);
    expect_damped_membrane_ok<4>(tf, taut, 24, "tension field taut (quad)", &states);
    for (int st : states) EXPECT_EQ(st, 0);
    expect_damped_membrane_ok<3>(tf, wrinkled, 25, "tension field wrinkled (tri)", &states);
    for (int st : states) EXPECT_EQ(st, 1);
    expect_damped_membrane_ok<4>(tf, wrinkled, 26, "tension field wrinkled (quad)", &states);
    for (int st : states) EXPECT_EQ(st, 1);
    if (rho > 0) {
      expect_damped_membrane_ok<3>(tf, in_plane_stretch(0.97, 0.98, 0.0), 27, "tension field slack", &states);
      for (int st : states) EXPECT_EQ(st, 2);
    }
  }
}

TEST(Membrane, KelvinVoigtTensionFieldDampingStressObeysTheLaw) {
  // A slack element (no residual stiffness) stretched fast enough that e + λ ė is taut carries a
  // stress; one compressed further carries none: the viscous stress is never compressive.
  const TensionFieldMembrane tf(test::kE, test::kNu, test::kH, 0.0);
  const auto q = element_probe<3>(in_plane_stretch(0.99, 0.99, 0.0), 41, 0.0, "slack");
  MembraneVec<3> v;
  for (int N = 0; N < 3; ++N)
    v.segment<3>(3 * N) = q.x[N] - q.x[0];  // ẋ = x − x₀: uniform expansion rate 1/s
  MembraneVec<3> R, Rd;
  membrane_internal_damped<3>(q.g, tf, q.x, v, 0.5, R, Rd, nullptr, nullptr);  // e + λė ≈ −0.01 + 0.5
  EXPECT_GT(R.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(Rd.dot(v), 0.0);
  membrane_internal_damped<3>(q.g, tf, q.x, MembraneVec<3>(-v), 0.5, R, Rd, nullptr, nullptr);
  EXPECT_EQ(R.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(Rd.cwiseAbs().maxCoeff(), 0.0);
}

/// The Kelvin–Voigt cable (cable_internal_damped): ∂R/∂x and ∂R/∂v against central differences.
void expect_damped_cable_ok(const Vec3& x1, const Vec3& x2, const CableVec& v, double EA, double L0,
                            double lambda, bool expect_force, const char* what, bool tension_only = true) {
  CableVec R, Rd, Rp, Rm, tmp;
  CableMat Ku, Kv, Ku_fd, Kv_fd;
  const auto resp = cable_internal_damped(x1, x2, v.head<3>(), v.tail<3>(), EA, L0, lambda, R, Rd, &Ku, &Kv,
                                          true, tension_only);
  ASSERT_EQ(resp.carries_force, expect_force) << what;
  const double hx = 1e-7, hv = 1e-5;
  for (int j = 0; j < 6; ++j) {
    Vec3 p1 = x1, p2 = x2, m1 = x1, m2 = x2;
    (j < 3 ? p1 : p2)[j % 3] += hx;
    (j < 3 ? m1 : m2)[j % 3] -= hx;
    cable_internal_damped(p1, p2, v.head<3>(), v.tail<3>(), EA, L0, lambda, Rp, tmp, nullptr, nullptr, true,
                          tension_only);
    cable_internal_damped(m1, m2, v.head<3>(), v.tail<3>(), EA, L0, lambda, Rm, tmp, nullptr, nullptr, true,
                          tension_only);
    Ku_fd.col(j) = (Rp - Rm) / (2 * hx);
    CableVec vp = v, vm = v;
    vp[j] += hv;
    vm[j] -= hv;
    cable_internal_damped(x1, x2, vp.head<3>(), vp.tail<3>(), EA, L0, lambda, Rp, tmp, nullptr, nullptr, true,
                          tension_only);
    cable_internal_damped(x1, x2, vm.head<3>(), vm.tail<3>(), EA, L0, lambda, Rm, tmp, nullptr, nullptr, true,
                          tension_only);
    Kv_fd.col(j) = (Rp - Rm) / (2 * hv);
  }
  if (!expect_force) {
    EXPECT_EQ(R.norm() + Ku.norm() + Kv.norm() + Ku_fd.norm() + Kv_fd.norm(), 0.0) << what;
  } else {
    const double su = Ku_fd.cwiseAbs().maxCoeff(), sv = Kv_fd.cwiseAbs().maxCoeff();
    EXPECT_GT(sv, 0.0) << what;
    EXPECT_LE((Ku - Ku_fd).cwiseAbs().maxCoeff(), 1e-6 * su) << what << "\n" << Ku << "\nfd\n" << Ku_fd;
    EXPECT_LE((Kv - Kv_fd).cwiseAbs().maxCoeff(), 1e-6 * sv) << what << "\n" << Kv << "\nfd\n" << Kv_fd;
  }
  CableVec R_el;
  cable_internal(x1, x2, EA, L0, R_el, nullptr, tension_only);
  EXPECT_LE((R - Rd - R_el).cwiseAbs().maxCoeff(), 1e-12 * (R.norm() + R_el.norm())) << what;
  EXPECT_GE(Rd.dot(v), 0.0) << what << ": dissipative";
}

TEST(Cable, KelvinVoigtForceAndTangents) {
  const double EA = test::kE * test::kCableArea, lambda = 1e-3;
  const Vec3 x1(0.1, -0.2, 0.3), x2(0.7, 0.2, -0.1);
  const double l = (x2 - x1).norm();
  const Vec3 e = (x2 - x1) / l;
  CableVec v;
  v << 0.3, -1.2, 0.7, -0.4, 0.9, 1.1;
  expect_damped_cable_ok(x1, x2, v, EA, 0.98 * l, lambda, true, "taut");
  expect_damped_cable_ok(x1, x2, CableVec(-v), EA, 0.98 * l, lambda, true, "taut, shortening");
  // Slack but stretching fast (ε + λ ε̇ > 0): the force picks up before ε = 0.
  CableVec pull;
  pull << -2.0 * e, 2.0 * e;  // ε̇ ≈ 4/l ≈ 5.2 /s
  expect_damped_cable_ok(x1, x2, pull, EA, 1.002 * l, lambda, true, "slack, pulled taut");
  expect_damped_cable_ok(x1, x2, CableVec(-pull), EA, 1.002 * l, lambda, false, "slack, shortening");
  expect_damped_cable_ok(x1, x2, CableVec(-pull), EA, 0.9999 * l, lambda, false, "taut, recoiling fast");
  // Continuity across ε = 0 at fixed v: λ K(u) v jumped by λ EA ε̇ there; this force does not.
  CableVec Ra, Rb, Rd;
  cable_internal_damped(x1, x2, pull.head<3>(), pull.tail<3>(), EA, l * (1 - 1e-12), lambda, Ra, Rd, nullptr,
                        nullptr);
  cable_internal_damped(x1, x2, pull.head<3>(), pull.tail<3>(), EA, l * (1 + 1e-12), lambda, Rb, Rd, nullptr,
                        nullptr);
  EXPECT_GT(Ra.norm(), 0.0);
  EXPECT_LE((Ra - Rb).norm(), 1e-9 * Ra.norm());
  // λ = 0: cable_internal.
  CableVec R0, R_el;
  CableMat K0, K_el;
  cable_internal_damped(x1, x2, v.head<3>(), v.tail<3>(), EA, 0.98 * l, 0.0, R0, Rd, &K0, nullptr);
  cable_internal(x1, x2, EA, 0.98 * l, R_el, &K_el);
  EXPECT_LE((R0 - R_el).norm(), 1e-14 * R_el.norm());
  EXPECT_LE((K0 - K_el).norm(), 1e-14 * K_el.norm());
}

TEST(Cable, ABarCarriesCompressionWithItsExactTangent) {
  // tension_only = false: S = EA ε in both signs. Compressed (L0 > l): the end forces push the
  // nodes apart with N = EA ε l/L0 < 0, R = ∂Π/∂x with Π = ½ EA L0 ε², K = ∂R/∂x (finite
  // differences), whose geometric part (S/L0) I is negative. In tension it is the cable.
  const double EA = test::kE * test::kCableArea;
  const Vec3 x1(0.1, -0.2, 0.3), x2(0.7, 0.2, -0.1);
  const double l = (x2 - x1).norm();
  const Vec3 e = (x2 - x1) / l;
  for (const double L0 : {1.02 * l, l, 0.98 * l}) {
    CableVec R, Rp, Rm;
    CableMat K, K_fd;
    const auto c = cable_internal(x1, x2, EA, L0, R, &K, false);
    EXPECT_TRUE(c.carries_force);
    const double eps = (l * l - L0 * L0) / (2 * L0 * L0);
    EXPECT_NEAR(R.tail<3>().dot(e), EA * eps * l / L0, 1e-12 * EA);
    EXPECT_LE((R.head<3>() + R.tail<3>()).norm(), 1e-12 * EA);
    const double h = 1e-7;
    double scale = 0;
    for (int j = 0; j < 6; ++j) {
      Vec3 p1 = x1, p2 = x2, m1 = x1, m2 = x2;
      (j < 3 ? p1 : p2)[j % 3] += h;
      (j < 3 ? m1 : m2)[j % 3] -= h;
      const double Pp = cable_internal(p1, p2, EA, L0, Rp, nullptr, false).energy;
      const double Pm = cable_internal(m1, m2, EA, L0, Rm, nullptr, false).energy;
      EXPECT_NEAR(R[j], (Pp - Pm) / (2 * h), 1e-6 * EA) << "L0/l " << L0 / l << " R_" << j;
      K_fd.col(j) = (Rp - Rm) / (2 * h);
      scale = std::max(scale, K_fd.col(j).cwiseAbs().maxCoeff());
    }
    EXPECT_LE((K - K_fd).cwiseAbs().maxCoeff(), 1e-6 * scale) << "L0/l " << L0 / l;
    if (L0 > l) {
      EXPECT_LT(c.tension, 0.0);
      EXPECT_LT(K(1, 1) - (EA / (L0 * L0 * L0)) * (x2 - x1)[1] * (x2 - x1)[1], 0.0);  // (S/L0) < 0
      CableVec Rc;
      EXPECT_FALSE(cable_internal(x1, x2, EA, L0, Rc, nullptr).carries_force);  // the cable: slack
    } else if (L0 < l) {
      CableVec Rc;
      CableMat Kc;
      cable_internal(x1, x2, EA, L0, Rc, &Kc);
      EXPECT_EQ(R, Rc);
      EXPECT_EQ(K, Kc);
    }
  }
  // With Kelvin–Voigt damping: the total force S = EA (ε + λ ε̇) has no cutoff; ∂/∂x, ∂/∂v exact.
  CableVec v;
  v << 0.3, -1.2, 0.7, -0.4, 0.9, 1.1;
  expect_damped_cable_ok(x1, x2, v, EA, 1.02 * l, 1e-3, true, "bar, compressed", false);
  expect_damped_cable_ok(x1, x2, CableVec(-v), EA, 1.02 * l, 1e-3, true, "bar, compressed, reversed", false);
}

/// The laws every element state is checked with (St Venant–Kirchhoff; the tension field without
/// and with a residual stiffness, which gives the slack state a tangent) and three deformation
/// gradients: stretched (taut), sheared with lateral compression (SVK compressed; tension field
/// wrinkled) and shrunk (slack).
struct LawsAndStates {
  const StVenantKirchhoff svk{test::kE, test::kNu, test::kH};
  const TensionFieldMembrane tf{test::kE, test::kNu, test::kH},
      tf_residual{test::kE, test::kNu, test::kH, 0.1};
  Mat3 taut = Mat3::Identity(), wrinkled = Mat3::Identity(), slack = 0.98 * Mat3::Identity();
  LawsAndStates() {
    taut(0, 0) = 1.02, taut(1, 1) = 1.01, taut(0, 1) = 0.004;
    wrinkled(0, 0) = 1.02, wrinkled(1, 1) = 0.97, wrinkled(0, 1) = 0.01;
  }
  std::array<const MembraneMaterial*, 3> laws() const { return {&svk, &tf, &tf_residual}; }
  std::array<const Mat3*, 3> states() const { return {&taut, &wrinkled, &slack}; }
  /// The tension field without residual stiffness, slack: no force, no stiffness at all.
  bool carries_nothing(const MembraneMaterial* law, const Mat3* F) const { return law == &tf && F == &slack; }
};

/// One element, reference corners Y in a tilted plane (a non-rectangular quad4 or a scalene tri3),
/// deformed by F plus a random displacement of `jitter` (out of plane too) drawn from `gen`.
template <int NN>
std::pair<MembraneGeometry<NN>, std::array<Vec3, NN>> tilted_element(const Mat3& F, double jitter,
                                                                     std::mt19937& gen, const char* what) {
  std::array<Vec3, NN> Y;
  if constexpr (NN == 4)
    Y = {Vec3(0, 0, 0), Vec3(0.3, 0.02, 0.01), Vec3(0.32, 0.25, -0.02), Vec3(-0.01, 0.27, 0.0)};
  else
    Y = {Vec3(0, 0, 0), Vec3(0.3, 0.02, 0.01), Vec3(0.05, 0.26, -0.02)};
  std::normal_distribution<double> nd;
  std::array<Vec3, NN> x;
  for (int a = 0; a < NN; ++a) x[a] = F * Y[a] + jitter * Vec3(nd(gen), nd(gen), nd(gen));
  return {MembraneGeometry<NN>::make(Y, what), x};
}

/// K = ∂R/∂x of tilted_element against central differences, so the tangent built from its upper
/// triangle (mirrored, docs/performance.md §4) is the derivative in both triangles.
template <int NN>
void expect_element_tangent_from_upper_triangle_exact(const MembraneMaterial& law, const Mat3& F,
                                                      double jitter, unsigned seed, const char* what) {
  std::mt19937 gen(seed);
  const auto [g, x] = tilted_element<NN>(F, jitter, gen, what);
  MembraneVec<NN> R, Rp, Rm;
  MembraneMat<NN> K, K_fd;
  membrane_internal<NN>(g, law, x, R, &K);
  ASSERT_GT(K.cwiseAbs().maxCoeff(), 0.0) << what;
  const double h = 1e-7;
  for (int j = 0; j < 3 * NN; ++j) {
    std::array<Vec3, NN> xp = x, xm = x;
    xp[j / 3][j % 3] += h;
    xm[j / 3][j % 3] -= h;
    membrane_internal<NN>(g, law, xp, Rp, nullptr);
    membrane_internal<NN>(g, law, xm, Rm, nullptr);
    K_fd.col(j) = (Rp - Rm) / (2 * h);
  }
  EXPECT_LE((K - K_fd).cwiseAbs().maxCoeff(), 1e-6 * K.cwiseAbs().maxCoeff()) << what << "\n" << K - K_fd;
}

TEST(Membrane, ElementTangentFromItsUpperTriangleIsTheDerivativeOfTheForce) {
  // Every law in every state (LawsAndStates), each with a random out-of-plane jitter: the
  // material part Bᵀ D B needs a symmetric D, the geometric part is symmetric by construction.
  const LawsAndStates cases;
  unsigned seed = 1;
  for (const MembraneMaterial* law : cases.laws())
    for (const Mat3* F : cases.states()) {
      if (cases.carries_nothing(law, F)) continue;  // tf_residual covers the slack state
      expect_element_tangent_from_upper_triangle_exact<4>(*law, *F, 1e-3, ++seed, "quad4");
      expect_element_tangent_from_upper_triangle_exact<3>(*law, *F, 1e-3, ++seed, "tri3");
      // D itself, bit for bit: the element mirrors Bᵀ D B's upper triangle.
      const Vec3 e(0.5 * (F->col(0).squaredNorm() - 1), 0.5 * (F->col(1).squaredNorm() - 1),
                   F->col(0).dot(F->col(1)));
      Vec3 n;
      Mat3 D;
      law->evaluate(Mat2::Identity(), e, n, D);
      EXPECT_GT(D.cwiseAbs().maxCoeff(), 0.0) << law->name();
      EXPECT_TRUE(D == D.transpose()) << law->name() << "\n" << D;
    }
}

TEST(Membrane, ResidualWithAndWithoutItsTangentAgreeBitForBit) {
  // The residual path asks the law for n alone (MembraneMaterial::stress) and the tangent path for
  // n and D (evaluate): the same force and energy, bit for bit, in every state of every law, with
  // and without Kelvin–Voigt damping (a Newton iteration that asks for g alone must see the g of
  // the iteration that asked for both).
  const LawsAndStates cases;
  auto check = [&]<int NN>(std::integral_constant<int, NN>, const MembraneMaterial& law, const Mat3& F,
                           unsigned seed) {
    std::mt19937 gen(seed);
    const auto [g, x] = tilted_element<NN>(F, 1e-3, gen, "element");
    std::normal_distribution<double> nd;
    MembraneVec<NN> v;
    for (int k = 0; k < 3 * NN; ++k) v[k] = 0.1 * nd(gen);
    MembraneVec<NN> R_K, R, damp_K, damp;
    MembraneMat<NN> K, Kv;
    const double W_K = membrane_internal<NN>(g, law, x, R_K, &K),
                 W = membrane_internal<NN>(g, law, x, R, nullptr);
    if (!cases.carries_nothing(&law, &F)) {
      EXPECT_GT(R.norm() + std::abs(W), 0.0) << law.name();
    }
    EXPECT_EQ(W_K, W) << law.name() << " NN " << NN;
    EXPECT_TRUE(R_K == R) << law.name() << " NN " << NN << ": " << (R_K - R).transpose();
    EXPECT_EQ(W, membrane_energy<NN>(g, law, x)) << law.name();
    const double Wd_K = membrane_internal_damped<NN>(g, law, x, v, 0.01, R_K, damp_K, &K, &Kv, true);
    const double Wd = membrane_internal_damped<NN>(g, law, x, v, 0.01, R, damp, nullptr, nullptr, true);
    EXPECT_EQ(Wd_K, Wd) << law.name();
    EXPECT_TRUE(R_K == R && damp_K == damp) << law.name() << " NN " << NN << " damped";
  };
  unsigned seed = 11;
  for (const MembraneMaterial* law : cases.laws())
    for (const Mat3* F : cases.states()) {
      check(std::integral_constant<int, 3>{}, *law, *F, ++seed);
      check(std::integral_constant<int, 4>{}, *law, *F, ++seed);
    }
}

}  // namespace
}  // namespace para

namespace para {
namespace {

/// Two elements' scalar R − F (membrane_internal, then membrane_pressure subtracted where loaded)
/// and strain energy, against membrane_lanes_residual's two lanes, bit for bit: the lane kernel
/// repeats the scalar kernels' IEEE operations in their order.
template <int NN>
void expect_lanes_are_the_scalar_kernels(const MembraneMaterial& law0, const MembraneMaterial& law1,
                                         const std::array<std::array<Vec3, NN>, 2>& x,
                                         const std::array<MembraneGeometry<NN>, 2>& g,
                                         std::array<double, 2> p, std::array<bool, 2> loaded,
                                         const std::array<MembraneVec<NN>, 2>& v, const std::string& what) {
  const MembraneLaneRule<NN> rule = MembraneLaneRule<NN>::of(g[0]);
  ASSERT_TRUE(rule.matches(g[0]) && rule.matches(g[1])) << what;
  const auto pair = MembraneLanePair<NN>::of(g[0], law0, g[1], law1);
  ASSERT_TRUE(pair) << what;
  EXPECT_EQ(pair->tension_field, law0.name() == "tension_field") << what;
  std::array<std::array<Lanes, 3>, NN> xl;
  for (int N = 0; N < NN; ++N)
    for (int i = 0; i < 3; ++i) xl[N][i] = Lanes{x[0][N][i], x[1][N][i]};
  std::array<Lanes, 3 * NN> RL, FL, RL_W, FL_W;
  Lanes W;
  const LaneMask mask = {loaded[0] ? -1L : 0L, loaded[1] ? -1L : 0L};
  const Lanes pl = {p[0], p[1]};
  // Kelvin–Voigt damping (λ = 0.01 s), with and without the energy: R, R_damp, F and W.
  std::array<std::array<Lanes, 3>, NN> vl;
  for (int N = 0; N < NN; ++N)
    for (int i = 0; i < 3; ++i) vl[N][i] = Lanes{v[0][3 * N + i], v[1][3 * N + i]};
  const double lambda = 0.01;
  std::array<Lanes, 3 * NN> RD, FD, RD_W, FD_W, damp_L, damp_L_W;
  Lanes WD;
  const LaneDamping<NN> damping{&vl, lambda, &damp_L}, damping_W{&vl, lambda, &damp_L_W};
  if (pair->tension_field) {
    membrane_lanes_residual<NN, false, true>(rule, *pair, xl, pl, mask, RL, FL);
    membrane_lanes_residual<NN, true, true>(rule, *pair, xl, pl, mask, RL_W, FL_W, &W);
    membrane_lanes_residual<NN, false, true, true>(rule, *pair, xl, pl, mask, RD, FD, nullptr, damping);
    membrane_lanes_residual<NN, true, true, true>(rule, *pair, xl, pl, mask, RD_W, FD_W, &WD, damping_W);
  } else {
    membrane_lanes_residual<NN>(rule, *pair, xl, pl, mask, RL, FL);
    membrane_lanes_residual<NN, true>(rule, *pair, xl, pl, mask, RL_W, FL_W, &W);
    membrane_lanes_residual<NN, false, false, true>(rule, *pair, xl, pl, mask, RD, FD, nullptr, damping);
    membrane_lanes_residual<NN, true, false, true>(rule, *pair, xl, pl, mask, RD_W, FD_W, &WD, damping_W);
  }
  const MembraneMaterial* law[2] = {&law0, &law1};
  for (int k = 0; k < 2; ++k) {
    MembraneVec<NN> R, F, Rd, damp;
    const double energy = membrane_internal<NN>(g[k], *law[k], x[k], R, nullptr);
    const double energy_d =
        membrane_internal_damped<NN>(g[k], *law[k], x[k], v[k], lambda, Rd, damp, nullptr, nullptr, true);
    if (loaded[k]) {
      membrane_pressure<NN>(g[k], p[k], x[k], F, nullptr);
      R -= F;
      Rd -= F;
    }
    auto same = [](double a, double b) { return test::same_bits(a, b); };
    const std::string at = what + " NN " + std::to_string(NN) + " lane " + std::to_string(k);
    for (int j = 0; j < 3 * NN; ++j) {
      EXPECT_TRUE(same(RL[j][k], R[j])) << at << " R " << j << ": " << RL[j][k] << " vs " << R[j];
      EXPECT_TRUE(same(RL_W[j][k], R[j])) << at << " R with W " << j;
      EXPECT_TRUE(same(RD[j][k], Rd[j]) && same(RD_W[j][k], Rd[j]))
          << at << " damped R " << j << ": " << RD[j][k] << " vs " << Rd[j];
      EXPECT_TRUE(same(damp_L[j][k], damp[j]) && same(damp_L_W[j][k], damp[j])) << at << " R_damp " << j;
      if (loaded[k]) {
        EXPECT_TRUE(same(FL[j][k], F[j]) && same(FL_W[j][k], F[j]) && same(FD[j][k], F[j]))
            << at << " F " << j;
      }
    }
    EXPECT_TRUE(same(W[k], energy)) << at << " W: " << W[k] << " vs " << energy;
    EXPECT_TRUE(same(WD[k], energy_d)) << at << " damped W";
  }
}

/// Two elements' scalar R − F and K = c_u (K_int − K_p) as the model's element pass forms them
/// (membrane_internal with K, K *= c_u, then membrane_pressure subtracted where loaded: R − F, K −
/// c_u K_p with the load stiffness), against membrane_lanes_tangent's two lanes, bit for bit.
template <int NN>
void expect_lane_tangent_is_the_scalar_kernels(const MembraneMaterial& law0, const MembraneMaterial& law1,
                                               const std::array<std::array<Vec3, NN>, 2>& x,
                                               const std::array<MembraneGeometry<NN>, 2>& g,
                                               std::array<double, 2> p, std::array<bool, 2> loaded,
                                               double c_u, bool load_stiffness, const std::string& what) {
  const MembraneLaneRule<NN> rule = MembraneLaneRule<NN>::of(g[0]);
  const auto pair = MembraneLanePair<NN>::of(g[0], law0, g[1], law1);
  ASSERT_TRUE(pair) << what;
  std::array<std::array<Lanes, 3>, NN> xl;
  for (int N = 0; N < NN; ++N)
    for (int i = 0; i < 3; ++i) xl[N][i] = Lanes{x[0][N][i], x[1][N][i]};
  std::array<Lanes, 3 * NN> RL, FL;
  std::array<Lanes, 9 * NN * NN> KL;
  Lanes W;
  const LaneMask mask = {loaded[0] ? -1L : 0L, loaded[1] ? -1L : 0L};
  membrane_lanes_tangent<NN>(rule, *pair, {&law0, &law1}, xl, Lanes{p[0], p[1]}, mask, c_u, load_stiffness,
                             RL, FL, KL, &W);
  const MembraneMaterial* law[2] = {&law0, &law1};
  for (int k = 0; k < 2; ++k) {
    MembraneVec<NN> R, F;
    MembraneMat<NN> K, Kp;
    const double energy = membrane_internal<NN>(g[k], *law[k], x[k], R, &K);
    K *= c_u;
    if (loaded[k]) {
      membrane_pressure<NN>(g[k], p[k], x[k], F, load_stiffness ? &Kp : nullptr);
      R -= F;
      if (load_stiffness) K.noalias() -= c_u * Kp;
    }
    // K's NaNs are compared as NaN, not by sign: K − c_u (−v) may be compiled as K + c_u v and an
    // operation on two NaNs passes on the one its machine instruction takes first, which is the
    // compiler's choice (the kernels' arithmetic is the same). R, F and W are compared bit for bit.
    auto same = [](double a, double b) { return test::same_bits(a, b); };
    auto same_K = [](double a, double b) {
      return test::same_bits(a, b) || (std::isnan(a) && std::isnan(b));
    };
    const std::string at = what + " NN " + std::to_string(NN) + " lane " + std::to_string(k) +
                           (load_stiffness ? "" : " without the load stiffness");
    for (int j = 0; j < 3 * NN; ++j) {
      EXPECT_TRUE(same(RL[j][k], R[j])) << at << " R " << j << ": " << RL[j][k] << " vs " << R[j];
      if (loaded[k]) {
        EXPECT_TRUE(same(FL[j][k], F[j])) << at << " F " << j;
      }
      for (int i = 0; i < 3 * NN; ++i)
        EXPECT_TRUE(same_K(KL[static_cast<std::size_t>(i + 3 * NN * j)][k], K(i, j)))
            << at << " K " << i << ", " << j << ": " << KL[static_cast<std::size_t>(i + 3 * NN * j)][k]
            << " vs " << K(i, j);
    }
    EXPECT_TRUE(same(W[k], energy)) << at << " W: " << W[k] << " vs " << energy;
  }
}

TEST(Membrane, TwoLanesAreTheScalarKernelsBitForBit) {
#ifdef __FMA__
  GTEST_SKIP() << "bit for bit only without FMA contraction (the portable build): PARA_NATIVE contracts the "
                  "scalar and the lane paths differently";
#endif
  // Random shapes and states for St Venant–Kirchhoff pairs and tension-field pairs (with and
  // without residual stiffness; two sets of E, ν, h per kind, the two lanes' laws differing): taut,
  // wrinkled and slack elements, lanes in different states, prestretched meshes, a loaded and an
  // unloaded lane, a pressure of either sign, an element at its mesh positions; a NaN position in
  // one lane stays in that lane, and an unloaded lane whose force overflows keeps it (R, not
  // R − 0 · ∞); each also with Kelvin–Voigt damping. A St Venant–Kirchhoff element and a
  // tension-field element make no pair.
  const StVenantKirchhoff a(2.0e6, 0.3, 1e-3), b(0.207e9, 0.14, 3.048e-5);
  const TensionFieldMembrane tf_a(2.0e6, 0.3, 1e-3), tf_b(0.207e9, 0.14, 3.048e-5, 0.1);
  const std::array<std::pair<const MembraneMaterial*, const MembraneMaterial*>, 4> laws = {
      {{&a, &b}, {&b, &b}, {&tf_a, &tf_b}, {&tf_b, &tf_b}}};
  std::mt19937 gen(7);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(-1.0, 1.0);
  int states[3] = {0, 0, 0};  // tension-field lanes seen taut, wrinkled, slack
  auto run = [&]<int NN>(std::integral_constant<int, NN>) {
    for (int trial = 0; trial < 400; ++trial) {
      std::array<MembraneGeometry<NN>, 2> g;
      std::array<std::array<Vec3, NN>, 2> x;
      for (int k = 0; k < 2; ++k) {
        std::array<Vec3, NN> Y;
        if constexpr (NN == 4)
          Y = {Vec3(0, 0, 0), Vec3(0.3, 0.02, 0.01), Vec3(0.32, 0.25, -0.02), Vec3(-0.01, 0.27, 0.0)};
        else
          Y = {Vec3(0, 0, 0), Vec3(0.3, 0.02, 0.01), Vec3(0.05, 0.26, -0.02)};
        for (auto& y : Y) y += 0.03 * Vec3(nd(gen), nd(gen), nd(gen));
        // Stretched equally in every direction (x = λ Q Y, or a prestretched element at its mesh
        // positions): E1 = E2 up to round-off.
        const bool at_mesh = trial == 5, equibiaxial = trial >= 10 && trial < 200 && trial % 4 >= 2;
        const double prestretch = trial % 3 == 0 || at_mesh ? 1.0 + 0.002 * (trial % 7 + 1) : 1.0;
        g[k] = MembraneGeometry<NN>::make(Y, "element", prestretch);
        // In-plane stretches of either sign: both > 1 (taut), one < 1 (wrinkled), both < 1 (slack).
        Mat3 F = Mat3::Identity();
        F(0, 0) += 0.03 * ud(gen), F(1, 1) += 0.03 * ud(gen), F(0, 1) += 0.01 * ud(gen);
        F(2, 0) += 0.01 * ud(gen);
        if (equibiaxial)
          F = (1.001 + 0.01 * (ud(gen) + 1)) *
              Eigen::AngleAxisd(3 * ud(gen), Vec3(nd(gen), nd(gen), nd(gen)).normalized()).toRotationMatrix();
        for (int N = 0; N < NN; ++N)
          x[k][N] = (at_mesh       ? Y[N]
                     : equibiaxial ? Vec3(F * Y[N])
                                   : Vec3(F * Y[N] + 1e-4 * Vec3(nd(gen), nd(gen), nd(gen))));
      }
      // A NaN position: in a tension-field lane without residual stiffness (trial 6: n = 0 there, not
      // (1 − 0) 0 + 0 · NaN) and in one with it (trial 7).
      if (trial == 6 || trial == 7) x[trial - 6][2][1] = std::numeric_limits<double>::quiet_NaN();
      if (trial == 9)  // an unloaded lane whose force overflows to ±∞ and whose normal to ∞ (0 · ∞ = NaN)
        for (auto& xN : x[0]) xN *= 1e160;
      const std::array<double, 2> p = {trial % 2 ? 40.0 * nd(gen) : 0.0, 250.0 * nd(gen)};
      const std::array<bool, 2> loaded = {trial % 4 != 1, trial % 4 != 2};
      const auto [law0, law1] = laws[static_cast<std::size_t>(trial % 4)];
      if (law0->name() == "tension_field")
        for (int k = 0; k < 2; ++k) {
          const auto& tf = dynamic_cast<const TensionFieldMembrane&>(k == 0 ? *law0 : *law1);
          const auto& pt = g[k].stiffness[0];
          Vec3 g1 = Vec3::Zero(), g2 = Vec3::Zero();
          for (int N = 0; N < NN; ++N) g1 += pt.dH(N, 0) * x[k][N], g2 += pt.dH(N, 1) * x[k][N];
          const Vec3 e(0.5 * (g1.dot(g1) - pt.A(0, 0)), 0.5 * (g2.dot(g2) - pt.A(1, 1)),
                       g1.dot(g2) - pt.A(0, 1));
          const auto state = tf.state(pt.A_contra, e);
          ++states[state == TensionFieldMembrane::State::taut       ? 0
                   : state == TensionFieldMembrane::State::wrinkled ? 1
                                                                    : 2];
        }
      std::array<MembraneVec<NN>, 2>
          v;  // velocities for the Kelvin–Voigt variant: strain rates of either sign
      for (auto& vk : v) vk = MembraneVec<NN>::NullaryExpr([&] { return 0.5 * nd(gen); });
      expect_lanes_are_the_scalar_kernels<NN>(*law0, *law1, x, g, p, loaded, v,
                                              "trial " + std::to_string(trial));
      expect_lane_tangent_is_the_scalar_kernels<NN>(*law0, *law1, x, g, p, loaded, 0.25 + ud(gen) * ud(gen),
                                                    trial % 3 != 1, "trial " + std::to_string(trial));
    }
    std::array<MembraneGeometry<NN>, 2> g;
    EXPECT_FALSE((MembraneLanePair<NN>::of(g[0], a, g[1], tf_a))) << "a mixed pair";
  };
  run(std::integral_constant<int, 3>{});
  run(std::integral_constant<int, 4>{});
  for (int k = 0; k < 3; ++k) EXPECT_GE(states[k], 40) << "state " << k;
}

}  // namespace
}  // namespace para
