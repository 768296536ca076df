// What a run reports, against closed forms: a hanging chain's end tensions and support
// reaction, a pressurised sphere's membrane stress p R / 2, reactions balancing the applied
// loads, the taut / wrinkled / slack flag of a sheet, and the lines of a cable group.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "para/fe/structural_outputs.hpp"
#include "scenes.hpp"

namespace para {
namespace {

constexpr double kG = 9.81;

/// A vertical chain of n elements (EA, μ, cut L0/n each) hanging from fixed node 0 with a mass
/// m at the bottom, placed at its static equilibrium: from the bottom up, element j carries
/// N_j = m g + (mass of the nodes below it) g, and its length l_j solves N = EA ε l/L0.
struct HangingChain {
  double EA = 400, mu = 0.5, L0 = 3, m = 2;
  int n = 6;
  Scene scene;
  Vec u;
  std::vector<double> N;  ///< element forces, top (element 0) to bottom
};

HangingChain hanging_chain() {
  HangingChain c;
  Scene& s = c.scene;
  const double Le = c.L0 / c.n;
  for (int k = 0; k <= c.n; ++k) s.nodes.emplace_back(0, 0, -k * Le);
  s.fixed.assign(s.nodes.size(), {false, false, false});
  s.fixed[0] = {true, true, true};
  s.cable_properties.push_back({"chain", c.EA, c.mu, 0.0, 0.0});
  for (int k = 0; k < c.n; ++k) s.cables.push_back({{k, k + 1}, 0, Le, -1});
  s.point_masses.push_back({c.n, c.m, 0.0});
  s.gravity = Vec3(0, 0, -kG);
  s.cable_groups.push_back({"chain", {}, true});
  for (int k = 0; k < c.n; ++k) s.cable_groups[0].cables.push_back(k);
  // Lumped cable mass: μ Le / 2 at each end of each element; node j (1..n) below element j−1.
  c.N.assign(c.n, 0.0);
  double below = c.m + 0.5 * c.mu * Le;  // the bottom node
  for (int j = c.n - 1; j >= 0; --j) {
    c.N[j] = below * kG;
    below += c.mu * Le;  // the next node up has two half elements
  }
  std::vector<double> z(c.n + 1, 0.0);
  for (int j = 0; j < c.n; ++j) {
    auto force = [&](double l) { return c.EA * 0.5 * (l * l - Le * Le) / (Le * Le) * l / Le; };
    double lo = Le, hi = 3 * Le;
    for (int it = 0; it < 200; ++it) (force(0.5 * (lo + hi)) < c.N[j] ? lo : hi) = 0.5 * (lo + hi);
    z[j + 1] = z[j] - 0.5 * (lo + hi);
  }
  const DofMap dofs(static_cast<int>(s.nodes.size()), s.fixed);
  c.u = Vec::Zero(dofs.n_dofs());
  for (int k = 1; k <= c.n; ++k) c.u[dofs.dof(k, 2)] = z[k] - s.nodes[k].z();
  return c;
}

State at_rest(const StructuralModel& model, const Vec& u, double t = 0) {
  State s;
  s.t = t;
  s.u = u;
  s.v = Vec::Zero(model.n_dofs());
  s.a = Vec::Zero(model.n_dofs());
  return s;
}

TEST(StructuralOutputs, HangingChainEndTensionsAndReaction) {
  const HangingChain c = hanging_chain();
  const StructuralModel model(c.scene);
  const State st = at_rest(model, c.u);
  // The placed state is the model's equilibrium (an independent check of the closed form).
  Vec r(model.n_dofs());
  ASSERT_EQ(model.residual(0, st.u, st.v, st.a, r), Status::Ok);
  ASSERT_LT(r.norm(), 1e-9 * c.m * kG);
  StructuralOutputs out(model);
  out.evaluate_cables(st);
  out.evaluate_reactions(st);
  ASSERT_EQ(out.groups().size(), 1u);
  const auto& g = out.groups()[0];
  // One line: top element 0 and bottom element n−1. Top: m g + μ (L0 − Le/2) g (the top half
  // element's weight goes straight to the support); bottom: (m + μ Le/2) g.
  ASSERT_EQ(g.line_ends.size(), 1u);
  EXPECT_EQ(g.line_ends[0], (std::array<int, 2>{0, c.n - 1}));
  const double Le = c.L0 / c.n;
  const double top = (c.m + c.mu * (c.L0 - 0.5 * Le)) * kG, bottom = (c.m + 0.5 * c.mu * Le) * kG;
  EXPECT_NEAR(g.end_tension[0], top, 1e-9 * top);
  EXPECT_NEAR(g.end_tension[1], bottom, 1e-9 * top);
  EXPECT_NEAR(g.max_tension, top, 1e-9 * top);
  EXPECT_EQ(g.peak_tension, g.max_tension);
  // The support carries the whole weight, (m + μ L0) g, upwards.
  ASSERT_EQ(out.support_nodes(), (std::vector<int>{0}));
  const double weight = (c.m + c.mu * c.L0) * kG;
  EXPECT_NEAR(out.reaction_sum().z(), weight, 1e-9 * weight);
  EXPECT_NEAR(out.reaction_sum().head<2>().norm(), 0.0, 1e-12 * weight);
  EXPECT_EQ(Vec3(out.reactions().col(0)), out.reaction_sum());
}

TEST(StructuralOutputs, ReactionsBalanceLoadsWithPressureAndNodalLoads) {
  // A square sheet fixed on all four corners, under pressure, with a nodal load on a free node
  // and another (scheduled) on a fixed one, plus gravity, held at rest in a deformed state.
  // Over all nodes the full residual sums to Σ R_int + Σ M a − Σ F_applied = −Σ F_applied
  // (internal forces are self-equilibrated, a = 0), so Σ reactions = −Σ F_applied − Σ_free r:
  // at equilibrium (r = 0) the reactions balance the applied loads. The applied loads are summed
  // here from their closed forms (pressure p · area · normal per flat face).
  Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(0.5, 0.5, 0)});
  s.membranes = {{{0, 1, 4}, 0}, {{1, 2, 4}, 0}, {{2, 3, 4}, 0}, {{3, 0, 4}, 0}};
  s.fixed.assign(5, {false, false, false});
  for (int N = 0; N < 4; ++N) s.fixed[N] = {true, true, true};
  PressureGroup pg;
  pg.membranes = {0, 1, 2, 3};
  pg.pressure = 50;
  s.pressure_groups.push_back(pg);
  s.schedules.emplace_back(std::vector<double>{0, 1}, std::vector<double>{0, 2});
  s.nodal_loads = {{4, Vec3(1, 2, 3), -1}, {2, Vec3(0, 0, -7), 0}};
  s.gravity = Vec3(0, 0, -kG);
  const StructuralModel model(s);
  Vec u = Vec::Zero(model.n_dofs());
  u[model.dofs().dof(4, 2)] = 0.05;
  u[model.dofs().dof(4, 0)] = 0.01;
  const double t = 0.5;
  const State st = at_rest(model, u, t);
  StructuralOutputs out(model);
  out.evaluate_reactions(st);
  // Applied loads: pressure resultant (each face: p · current area · normal), nodal loads, weight.
  Eigen::Matrix3Xd x;
  model.positions(0.0, u, x);
  Vec3 applied = Vec3(1, 2, 3) + 0.5 * 2 * Vec3(0, 0, -7) + model.total_mass() * s.gravity;
  for (const auto& m : s.membranes) {
    const Vec3 a = x.col(m.nodes[0]), b = x.col(m.nodes[1]), c = x.col(m.nodes[2]);
    applied += 50 * 0.5 * (b - a).cross(c - a);
  }
  Vec r(model.n_dofs());
  ASSERT_EQ(model.residual(t, st.u, st.v, st.a, r), Status::Ok);
  Vec3 free_sum = Vec3::Zero();
  for (int d = 0; d < model.n_dofs(); ++d) free_sum[model.dofs().owner(d)[1]] += r[d];
  const Vec3 expected = -applied - free_sum;
  EXPECT_LT((out.reaction_sum() - expected).norm(), 1e-9 * applied.norm())
      << out.reaction_sum().transpose() << " vs " << expected.transpose();
}

/// An icosphere of radius R: the icosahedron's faces split `levels` times, counter-clockwise
/// seen from outside (normal g₁ × g₂ outwards).
Scene sphere(double R, int levels) {
  const double p = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, p, 0},  {1, p, 0},  {-1, -p, 0}, {1, -p, 0}, {0, -1, p},  {0, 1, p},
                         {0, -1, -p}, {0, 1, -p}, {p, 0, -1},  {p, 0, 1},  {-p, 0, -1}, {-p, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& x : v) x = R * x.normalized();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      if (auto it = mid.find(key); it != mid.end()) return it->second;
      v.push_back(R * (v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (const auto& t : f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      g.push_back({t[0], a, c}), g.push_back({t[1], b, a}), g.push_back({t[2], c, b}), g.push_back({a, b, c});
    }
    f = g;
  }
  Scene s = test::bare_scene(v);
  PressureGroup pg;
  for (auto t : f) {
    if ((v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).dot(v[t[0]]) < 0) std::swap(t[1], t[2]);
    pg.membranes.push_back(static_cast<int>(s.membranes.size()));
    s.membranes.push_back({{t[0], t[1], t[2]}, 0});
  }
  s.pressure_groups.push_back(pg);
  return s;
}

TEST(StructuralOutputs, PressurisedSphereHoopStressIsPRover2) {
  // Uniform inflation x = λ Y; λ from the virtual work of the model's own residual along
  // δx = Y (internal forces against the follower pressure), found by bisection. At that
  // equilibrium the membrane stress must be the thin-sphere hoop stress p R / 2 (R = λ R0) in
  // every direction: both principal values, every element taut.
  const double R0 = 1.0, p = 2000;
  Scene s = sphere(R0, 3);  // 1280 triangles
  s.pressure_groups[0].pressure = p;
  const StructuralModel model(s);
  const Vec zero = Vec::Zero(model.n_dofs());
  Vec r(model.n_dofs()), Y(model.n_dofs());
  for (int d = 0; d < model.n_dofs(); ++d) {
    const auto [node, comp] = model.dofs().owner(d);
    Y[d] = s.nodes[node][comp];
  }
  auto virtual_work = [&](double lambda) {
    const Vec u = (lambda - 1) * Y;
    EXPECT_EQ(model.residual(0, u, zero, zero, r), Status::Ok);
    return r.dot(Y);  // internal − pressure: negative until the fabric carries p
  };
  double lo = 1.0, hi = 1.2;
  ASSERT_LT(virtual_work(lo), 0);
  ASSERT_GT(virtual_work(hi), 0);
  for (int it = 0; it < 100; ++it) (virtual_work(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  const double lambda = 0.5 * (lo + hi), expected = p * lambda * R0 / 2;
  ASSERT_GT(lambda - 1, 1e-3);  // a real stretch
  StructuralOutputs out(model);
  out.evaluate_membranes(at_rest(model, (lambda - 1) * Y));
  double mean = 0, area = 0, worst = 0;
  for (std::size_t e = 0; e < out.membranes().size(); ++e) {
    const auto& m = out.membranes()[e];
    mean += m.current_area * (m.stress[0] + m.stress[1]) / 2;
    area += m.current_area;
    worst = std::max({worst, std::abs(m.stress[0] - expected), std::abs(m.stress[1] - expected)});
    EXPECT_EQ(out.membrane_states()[e], static_cast<int>(MembraneState::taut));
  }
  // The facets of the inscribed polyhedron lie ~0.4 % inside the sphere (3V/A < R): within 1 %.
  EXPECT_NEAR(mean / area, expected, 1e-2 * expected);
  EXPECT_LT(worst, 2e-2 * expected);
  EXPECT_EQ(out.area_fractions()[0], 1.0);
}

TEST(StructuralOutputs, SheetInUniaxialTensionIsWrinkled) {
  // One quadrilateral a × b in the plane, stretched to x = λx X, y = λy Y. Plane-stress St Venant–
  // Kirchhoff in 2nd P-K: n11 = Eh/(1−ν²)(γ11 + ν γ22), n22 = Eh/(1−ν²)(γ22 + ν γ11), with
  // γ = (λ² − 1)/2. Cauchy: σ_xx = λx² n11 / (λx λy). Uniaxial (γ22 = −ν γ11, σ_yy = 0): wrinkled;
  // both stretched: taut; both shortened: slack; one shortened beyond −ν γ11: wrinkled.
  const double a = 2, b = 1, E = test::kE, nu = test::kNu, h = test::kH, C = E * h / (1 - nu * nu);
  Scene s = test::bare_scene({Vec3(0, 0, 0), Vec3(a, 0, 0), Vec3(a, b, 0), Vec3(0, b, 0)});
  s.membranes = {{{0, 1, 2, 3}, 0}};
  const StructuralModel model(s);
  StructuralOutputs out(model);
  auto evaluate = [&](double lx, double ly) {
    Vec u = Vec::Zero(model.n_dofs());
    for (int N = 0; N < 4; ++N) {
      u[model.dofs().dof(N, 0)] = (lx - 1) * s.nodes[N].x();
      u[model.dofs().dof(N, 1)] = (ly - 1) * s.nodes[N].y();
    }
    out.evaluate_membranes(at_rest(model, u));
    return static_cast<MembraneState>(out.membrane_states()[0]);
  };
  const double g11 = 0.01, lx = std::sqrt(1 + 2 * g11), ly = std::sqrt(1 - 2 * nu * g11);
  EXPECT_EQ(evaluate(lx, ly), MembraneState::wrinkled);
  const auto& m = out.membranes()[0];
  const double n11 = C * (g11 + nu * (-nu * g11));  // = E h γ11
  EXPECT_NEAR(m.stress[0], lx * lx * n11 / (lx * ly), 1e-9 * n11);
  EXPECT_NEAR(m.stress[1], 0.0, 1e-9 * n11);
  EXPECT_NEAR(std::abs(m.stress_direction[0].x()), 1.0, 1e-12);
  EXPECT_NEAR(m.strain[0], g11, 1e-12);
  EXPECT_NEAR(m.strain[1], -nu * g11, 1e-12);
  EXPECT_NEAR(m.current_area, a * b * lx * ly, 1e-12);
  EXPECT_EQ(out.area_fractions()[1], 1.0);
  EXPECT_EQ(evaluate(1.01, 1.01), MembraneState::taut);
  EXPECT_EQ(evaluate(0.99, 0.99), MembraneState::slack);
  EXPECT_EQ(evaluate(1.0, 1.0), MembraneState::slack);  // unstrained: no stress
  EXPECT_EQ(evaluate(lx, std::sqrt(1 - 4 * nu * g11)), MembraneState::wrinkled);
  EXPECT_EQ(out.area_fractions()[1], 1.0);
  EXPECT_EQ(out.area_fractions()[0] + out.area_fractions()[2], 0.0);
}

TEST(StructuralOutputs, LinesOfACableGroup) {
  // Two lines from a canopy node pair to a confluence (node 4) that a third line joins to a
  // payload (node 6): the confluence has three cables, so the two upper lines end there even
  // though only two of them are in the group; a ring of three elements has no ends.
  Scene s;
  s.nodes = {Vec3(0, 0, 0),    Vec3(1, 0, 0),    Vec3(0, 0, -1), Vec3(1, 0, -1), Vec3(0.5, 0, -2),
             Vec3(0.5, 0, -3), Vec3(0.5, 0, -4), Vec3(5, 0, 0),  Vec3(6, 0, 0),  Vec3(5, 1, 0)};
  s.cable_properties.push_back({"line", 100, 0.01, 0, 0});
  auto cable = [&](int a, int b) { s.cables.push_back({{a, b}, 0, (s.nodes[b] - s.nodes[a]).norm(), -1}); };
  cable(0, 2), cable(2, 4), cable(3, 4), cable(1, 3);  // 0–3: two lines, the second listed backwards
  cable(4, 5), cable(5, 6);                            // 4–5: the lower line
  cable(7, 8), cable(8, 9), cable(9, 7);               // 6–8: a ring
  EXPECT_EQ(cable_line_ends(s, {"upper", {0, 1, 2, 3}, true}),
            (std::vector<std::array<int, 2>>{{0, 1}, {2, 3}}));
  EXPECT_EQ(cable_line_ends(s, {"lower", {5, 4}, true}), (std::vector<std::array<int, 2>>{{4, 5}}));
  EXPECT_EQ(cable_line_ends(s, {"all", {0, 1, 2, 3, 4, 5}, true}),
            (std::vector<std::array<int, 2>>{{0, 1}, {2, 3}, {4, 5}}));
  EXPECT_TRUE(cable_line_ends(s, {"ring", {6, 7, 8}, true}).empty());
  // A point mass on node 5 splits the lower line in two one-element lines.
  s.point_masses.push_back({5, 1.0, 0.0});
  EXPECT_EQ(cable_line_ends(s, {"lower", {4, 5}, true}), (std::vector<std::array<int, 2>>{{4, 4}, {5, 5}}));
}

}  // namespace
}  // namespace para
