// Bad input is rejected at set-up with an error naming the element or parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "para/fe/scene_error.hpp"
#include "para/fe/structural_model.hpp"
#include "scenes.hpp"

namespace para {
namespace {

Scene good_scene() {
  Scene s =
      test::bare_scene({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(0.5, 0.5, -1)});
  s.membranes = {{{0, 1, 2, 3}, 0}, {{0, 1, 2}, 0}};
  s.cables = {{{0, 4}, 0, 1.2, -1}, {{2, 4}, 0, 1.2, -1}};
  s.point_masses = {{4, 2.0, 0.1}};
  return s;
}

void expect_error(const std::function<void(Scene&)>& spoil, const std::vector<std::string>& words) {
  Scene s = good_scene();
  spoil(s);
  try {
    StructuralModel m(s);
    ADD_FAILURE() << "accepted a bad scene; expected an error mentioning '" << words.front() << "'";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& w : words)
      EXPECT_NE(msg.find(w), std::string::npos) << "message: " << msg << "\nmissing: " << w;
  }
}

/// The subject of the SceneError a spoiled scene raises (all -1 if it raises none).
SceneError::Subject subject_of(const std::function<void(Scene&)>& spoil) {
  Scene s = good_scene();
  spoil(s);
  try {
    StructuralModel m(s);
  } catch (const SceneError& e) {
    return e.subject();
  }
  ADD_FAILURE() << "no SceneError";
  return {};
}

TEST(Validation, ErrorsSayWhichElementAndNodeTheyAreAbout) {
  // A repeated node in cable element 1: the cable and the node.
  SceneError::Subject s = subject_of([](Scene& sc) { sc.cables[1].nodes = {2, 2}; });
  EXPECT_EQ(s.cable, 1);
  EXPECT_EQ(s.node, 2);
  EXPECT_EQ(s.membrane, -1);
  // Node 2 moved onto the x axis (the geometry throws): the quadrilateral, no node.
  s = subject_of([](Scene& sc) { sc.nodes[2] = Vec3(2, 0, 0); });
  EXPECT_EQ(s.membrane, 0);
  EXPECT_EQ(s.cable, -1);
  // A massless free node: the node alone.
  s = subject_of([](Scene& sc) { sc.nodes.push_back(Vec3(3, 3, 3)); });
  EXPECT_EQ(s.node, 5);
  EXPECT_EQ(s.membrane, -1);
  EXPECT_EQ(s.cable, -1);
  // A non-finite coordinate.
  s = subject_of([](Scene& sc) { sc.nodes[3].x() = std::numeric_limits<double>::quiet_NaN(); });
  EXPECT_EQ(s.node, 3);
}

TEST(Validation, GoodSceneIsAccepted) {
  EXPECT_NO_THROW(StructuralModel m(good_scene()));
}

TEST(Validation, DegenerateElements) {
  expect_error([](Scene& s) { s.nodes[2] = Vec3(2, 0, 0); },
               {"membrane element", "degenerate"});  // collinear
  expect_error([](Scene& s) { s.membranes[1].nodes = {0, 1, 1}; }, {"membrane element 1", "repeated node 1"});
  expect_error(
      [](Scene& s) {
        s.membranes[0].nodes = {0, 2, 1, 3};
      },
      {"membrane element 0", "quadrilateral"});
  expect_error([](Scene& s) { s.cables[1].nodes = {4, 4}; }, {"cable element 1", "repeated node 4"});
  expect_error(
      [](Scene& s) {
        s.nodes[4] = s.nodes[0];
        s.membranes.pop_back();
      },
      {"cable element 0", "zero length"});
  expect_error([](Scene& s) { s.membranes[1].nodes = {0, 1}; }, {"membrane element 1", "3 or 4 nodes"});
}

TEST(Validation, NodeIndicesOutOfRange) {
  expect_error([](Scene& s) { s.membranes[0].nodes[2] = 7; },
               {"membrane element 0", "node 7", "out of range"});
  expect_error([](Scene& s) { s.cables[0].nodes[1] = -1; }, {"cable element 0", "node -1"});
  expect_error([](Scene& s) { s.point_masses[0].node = 5; }, {"point mass 0", "node 5"});
  expect_error([](Scene& s) { s.nodal_loads.push_back({9, Vec3(1, 0, 0), -1}); }, {"nodal load 0", "node 9"});
  expect_error(
      [](Scene& s) {
        s.pressure_groups.push_back({"top", {0, 3}, 10, TimeFunction(1)});
      },
      {"pressure group 0", "membrane element 3"});
  expect_error(
      [](Scene& s) {
        s.pressure_groups.push_back({"top", {1, 0, 1}, 10, TimeFunction(1)});
      },
      {"pressure group 0", "membrane element 1", "listed twice"});
}

TEST(Validation, MaterialParameters) {
  expect_error([](Scene& s) { s.membrane_properties[0].youngs_modulus = 0; },
               {"membrane property 0", "Young"});
  expect_error([](Scene& s) { s.membrane_properties[0].youngs_modulus = -1e9; },
               {"Young's modulus E must be > 0"});
  expect_error([](Scene& s) { s.membrane_properties[0].poisson_ratio = 0.5; }, {"Poisson", "(-1, 0.5)"});
  expect_error([](Scene& s) { s.membrane_properties[0].poisson_ratio = -1.0; }, {"Poisson"});
  expect_error([](Scene& s) { s.membrane_properties[0].thickness = 0; },
               {"membrane property 0", "thickness"});
  expect_error([](Scene& s) { s.membrane_properties[0].thickness = -1e-5; }, {"thickness h must be > 0"});
  expect_error([](Scene& s) { s.membrane_properties[0].density = -1; }, {"density"});
  expect_error([](Scene& s) { s.cable_properties[0].axial_stiffness = 0; }, {"cable property 0", "EA"});
  expect_error([](Scene& s) { s.cable_properties[0].drag_coefficient = 1.0; },
               {"cable property 0", "diameter"});
  expect_error([](Scene& s) { s.membranes[0].property = 3; }, {"membrane element 0", "property 3"});
  expect_error([](Scene& s) { s.cables[0].property = 1; }, {"cable element 0", "property 1"});
}

TEST(Validation, CutLengthsAndSchedules) {
  expect_error([](Scene& s) { s.cables[1].cut_length = 0; },
               {"cable element 1", "cut length L0 must be > 0"});
  expect_error([](Scene& s) { s.cables[1].cut_length = -0.3; }, {"cable element 1", "L0"});
  expect_error([](Scene& s) { s.cables[0].schedule = 0; }, {"cable element 0", "schedule 0"});
  expect_error(
      [](Scene& s) {
        s.schedules.push_back(TimeFunction({0, 1}, {1, -0.1}, "L0"));
        s.cables[0].schedule = 0;
      },
      {"cable element 0", "stay > 0"});
  EXPECT_THROW(TimeFunction({0, 0}, {1, 2}, "psi"), InputError);
  EXPECT_THROW(TimeFunction({0, 1}, {1}, "psi"), InputError);
}

TEST(Validation, NonFiniteInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  expect_error([&](Scene& s) { s.nodes[3].y() = nan; }, {"node 3", "not finite"});
  expect_error([&](Scene& s) { s.nodes[1].z() = inf; }, {"node 1", "not finite"});
  expect_error([&](Scene& s) { s.membrane_properties[0].youngs_modulus = nan; }, {"Young"});
  expect_error([&](Scene& s) { s.cables[0].cut_length = nan; }, {"cable element 0", "L0"});
  expect_error([&](Scene& s) { s.gravity.x() = nan; }, {"gravity"});
  expect_error(
      [&](Scene& s) {
        s.pressure_groups.push_back({"top", {0}, inf, TimeFunction(1)});
      },
      {"pressure"});
}

TEST(Validation, MasslessFreeNodeIsRejected) {
  expect_error([](Scene& s) { s.nodes.push_back(Vec3(3, 3, 3)); }, {"node 5", "no mass"});
}

TEST(Validation, NonFiniteStateIsRecoverableNotACrash) {
  const StructuralModel m(good_scene());
  Vec u = Vec::Zero(m.n_dofs()), v = u, a = u, r(m.n_dofs());
  u[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(m.residual(0, u, v, a, r), Status::Recoverable);
  PatternMatrix J(m.pattern());
  EXPECT_EQ(m.jacobian(0, u, v, a, {1, 0, 0}, J), Status::Recoverable);
}

TEST(Validation, NonFiniteValuesInACableSceneAreRecoverable) {
  // A cable scene without air takes the forces-only cable loop: a non-finite position or
  // acceleration still reaches the residual's finiteness check, ±∞ as well as NaN (the velocity
  // enters r only through drag and damping, which this scene has none of: a non-finite v is the
  // run loop's state check's to find).
  const StructuralModel m(test::pendulum_scene(Vec3(1.01, 0, 0), 1e4, 1.0, 1.0, 9.81));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  Vec u = Vec::Zero(m.n_dofs()), v = u, a = u, r(m.n_dofs());
  ASSERT_EQ(m.residual(0, u, v, a, r), Status::Ok);
  for (const double bad : {nan, inf, -inf}) {
    for (Vec* x : {&u, &a}) {
      (*x)[1] = bad;
      EXPECT_EQ(m.residual(0, u, v, a, r), Status::Recoverable) << bad << (x == &u ? " in u" : " in a");
      (*x)[1] = 0;
    }
  }
  EXPECT_EQ(m.residual(0, u, v, a, r), Status::Ok);
}

}  // namespace
}  // namespace para
