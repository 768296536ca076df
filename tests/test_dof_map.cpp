// The DOF map: numbering of the free components, scatter (constrained entries from the prescribed
// displacements or zero), gather, and scatter_onto (positions X + u in one pass) against the
// reference's columns plus the scatter, entry by entry.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace para
