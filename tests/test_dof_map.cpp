// The DOF map: numbering of the free components, scatter (constrained entries from the prescribed
// displacements or zero), gather, and scatter_onto (positions X + u in one pass) against the
// reference's columns plus the scatter, entry by entry.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

#include "para/fe/dof_map.hpp"

namespace para {
namespace {

TEST(DofMap, NumbersTheFreeComponentsInNodeOrder) {
  const DofMap map(3, {{false, false, false}, {true, false, true}, {false, true, false}});
  EXPECT_EQ(map.n_dofs(), 6);
  EXPECT_EQ(map.dof(0, 2), 2);
  EXPECT_EQ(map.dof(1, 0), -1);
  EXPECT_EQ(map.dof(1, 1), 3);
  EXPECT_EQ(map.dof(1, 2), -1);
  EXPECT_EQ(map.dof(2, 0), 4);
  EXPECT_EQ(map.dof(2, 1), -1);
  EXPECT_EQ(map.dof(2, 2), 5);
  EXPECT_EQ(map.owner(5), (std::array<int, 2>{2, 2}));
}

TEST(DofMap, ScatterOntoIsTheReferencePlusTheScatter) {
  const DofMap map(3, {{false, false, false}, {true, false, true}, {false, true, false}});
  Vec u(6);
  u << 0.1, -0.2, 0.3, 0.4, -0.5, 0.6;
  Eigen::Matrix3Xd X(3, 3), prescribed = Eigen::Matrix3Xd::Zero(3, 3);
  X << 1.5, 2.25, -3.0, 0.125, 7.0, 1e-3, -2.0, 0.0, 4.5;
  prescribed(0, 1) = 0.01;
  prescribed(2, 1) = -0.02;
  prescribed(1, 2) = 0.03;
  const Eigen::Matrix3Xd* none = nullptr;
  for (const Eigen::Matrix3Xd* p : {none, static_cast<const Eigen::Matrix3Xd*>(&prescribed)}) {
    Eigen::Matrix3Xd scattered, x;
    map.scatter(u, scattered, p);
    map.scatter_onto(X, u, x, p);
    for (int N = 0; N < 3; ++N)
      for (int i = 0; i < 3; ++i) {
        const int d = map.dof(N, i);
        const double disp = d >= 0 ? u[d] : (p ? (*p)(i, N) : 0.0);
        EXPECT_EQ(scattered(i, N), disp) << "node " << N << " component " << i;
        EXPECT_EQ(x(i, N), X(i, N) + disp) << "node " << N << " component " << i;
      }
  }
  Vec back;
  Eigen::Matrix3Xd scattered;
  map.scatter(u, scattered);
  map.gather(scattered, back);
  EXPECT_EQ(back, u);
}

// scatter and scatter_onto copy and add the free components run by run (maximal blocks of
// consecutive unknowns), then the constrained: the same value in every entry as the per-entry
// formula, bit for bit (−0 in X plus a constrained component's +0 is +0; NaN passes through), for
// constraint patterns that start, end and break runs anywhere, none and all constrained included.
TEST(DofMap, RunByRunScatterIsThePerEntryFormulaBitForBit) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  const int n_nodes = 37;
  for (int pattern = 0; pattern < 40; ++pattern) {
    std::vector<std::array<bool, 3>> fixed(n_nodes);
    const double p_fixed = pattern == 0 ? 0.0 : pattern == 1 ? 1.0 : pattern % 5 * 0.2 + 0.05;
    for (auto& f : fixed)
      for (bool& b : f) b = std::uniform_real_distribution<double>(0, 1)(rng) < p_fixed;
    const DofMap map(n_nodes, fixed);
    Vec u(map.n_dofs());
    for (double& x : u) x = value(rng);
    if (u.size() > 2) u[1] = std::numeric_limits<double>::quiet_NaN(), u[2] = -0.0;
    Eigen::Matrix3Xd X(3, n_nodes), prescribed(3, n_nodes);
    for (int k = 0; k < 3 * n_nodes; ++k) {
      X.data()[k] = k % 7 == 0 ? -0.0 : value(rng);
      prescribed.data()[k] = k % 5 == 0 ? -0.0 : value(rng);
    }
    const Eigen::Matrix3Xd* none = nullptr;
    for (const Eigen::Matrix3Xd* p : {none, static_cast<const Eigen::Matrix3Xd*>(&prescribed)}) {
      Eigen::Matrix3Xd scattered, x;
      map.scatter(u, scattered, p);
      map.scatter_onto(X, u, x, p);
      for (int N = 0; N < n_nodes; ++N)
        for (int i = 0; i < 3; ++i) {
          const int d = map.dof(N, i);
          const double disp = d >= 0 ? u[d] : (p ? (*p)(i, N) : 0.0);
          const double pos = X(i, N) + disp;
          EXPECT_EQ(std::memcmp(&scattered(i, N), &disp, sizeof(double)), 0)
              << "pattern " << pattern << " node " << N << " component " << i;
          EXPECT_EQ(std::memcmp(&x(i, N), &pos, sizeof(double)), 0)
              << "pattern " << pattern << " node " << N << " component " << i;
        }
    }
    Vec back;
    Eigen::Matrix3Xd scattered;
    map.scatter(u, scattered);
    map.gather(scattered, back);
    ASSERT_EQ(back.size(), u.size());
    EXPECT_EQ(std::memcmp(back.data(), u.data(), sizeof(double) * static_cast<std::size_t>(u.size())), 0);
  }
}

}  // namespace
}  // namespace para
