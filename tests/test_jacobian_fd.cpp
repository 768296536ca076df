// Central finite-difference checks of J = c_u ∂r/∂u + c_v ∂r/∂v + c_a ∂r/∂a for every element and
// load term and for an assembled model mixing all of them (docs/formulation.md §7), at random
// non-trivial states: large rotations, stretched and compressed membranes, taut and slack cables,
// and with stiffness-proportional (Kelvin–Voigt) damping λ > 0, whose u-derivative J includes.
// FD step: h_j = 1e-6 (1 + |x_j|) in m for u and in m/s for v; r is linear in a, so for a the
// step is 0.1 (1 + |a_j|) m/s², which only keeps round-off (ε |r| / h) small.
// Pass: max |J_fd − J| ≤ 1e-6 max |J_fd|, and every FD entry above 1e-9 max |J_fd| has a slot.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "demo_scene.hpp"
#include "para/fe/jacobian_check.hpp"
#include "para/fe/material.hpp"
#include "scenes.hpp"

namespace para {
namespace {

using verify::Wrt;

constexpr double kTol = 1e-6;

struct Probe {
  Vec u, v, a;
};

/// Random state: every node rotated by `angle` about a random axis, stretched by F, moved and
/// jittered; random velocities of size `speed`.
Probe random_state(const StructuralModel& m, std::mt19937& gen, const Mat3& F, double angle, double speed,
                   double jitter = 0.01) {
  std::normal_distribution<double> nd;
  const Mat3 Q = verify::random_rotation(gen, angle);
  const Vec3 c(nd(gen), nd(gen), nd(gen));
  Eigen::Matrix3Xd x(3, m.n_nodes());
  for (int N = 0; N < m.n_nodes(); ++N)
    x.col(N) = Q * (F * m.scene().nodes[N]) + c + jitter * Vec3(nd(gen), nd(gen), nd(gen));
  Probe p;
  p.u = verify::displacement_for(m, x);
  p.v = Vec::NullaryExpr(m.n_dofs(), [&] { return speed * nd(gen); });
  p.a = Vec::NullaryExpr(m.n_dofs(), [&] { return 10.0 * nd(gen); });
  return p;
}

void expect_jacobian_ok(const StructuralModel& m, double t, const Probe& p, const std::string& what,
                        bool load_stiffness = true) {
  for (Wrt w : {Wrt::U, Wrt::V, Wrt::A}) {
    const auto rep =
        verify::check_jacobian(m, t, p.u, p.v, p.a, w, w == Wrt::A ? 0.1 : 1e-6, 1e-9, load_stiffness);
    const char* name = w == Wrt::U ? "c_u" : (w == Wrt::V ? "c_v" : "c_a");
    EXPECT_LE(rep.rel_error, kTol) << what << " " << name << " worst " << rep.worst << " scale " << rep.scale;
    EXPECT_EQ(rep.missing_slots, 0) << what << " " << name;
  }
  // The combined call is the linear combination of the three, and residual_and_jacobian agrees.
  const JacobianCoeffs c{0.7, 13.0, 410.0, load_stiffness};
  PatternMatrix J(m.pattern()), Ju(m.pattern()), Jv(m.pattern()), Ja(m.pattern());
  Vec r1(m.n_dofs()), r2(m.n_dofs());
  ASSERT_EQ(m.residual_and_jacobian(t, p.u, p.v, p.a, c, r1, J), Status::Ok);
  m.jacobian(t, p.u, p.v, p.a, {1, 0, 0, load_stiffness}, Ju);
  m.jacobian(t, p.u, p.v, p.a, {0, 1, 0, load_stiffness}, Jv);
  m.jacobian(t, p.u, p.v, p.a, {0, 0, 1, load_stiffness}, Ja);
  m.residual(t, p.u, p.v, p.a, r2);
  const MatX comb = c.c_u * Ju.to_dense() + c.c_v * Jv.to_dense() + c.c_a * Ja.to_dense();
  EXPECT_LE((J.to_dense() - comb).cwiseAbs().maxCoeff(), 1e-12 * comb.cwiseAbs().maxCoeff()) << what;
  EXPECT_LE((r1 - r2).cwiseAbs().maxCoeff(), 1e-12 * (1 + r2.cwiseAbs().maxCoeff())) << what;
}

Mat3 stretch(double a, double b, double shear) {
  Mat3 F = Mat3::Identity();
  F(0, 0) = a;
  F(1, 1) = b;
  F(0, 1) = shear;
  return F;
}

TEST(JacobianFd, Triangle) {
  Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(0.3, 0, 0), Vec3(0.1, 0.25, 0.05)});
  s.membranes.push_back({{0, 1, 2}, 0});
  const StructuralModel m(s);
  std::mt19937 gen(11);
  expect_jacobian_ok(m, 0, random_state(m, gen, stretch(1.06, 0.97, 0.03), 2.1, 1.0), "stretched/compressed");
  expect_jacobian_ok(m, 0, random_state(m, gen, stretch(0.93, 0.95, -0.02), 0.8, 1.0), "compressed");
  expect_jacobian_ok(m, 0, random_state(m, gen, stretch(1.2, 1.1, 0.1), 3.0, 1.0, 0.03), "large strain");
}

TEST(JacobianFd, Quadrilateral) {
  Scene s = test::bare_scene(
      {Vec3(0, 0, 0), Vec3(0.3, -0.02, 0.01), Vec3(0.35, 0.27, -0.03), Vec3(-0.03, 0.22, 0)});
  s.membranes.push_back({{0, 1, 2, 3}, 0});
  const StructuralModel m(s);
  std::mt19937 gen(12);
  expect_jacobian_ok(m, 0, random_state(m, gen, stretch(1.04, 0.98, 0.05), 1.7, 1.0), "stretched/compressed");
  expect_jacobian_ok(m, 0, random_state(m, gen, stretch(0.96, 0.94, 0.0), 2.9, 1.0), "compressed");
}

TEST(JacobianFd, CablesTautAndSlack) {
  // Chain of three cables: taut (L0 < l), slack (L0 > l), taut.
  Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(0.5, 0.1, 0), Vec3(1.0, 0.0, 0.2), Vec3(1.4, 0.3, 0.1)});
  std::mt19937 gen(13);
  Probe p;
  {
    // Positions first, then cut lengths relative to them so the slack/taut states are well away
    // from the kink at ε = 0 (the FD steps never cross it).
    s.cables.push_back({{0, 1}, 0, 1.0, -1});
    s.cables.push_back({{1, 2}, 0, 1.0, -1});
    s.cables.push_back({{2, 3}, 0, 1.0, -1});
    const StructuralModel m0(s);
    p = random_state(m0, gen, Mat3::Identity(), 2.4, 1.0, 0.05);
    Eigen::Matrix3Xd x;
    m0.positions(0.0, p.u, x);
    const double factor[3] = {0.97, 1.05, 0.9};
    for (int k = 0; k < 3; ++k) s.cables[k].cut_length = factor[k] * (x.col(k + 1) - x.col(k)).norm();
  }
  const StructuralModel m(s);
  expect_jacobian_ok(m, 0, p, "cables");
  // All slack: J_u is exactly zero and must stay so.
  for (auto& c : s.cables) c.cut_length *= 1.2;
  const StructuralModel slack(s);
  PatternMatrix J(slack.pattern());
  slack.jacobian(0, p.u, p.v, p.a, {1, 0, 0}, J);
  EXPECT_EQ(J.to_dense().cwiseAbs().maxCoeff(), 0.0);
}

/// A slightly warped quadrilateral (element 0) beside a triangle (element 1), no pressure yet.
Scene quad_and_triangle() {
  Scene s = test::bare_scene(
      {Vec3(0, 0, 0), Vec3(0.3, 0, 0), Vec3(0.32, 0.3, 0.04), Vec3(0, 0.28, 0), Vec3(0.55, 0.12, 0.02)});
  s.membranes.push_back({{0, 1, 2, 3}, 0});
  s.membranes.push_back({{1, 4, 2}, 0});
  return s;
}

TEST(JacobianFd, FollowerPressureTriangleAndQuad) {
  Scene s = quad_and_triangle();
  s.pressure_groups.push_back({"canopy", {0, 1}, 120.0, TimeFunction::ramp(0, 0.2, 1, 1.0)});
  const StructuralModel m(s);
  std::mt19937 gen(14);
  const Probe p = random_state(m, gen, stretch(1.02, 0.99, 0.04), 1.3, 1.0, 0.03);
  expect_jacobian_ok(m, 0.6, p, "pressure");

  // The load stiffness alone, with the membrane stiffness subtracted: the pressure part must be
  // nonzero and nonsymmetric, and load_stiffness = false removes exactly it.
  PatternMatrix with(m.pattern()), without(m.pattern());
  m.jacobian(0.6, p.u, p.v, p.a, {1, 0, 0, true}, with);
  m.jacobian(0.6, p.u, p.v, p.a, {1, 0, 0, false}, without);
  const MatX Kp = without.to_dense() - with.to_dense();  // = ∂F_p/∂u
  EXPECT_GT(Kp.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_GT((Kp - Kp.transpose()).cwiseAbs().maxCoeff(), 1e-3 * Kp.cwiseAbs().maxCoeff());
  Scene no_p = s;
  no_p.pressure_groups.clear();
  const StructuralModel m2(no_p);
  PatternMatrix K(m2.pattern());
  m2.jacobian(0.6, p.u, p.v, p.a, {1, 0, 0}, K);
  EXPECT_LE((K.to_dense() - without.to_dense()).cwiseAbs().maxCoeff(),
            1e-12 * K.to_dense().cwiseAbs().maxCoeff());
}

// A face's pressure is taken in its element's pass (one gather, one scatter with the element's
// own force and tangent); an element in a second group takes that group's in a pass of its own.
// Element 0 in two groups (120 and −50 Pa) must load and stiffen as one group of 70 Pa, the
// Jacobian of both passes must match finite differences, and with Kelvin–Voigt damping (the
// element pass's damped branch) and a Jacobian scaled by c_u ≠ 1 the two scenes must agree too.
TEST(JacobianFd, FacePressureInTwoGroupsIsTheirSum) {
  Scene two = quad_and_triangle();
  two.pressure_groups.push_back({"both", {0, 1}, 120.0, TimeFunction::ramp(0, 0.2, 1, 1.0)});
  two.pressure_groups.push_back({"quad", {0}, -50.0, TimeFunction::ramp(0, 0.2, 1, 1.0)});
  Scene one = two;
  one.pressure_groups = {{"quad", {0}, 70.0, TimeFunction::ramp(0, 0.2, 1, 1.0)},
                         {"triangle", {1}, 120.0, TimeFunction::ramp(0, 0.2, 1, 1.0)}};
  for (const double lambda : {0.0, 0.02}) {
    two.damping.lambda = one.damping.lambda = lambda;
    const StructuralModel m_two(two), m_one(one);
    std::mt19937 gen(31);
    const Probe p = random_state(m_two, gen, stretch(1.03, 0.98, 0.05), 0.9, 1.0, 0.03);
    expect_jacobian_ok(m_two, 0.6, p, "pressure in two groups");
    Vec r_two(m_two.n_dofs()), r_one(m_one.n_dofs());
    m_two.residual(0.6, p.u, p.v, p.a, r_two);
    m_one.residual(0.6, p.u, p.v, p.a, r_one);
    EXPECT_LE((r_two - r_one).cwiseAbs().maxCoeff(), 1e-12 * r_one.cwiseAbs().maxCoeff())
        << "lambda " << lambda;
    Scene no_p = one;
    no_p.pressure_groups.clear();
    Vec r_bare(m_one.n_dofs());
    StructuralModel(no_p).residual(0.6, p.u, p.v, p.a, r_bare);
    // The pressure is there: ψ p A / 4 ≈ 0.68 · 120 Pa · 0.09 m² / 4 ≈ 1.8 N a node (its largest
    // component here 1.28 N).
    EXPECT_GT((r_one - r_bare).cwiseAbs().maxCoeff(), 0.5);
    for (const bool load_stiffness : {true, false}) {
      PatternMatrix J_two(m_two.pattern()), J_one(m_one.pattern());
      m_two.jacobian(0.6, p.u, p.v, p.a, {2.5, 0.7, 0.3, load_stiffness}, J_two);
      m_one.jacobian(0.6, p.u, p.v, p.a, {2.5, 0.7, 0.3, load_stiffness}, J_one);
      EXPECT_LE((J_two.to_dense() - J_one.to_dense()).cwiseAbs().maxCoeff(),
                1e-12 * J_one.to_dense().cwiseAbs().maxCoeff())
          << "lambda " << lambda << ", load stiffness " << load_stiffness;
    }
  }
}

TEST(JacobianFd, DragOnPointMassAndCables) {
  Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(0.4, 0.1, -0.9), Vec3(0.1, -0.2, -2.0)});
  s.cable_properties[0] = test::tape(0.004, 1.1);
  s.cables.push_back({{0, 1}, 0, 0.95, -1});
  s.cables.push_back({{1, 2}, 0, 1.3, -1});  // slack: drag still acts
  s.point_masses.push_back({2, 8.0, 0.6});
  s.air.density = 1.222;
  s.air.wind = Vec3(2.0, -1.0, 0.5);
  const StructuralModel m(s);
  std::mt19937 gen(15);
  expect_jacobian_ok(m, 0, random_state(m, gen, Mat3::Identity(), 1.9, 12.0, 0.02), "drag");
  // The drag force is felt: the v-Jacobian is not zero.
  const Probe p = random_state(m, gen, Mat3::Identity(), 0.4, 12.0, 0.02);
  EXPECT_GT(verify::check_jacobian(m, 0, p.u, p.v, p.a, Wrt::V).scale, 1.0);
}

TEST(JacobianFd, RayleighMassDampingAndGravityAndNodalLoads) {
  Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(0.3, 0, 0), Vec3(0.1, 0.25, 0.05), Vec3(0.3, 0.3, 0.1)});
  s.membranes.push_back({{0, 1, 2}, 0});
  s.cables.push_back({{2, 3}, 0, 0.2, -1});
  s.point_masses.push_back({3, 0.5, 0.0});
  s.schedules.push_back(TimeFunction::ramp(0, 1, 2, 3));
  s.nodal_loads.push_back({1, Vec3(1, 2, 3), 0});
  s.gravity = Vec3(0, 0, -9.81);
  s.damping.eta = TimeFunction::ramp(0, 4.0, 1, 0.5);
  const StructuralModel m(s);
  std::mt19937 gen(16);
  expect_jacobian_ok(m, 0.3, random_state(m, gen, stretch(1.03, 0.99, 0.01), 2.2, 2.0), "eta");
}

/// With λ > 0 the full J (the Kelvin–Voigt force's u- and v-derivatives, docs/formulation.md §6)
/// matches finite differences, and the damping changes J_u by more than the tolerance (so the
/// check sees its u-derivative). With load_stiffness = false (the symmetric linear solver) the
/// stiffness-only J_u is symmetric.
void expect_kelvin_voigt_exact(const Scene& s, const Probe& p, const std::string& what) {
  const StructuralModel m(s);
  expect_jacobian_ok(m, 0, p, what);
  const double scale = verify::fd_jacobian(m, 0, p.u, p.v, p.a, Wrt::U, 1e-6).cwiseAbs().maxCoeff();
  Scene undamped = s;
  undamped.damping.lambda = 0;
  const StructuralModel m0(undamped);
  PatternMatrix J(m.pattern()), J0(m0.pattern());
  m.jacobian(0, p.u, p.v, p.a, {1, 0, 0}, J);
  m0.jacobian(0, p.u, p.v, p.a, {1, 0, 0}, J0);
  EXPECT_GT((J.to_dense() - J0.to_dense()).cwiseAbs().maxCoeff(), 1e3 * kTol * scale)
      << what << ": the damping's u-derivative is negligible here";
  Scene bare = s;
  bare.pressure_groups.clear();
  bare.air.density = 0;
  const StructuralModel mb(bare);
  PatternMatrix Js(mb.pattern());
  mb.jacobian(0, p.u, p.v, p.a, {1, 0, 0, false}, Js);
  const MatX d = Js.to_dense();
  EXPECT_LE((d - d.transpose()).cwiseAbs().maxCoeff(), 1e-12 * d.cwiseAbs().maxCoeff())
      << what << ": symmetric";
}

TEST(JacobianFd, KelvinVoigtDampingIsExact) {
  // Demo scene: quads, triangles, taut tapes and slack lines (SVK), pressure, drag, λ = 2e-3 s.
  Scene s = demo_scene({.cells = 3, .line_segments = 2, .lambda = 2e-3});
  std::mt19937 gen(17);
  const Probe p = random_state(StructuralModel(s), gen, stretch(1.01, 1.005, 0.0), 0.7, 1.0, 0.002);
  expect_kelvin_voigt_exact(s, p, "demo scene");
}

TEST(JacobianFd, KelvinVoigtDampingSvkTriangleAndQuad) {
  Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(0.3, -0.02, 0.01), Vec3(0.35, 0.27, -0.03),
                              Vec3(-0.03, 0.22, 0), Vec3(0.55, 0.12, 0.02)});
  s.membranes.push_back({{0, 1, 2, 3}, 0});
  s.membranes.push_back({{1, 4, 2}, 0});
  s.damping.lambda = 1e-3;
  std::mt19937 gen(19);
  const StructuralModel m(s);
  expect_kelvin_voigt_exact(s, random_state(m, gen, stretch(1.04, 0.98, 0.05), 1.7, 1.0),
                            "svk stretched/compressed");
  expect_kelvin_voigt_exact(s, random_state(m, gen, stretch(0.96, 0.94, 0.0), 2.9, 1.0), "svk compressed");
}

TEST(JacobianFd, KelvinVoigtDampingCablesTautAndSlack) {
  // Taut, slack, taut chain (cut lengths set from the state, clear of the kink at ε = 0).
  Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(0.5, 0.1, 0), Vec3(1.0, 0.0, 0.2), Vec3(1.4, 0.3, 0.1)});
  for (int k = 0; k < 3; ++k) s.cables.push_back({{k, k + 1}, 0, 1.0, -1});
  s.damping.lambda = 1e-3;
  std::mt19937 gen(20);
  const Probe p = random_state(StructuralModel(s), gen, Mat3::Identity(), 2.4, 1.0, 0.05);
  Eigen::Matrix3Xd x;
  StructuralModel(s).positions(0.0, p.u, x);
  const double factor[3] = {0.97, 1.05, 0.9};
  for (int k = 0; k < 3; ++k) s.cables[k].cut_length = factor[k] * (x.col(k + 1) - x.col(k)).norm();
  expect_kelvin_voigt_exact(s, p, "cables");
  // All slack: no force, no damping, J_u exactly zero.
  for (auto& c : s.cables) c.cut_length *= 1.2;
  const StructuralModel slack(s);
  PatternMatrix J(slack.pattern());
  slack.jacobian(0, p.u, p.v, p.a, {1, 0, 0}, J);
  EXPECT_EQ(J.to_dense().cwiseAbs().maxCoeff(), 0.0);
}

TEST(JacobianFd, KelvinVoigtDampingTensionFieldTautAndWrinkled) {
  // The tension-field law (state-dependent tangent): every element taut, then every element
  // wrinkled (uniaxial stretch with lateral contraction beyond ν), small jitter so no
  // difference step crosses a state boundary; with a residual stiffness in the second run.
  for (const double rho : {0.0, 0.05}) {
    Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(0.3, -0.02, 0.01), Vec3(0.35, 0.27, -0.03),
                                Vec3(-0.03, 0.22, 0), Vec3(0.55, 0.12, 0.02)});
    s.membrane_properties[0].material =
        std::make_shared<TensionFieldMembrane>(test::kE, test::kNu, test::kH, rho);
    s.membranes.push_back({{0, 1, 2, 3}, 0});
    s.membranes.push_back({{1, 4, 2}, 0});
    s.damping.lambda = 1e-3;
    const StructuralModel m(s);
    std::mt19937 gen(21);
    for (const auto& [F, state] :
         {std::pair{stretch(1.03, 1.02, 0.01), 0}, std::pair{stretch(1.03, 0.97, 0.02), 1}}) {
      const Probe p = random_state(m, gen, F, 1.1, 1.0, 1e-5);
      std::vector<MembraneStressState> st;
      m.membrane_stress_states(0.0, p.u, st);
      for (const auto& e : st) ASSERT_EQ(e.law_state, state);
      expect_kelvin_voigt_exact(s, p, state == 0 ? "tension field taut" : "tension field wrinkled");
    }
  }
}

TEST(JacobianFd, AssembledModelMixingEveryTerm) {
  // Quads, triangles, taut tapes, slack lines, pressure, drag with wind, gravity, η(t), a
  // cut-length schedule and a constrained (symmetry-plane) node set.
  Scene s = demo_scene({.cells = 4, .line_segments = 3});
  s.air.wind = Vec3(1.5, 0.5, 0);
  s.schedules.push_back(TimeFunction::ramp(0, 1.0, 1, 0.9));
  s.cables.back().schedule = 0;
  s.fixed.assign(s.nodes.size(), {false, false, false});
  for (std::size_t N = 0; N < s.nodes.size(); ++N)
    if (std::abs(s.nodes[N].y() + 1.0) < 1e-12) s.fixed[N][1] = true;  // one edge keeps u_y = 0
  const StructuralModel m(s);
  std::mt19937 gen(18);
  // Keep the lines clear of the slack/taut kink: jitter small relative to the line slack.
  Probe p = random_state(m, gen, stretch(1.004, 0.998, 0.001), 0.0, 3.0, 0.001);
  expect_jacobian_ok(m, 0.35, p, "assembled");
}

}  // namespace
}  // namespace para

namespace para {
namespace {

TEST(JacobianFd, TwoLanePassesAreTheScalarElementPassBitForBit) {
#ifdef __FMA__
  GTEST_SKIP() << "bit for bit only without FMA contraction (the portable build): PARA_NATIVE contracts the "
                  "scalar and the lane paths differently";
#endif
  // residual(), residual_with_energy() and residual_and_jacobian() take consecutive elements of one
  // law kind two at a time in SIMD lanes (membrane_lanes.hpp; the tangent without Kelvin–Voigt
  // damping); energy_parts() and a model with set_membrane_lanes(false) take the scalar element
  // pass. The same r, J, strain energy and f_ext, bit for bit, on the demo canopy with a
  // tension-field law on some elements, ρ = 0 and 0.1 (pairs of either law, and lone elements of either law
  // beside the other's), taut, wrinkled and slack, elements outside any pressure group, a group at zero
  // pressure, a second group on some elements (their separate face pass) and the supports' constrained
  // components; without and with Kelvin–Voigt damping (whose residual pass carries no energy parts).
  Scene s = demo_scene({.cells = 6, .line_segments = 2});
  const auto& fabric = s.membrane_properties[0];
  MembraneProperties wrinkling = fabric;
  wrinkling.name = "wrinkling";
  wrinkling.material =
      std::make_shared<TensionFieldMembrane>(fabric.youngs_modulus, fabric.poisson_ratio, fabric.thickness);
  s.membrane_properties.push_back(wrinkling);
  MembraneProperties wrinkling_residual = wrinkling;  // with residual stiffness ρ = 0.1
  wrinkling_residual.name = "wrinkling_residual";
  wrinkling_residual.material = std::make_shared<TensionFieldMembrane>(
      fabric.youngs_modulus, fabric.poisson_ratio, fabric.thickness, 0.1);
  s.membrane_properties.push_back(wrinkling_residual);
  const int n_membranes = static_cast<int>(s.membranes.size());
  for (int k = 0; k < n_membranes; ++k)
    if ((k / 6) % 3 == 1 || k % 11 == 5)
      s.membranes[k].property = (k / 18) % 2 ? 2 : 1;  // runs of six, lone ones
  ASSERT_EQ(s.pressure_groups.size(), 1u);
  std::vector<int> loaded, unloaded_zero, second;
  for (int k = 0; k < n_membranes; ++k) {
    if (k % 5 != 1) loaded.push_back(k);
    if (k % 5 == 1 && k % 2 == 0) unloaded_zero.push_back(k);
    if (k % 9 == 4) second.push_back(k);
  }
  s.pressure_groups[0].membranes = loaded;
  s.pressure_groups.push_back({"zero", unloaded_zero, 0.0, TimeFunction(1.0)});
  s.pressure_groups.push_back({"second", second, -7.0, TimeFunction(1.0)});
  for (const double lambda : {0.0, 3e-3}) {  // and with Kelvin–Voigt damping
    s.damping.lambda = lambda;
    const StructuralModel m(s);
    StructuralModel m_scalar(s);
    m_scalar.set_membrane_lanes(false);
    const auto pairs = m.membrane_lane_pairs();
    ASSERT_GE(pairs[0], 5);
    ASSERT_GE(pairs[1], 5);
    std::mt19937 gen(5);
    for (int trial = 0; trial < 3; ++trial) {
      const Probe p = random_state(m, gen, stretch(1.02, 0.97 + 0.02 * trial, 0.04), 0.7, 0.5, 0.02);
      Vec r_lanes(m.n_dofs()), r_scalar(m.n_dofs()), r_with_energy(m.n_dofs()), r_both(m.n_dofs()),
          r_both_scalar(m.n_dofs());
      PatternMatrix J(m.pattern()), J_scalar(m.pattern());
      ASSERT_EQ(m.residual(0.3, p.u, p.v, p.a, r_lanes), Status::Ok);
      ASSERT_EQ(m_scalar.residual(0.3, p.u, p.v, p.a, r_scalar), Status::Ok);
      // Each call takes every pair once in the lanes: residual() and residual_with_energy() the
      // residual's pass (two a trial), residual_and_jacobian() the tangent's at λ = 0; none with the
      // lanes off.
      const long long n_pairs = pairs[0] + pairs[1];
      EXPECT_EQ(m.lane_pair_passes()[0], (2 * trial + 1) * n_pairs);
      EXPECT_EQ(m_scalar.lane_pair_passes(), (std::array<long long, 2>{0, 0}));
      // c_u, c_v, c_a as an implicit step's (Newmark at Δt = 2 ms), with and without the load stiffness.
      for (const bool load_stiffness : {true, false}) {
        const JacobianCoeffs c{0.97, 620.0, 2.4e5, load_stiffness};
        const long long tangent_passes = m.lane_pair_passes()[1];
        ASSERT_EQ(m.residual_and_jacobian(0.3, p.u, p.v, p.a, c, r_both, J), Status::Ok);
        EXPECT_EQ(m.lane_pair_passes()[1] - tangent_passes, lambda == 0 ? n_pairs : 0);
        ASSERT_EQ(m_scalar.residual_and_jacobian(0.3, p.u, p.v, p.a, c, r_both_scalar, J_scalar), Status::Ok);
        EXPECT_TRUE(test::same_bits(r_both, r_scalar)) << "trial " << trial;
        EXPECT_TRUE(test::same_bits(r_both_scalar, r_scalar)) << "trial " << trial;
        const Eigen::Map<const Vec> jl(J.values().data(), static_cast<Eigen::Index>(J.values().size())),
            js(J_scalar.values().data(), static_cast<Eigen::Index>(J_scalar.values().size()));
        EXPECT_TRUE(test::same_bits(Vec(jl), Vec(js)))
            << "trial " << trial << " load stiffness " << load_stiffness << ": max |ΔJ| "
            << (jl - js).cwiseAbs().maxCoeff();
        // J alone (no residual asked for).
        ASSERT_EQ(m.jacobian(0.3, p.u, p.v, p.a, c, J), Status::Ok);
        EXPECT_TRUE(test::same_bits(Vec(jl), Vec(js))) << "trial " << trial << ": jacobian() alone";
      }
      EnergyParts e_lanes, e_scalar;
      ASSERT_EQ(m.residual_with_energy(0.3, p.u, p.v, p.a, r_with_energy, e_lanes), Status::Ok);
      m.energy_parts(0.3, p.u, p.v, e_scalar);
      ASSERT_GT(r_scalar.cwiseAbs().maxCoeff(), 0.0);
      EXPECT_TRUE(test::same_bits(r_lanes, r_scalar))
          << "trial " << trial << ": max |Δr| " << (r_lanes - r_scalar).cwiseAbs().maxCoeff();
      EXPECT_TRUE(test::same_bits(r_with_energy, r_scalar)) << "trial " << trial;
      EXPECT_GT(e_scalar.strain_membrane, 0.0);
      // With λ > 0 the residual's pass carries no energy parts (they need the ledger's velocity).
      ASSERT_EQ(m.residual_fills_energy(), lambda == 0);
      if (lambda > 0) continue;
      EXPECT_TRUE(test::same_bits(e_lanes.strain_membrane, e_scalar.strain_membrane))
          << e_lanes.strain_membrane << " vs " << e_scalar.strain_membrane;
      EXPECT_TRUE(test::same_bits(e_lanes.f_ext, e_scalar.f_ext))
          << "trial " << trial << ": max |Δf_ext| " << (e_lanes.f_ext - e_scalar.f_ext).cwiseAbs().maxCoeff();
    }
  }
}

}  // namespace
}  // namespace para
