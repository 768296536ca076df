// Cable axial forces N = S l / L0 against closed forms, and cable-group validation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "para/fe/structural_model.hpp"
#include "problem_registry.hpp"
#include "scenes.hpp"

namespace para {
namespace {

/// Node 0 fixed at the origin, a point mass m on node 1 hanging below it on one cable (EA, L0).
Scene hanging_mass(double EA, double L0, double m, double g) {
  Scene s;
  s.nodes = {Vec3(0, 0, 0), Vec3(0, 0, -L0)};
  s.fixed = {{true, true, true}, {false, false, false}};
  s.cable_properties.push_back({"line", EA, 0.0, 0.0, 0.0});
  s.cables.push_back({{0, 1}, 0, L0, -1});
  s.point_masses.push_back({1, m, 0.0});
  s.gravity = Vec3(0, 0, -g);
  return s;
}

TEST(CableForces, HangingMassCarriesItsWeight) {
  // Equilibrium of the mass: N(l) = m g with N(l) = EA ε l/L0, ε = (l² − L0²)/(2 L0²),
  // solved here for l by bisection (N increases with l); then N must be m g and the model's
  // static residual R − F_g must vanish there. A soft cable (ε ≈ 0.3) makes S and N differ.
  const double EA = 500, L0 = 2, m = 10, g = 9.81;
  auto N_of = [&](double l) { return EA * 0.5 * (l * l - L0 * L0) / (L0 * L0) * l / L0; };
  double lo = L0, hi = 3 * L0;
  for (int i = 0; i < 200; ++i) (N_of(0.5 * (lo + hi)) < m * g ? lo : hi) = 0.5 * (lo + hi);
  const double l = 0.5 * (lo + hi);
  ASSERT_GT(l / L0 - 1, 0.05);
  const StructuralModel model(hanging_mass(EA, L0, m, g));
  Vec u = Vec::Zero(model.n_dofs());
  u[model.dofs().dof(1, 2)] = -(l - L0);
  Vec N;
  model.cable_axial_forces(0.0, u, N);
  ASSERT_EQ(N.size(), 1);
  EXPECT_NEAR(N[0], m * g, 1e-9 * m * g);
  // The same equilibrium seen by the assembled residual (v = a = 0): r = R(u) − F_g = 0.
  const Vec zero = Vec::Zero(model.n_dofs());
  Vec r(model.n_dofs());
  ASSERT_EQ(model.residual(0.0, u, zero, zero, r), Status::Ok);
  EXPECT_LT(r.norm(), 1e-9 * m * g);
  // The 2nd Piola–Kirchhoff force S = N L0/l is smaller by the stretch: N is not S.
  EXPECT_GT(N[0] - m * g * L0 / l, 0.05 * m * g);
}

TEST(CableForces, StretchedSlackAndScheduled) {
  // Three cables along x from node 0: stretched 10 % (cut 1, length 1.1), slack (cut 1.2,
  // length 1.1) and scheduled L0(t) = 1 · s(t), s(2) = 1.05.
  Scene s;
  s.nodes = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  s.cable_properties.push_back({"line", 1000, 0.01, 0.0, 0.0});
  s.schedules.emplace_back(std::vector<double>{0, 4}, std::vector<double>{1.0, 1.1});
  s.cables = {{{0, 1}, 0, 1.0, -1}, {{0, 2}, 0, 1.2, -1}, {{0, 3}, 0, 1.0, 0}};
  const StructuralModel model(s);
  Vec u = Vec::Zero(model.n_dofs());
  for (int N = 1; N <= 3; ++N) u[model.dofs().dof(N, N - 1)] = 0.1;  // every cable 1.1 long
  Vec force;
  model.cable_axial_forces(0.0, u, force);
  ASSERT_EQ(force.size(), 3);
  // ε = (1.21 − 1)/2 = 0.105, N = 1000 · 0.105 · 1.1 = 115.5.
  EXPECT_NEAR(force[0], 115.5, 1e-9);
  EXPECT_EQ(force[1], 0.0);
  EXPECT_NEAR(force[2], 115.5, 1e-9);
  // At t = 2: L0 = 1.05, ε = (1.21 − 1.1025)/(2 · 1.1025), N = 1000 ε · 1.1/1.05.
  model.cable_axial_forces(2.0, u, force);
  EXPECT_NEAR(force[2], 1000 * (1.21 - 1.1025) / (2 * 1.1025) * 1.1 / 1.05, 1e-9);
  EXPECT_NEAR(force[0], 115.5, 1e-9);
}

void expect_group_error(const std::function<void(Scene&)>& spoil, const std::vector<std::string>& words) {
  Scene s = hanging_mass(500, 2, 10, 9.81);
  s.cable_groups.push_back({"riser", {0}, true});
  spoil(s);
  try {
    StructuralModel m(s);
    ADD_FAILURE() << "accepted a bad cable group; expected '" << words.front() << "'";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& w : words)
      EXPECT_NE(msg.find(w), std::string::npos) << "message: " << msg << "\nmissing: " << w;
  }
}

TEST(CableForces, CableGroupsAreValidated) {
  Scene good = hanging_mass(500, 2, 10, 9.81);
  good.cable_groups.push_back({"riser", {0}, true});
  EXPECT_NO_THROW(StructuralModel m(good));
  expect_group_error([](Scene& s) { s.cable_groups[0].cables = {1}; },
                     {"cable group 0 ('riser')", "cable element 1 out of range"});
  expect_group_error([](Scene& s) { s.cable_groups[0].cables = {0, 0}; }, {"cable element 0 listed twice"});
  expect_group_error([](Scene& s) { s.cable_groups[0].cables.clear(); }, {"'riser'", "no cable elements"});
  expect_group_error(
      [](Scene& s) {
        s.cable_groups.push_back({"riser", {0}, true});
      },
      {"cable group 1", "already used by cable group 0"});
  expect_group_error([](Scene& s) { s.cable_groups[0].name = "a/b"; }, {"'a/b'", "letters, digits"});
  expect_group_error([](Scene& s) { s.cable_groups[0].name = ""; }, {"cable group 0", "non-empty"});
}

TEST(CableForces, ParachuteProblemsNameTheirCableGroups) {
  struct Expect {
    const char* problem;
    std::vector<std::string> groups;
  };
  for (const auto& [problem, groups] :
       std::vector<Expect>{{"cross", {"tapes", "suspension_lines", "control_lines"}},
                           {"parafoil", {"tapes", "suspension_lines", "brake_lines", "riser"}},
                           {"ringslot", {"tapes", "suspension_lines", "riser"}}}) {
    SCOPED_TRACE(problem);
    const auto p = problems().make(problem, ParamSet{{"smoke", "true"}});
    const auto model = p->make_model();
    const auto& s = dynamic_cast<const StructuralModel&>(*model).scene();
    ASSERT_EQ(s.cable_groups.size(), groups.size());
    std::vector<int> count(s.cables.size(), 0);
    for (std::size_t g = 0; g < groups.size(); ++g) {
      EXPECT_EQ(s.cable_groups[g].name, groups[g]);
      EXPECT_EQ(s.cable_groups[g].is_line, groups[g] != "tapes");
      for (int k : s.cable_groups[g].cables) ++count[k];
    }
    for (std::size_t k = 0; k < count.size(); ++k) EXPECT_EQ(count[k], 1) << "cable element " << k;
  }
}

}  // namespace
}  // namespace para
