// Follower pressure (docs/formulation.md §3): on a closed surface the assembled load stiffness is
// symmetric and F = ∂(pV)/∂x; on a flat patch the total load is p·A·n̂.
#include <gtest/gtest.h>

#include <map>

#include "para/fe/jacobian_check.hpp"
#include "para/fe/membrane.hpp"
#include "scenes.hpp"

namespace para {
namespace {

/// Closed cube surface, n × n cells per face, counter-clockwise about the outward normal, nodes
/// jittered (so quads are non-planar); triangles split each cell.
Scene closed_cube(int n, bool quads, unsigned seed) {
  Scene s = test::bare_scene({});
  std::map<std::array<long, 3>, int> index;
  auto node = [&](const Vec3& p) {
    const std::array<long, 3> key{std::lround(p.x() * 1e6), std::lround(p.y() * 1e6),
                                  std::lround(p.z() * 1e6)};
    auto [it, fresh] = index.try_emplace(key, static_cast<int>(s.nodes.size()));
    if (fresh) s.nodes.push_back(p);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      Vec3 nrm = Vec3::Zero(), e1 = Vec3::Zero();
      nrm[axis] = side;
      e1[(axis + 1) % 3] = 1;
      const Vec3 e2 = nrm.cross(e1);
      const Vec3 origin = 0.5 * nrm - 0.5 * e1 - 0.5 * e2;
      auto at = [&](int i, int j) {
        return node(origin + (static_cast<double>(i) / n) * e1 + (static_cast<double>(j) / n) * e2);
      };
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const int a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
          if (quads) {
            s.membranes.push_back({{a, b, c, d}, 0});
          } else {
            s.membranes.push_back({{a, b, c}, 0});
            s.membranes.push_back({{a, c, d}, 0});
          }
        }
    }
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> ud(-0.05, 0.05);
  for (auto& p : s.nodes) p += Vec3(ud(gen), ud(gen), ud(gen));
  PressureGroup g;
  for (int e = 0; e < static_cast<int>(s.membranes.size()); ++e) g.membranes.push_back(e);
  g.pressure = 250.0;
  s.pressure_groups.push_back(g);
  return s;
}

/// Enclosed volume V = ⅓ ∮ x·n dA of the (bilinear or flat) faces, by 6 × 6 Gauss–Legendre on
/// each face: independent of the element code's quadrature.
double enclosed_volume(const Scene& s, const Eigen::Matrix3Xd& x) {
  static const double gp[6] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                               0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
  static const double gw[6] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                               0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
  double V = 0;
  for (const auto& e : s.membranes) {
    if (e.nodes.size() == 3) {
      const Vec3 a = x.col(e.nodes[0]), b = x.col(e.nodes[1]), c = x.col(e.nodes[2]);
      V += a.dot(b.cross(c)) / 6.0;
      continue;
    }
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        const double s1 = gp[i], t = gp[j];
        const double H[4] = {0.25 * (1 - s1) * (1 - t), 0.25 * (1 + s1) * (1 - t), 0.25 * (1 + s1) * (1 + t),
                             0.25 * (1 - s1) * (1 + t)};
        const double Hs[4] = {-0.25 * (1 - t), 0.25 * (1 - t), 0.25 * (1 + t), -0.25 * (1 + t)};
        const double Ht[4] = {-0.25 * (1 - s1), -0.25 * (1 + s1), 0.25 * (1 + s1), 0.25 * (1 - s1)};
        Vec3 p = Vec3::Zero(), g1 = Vec3::Zero(), g2 = Vec3::Zero();
        for (int N = 0; N < 4; ++N) {
          p += H[N] * x.col(e.nodes[N]);
          g1 += Hs[N] * x.col(e.nodes[N]);
          g2 += Ht[N] * x.col(e.nodes[N]);
        }
        V += gw[i] * gw[j] * p.dot(g1.cross(g2)) / 3.0;
      }
  }
  return V;
}

class ClosedSurface : public ::testing::TestWithParam<bool> {};

TEST_P(ClosedSurface, LoadStiffnessSymmetricAndForceIsGradientOfPV) {
  const Scene s = closed_cube(3, GetParam(), 31);
  const StructuralModel m(s);
  const double p = s.pressure_groups[0].pressure;
  std::mt19937 gen(32);
  std::normal_distribution<double> nd;
  const Mat3 Q = verify::random_rotation(gen, 1.3);
  Eigen::Matrix3Xd x(3, m.n_nodes());
  for (int N = 0; N < m.n_nodes(); ++N)
    x.col(N) = Q * (1.2 * s.nodes[N]) + 0.02 * Vec3(nd(gen), nd(gen), nd(gen));
  const Vec u = verify::displacement_for(m, x);
  const Vec zero = Vec::Zero(m.n_dofs());
  ASSERT_GT(enclosed_volume(s, x), 1.0);  // outward orientation

  // Load stiffness ∂F_p/∂u = J(load_stiffness off) − J(on).
  PatternMatrix with(m.pattern()), without(m.pattern());
  m.jacobian(0, u, zero, zero, {1, 0, 0, true}, with);
  m.jacobian(0, u, zero, zero, {1, 0, 0, false}, without);
  const MatX Kp = without.to_dense() - with.to_dense();
  ASSERT_GT(Kp.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LE((Kp - Kp.transpose()).cwiseAbs().maxCoeff(), 1e-12 * Kp.cwiseAbs().maxCoeff());

  // F = ∂(pV)/∂x, V by independent quadrature and central differences (h = 1e-6 m).
  EnergyParts e;
  m.energy_parts(0, u, zero, e);  // f_ext = F_p (no gravity, no nodal loads)
  const double h = 1e-6;
  Vec grad(m.n_dofs());
  for (int d = 0; d < m.n_dofs(); ++d) {
    const auto [N, i] = m.dofs().owner(d);
    Eigen::Matrix3Xd xp = x, xm = x;
    xp(i, N) += h;
    xm(i, N) -= h;
    grad[d] = p * (enclosed_volume(s, xp) - enclosed_volume(s, xm)) / (2 * h);
  }
  EXPECT_LE((e.f_ext - grad).cwiseAbs().maxCoeff(), 1e-7 * grad.cwiseAbs().maxCoeff());
}

INSTANTIATE_TEST_SUITE_P(Pressure, ClosedSurface, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Quadrilaterals" : "Triangles"; });

TEST(Pressure, FlatPatchTotalLoadIsPAn) {
  // Tilted flat patch of two quads and two triangles, area computed by hand.
  const Mat3 R = Eigen::AngleAxisd(0.8, Vec3(0.2, 1, -0.3).normalized()).toRotationMatrix();
  std::vector<Vec3> local = {Vec3(0, 0, 0),     Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(0, 1, 0),
                             Vec3(1.1, 0.9, 0), Vec3(2, 1, 0), Vec3(1, 2, 0)};
  std::vector<Vec3> nodes;
  for (const auto& p : local) nodes.push_back(R * p);
  Scene s = test::bare_scene(nodes);
  s.membranes = {{{0, 1, 4, 3}, 0}, {{1, 2, 5, 4}, 0}, {{3, 4, 6}, 0}, {{4, 5, 6}, 0}};
  s.pressure_groups.push_back({"patch", {0, 1, 2, 3}, -80.0, TimeFunction(0.5)});
  const StructuralModel m(s);
  // Area from the shoelace formula in the local plane.
  auto area = [&](std::vector<int> ids) {
    double a = 0;
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const Vec3 &p = local[ids[k]], &q = local[ids[(k + 1) % ids.size()]];
      a += p.x() * q.y() - q.x() * p.y();
    }
    return 0.5 * a;
  };
  const double A = area({0, 1, 4, 3}) + area({1, 2, 5, 4}) + area({3, 4, 6}) + area({4, 5, 6});
  const Vec zero = Vec::Zero(m.n_dofs());
  EnergyParts e;
  m.energy_parts(0, zero, zero, e);
  Vec3 total = Vec3::Zero();
  for (int d = 0; d < m.n_dofs(); ++d) total[m.dofs().owner(d)[1]] += e.f_ext[d];
  const Vec3 expected = -80.0 * 0.5 * A * (R * Vec3(0, 0, 1));
  EXPECT_LE((total - expected).norm(), 1e-12 * expected.norm());
}

TEST(Pressure, TriangleLoadIsAThirdOfPAnAtEachNodeWithItsDerivative) {
  // A skewed, tilted triangle: F_N = p (x₁ − x₀) × (x₂ − x₀) / 6 at every node (the constant normal
  // of a linear triangle), and ∂F/∂x against central differences of F.
  const std::array<Vec3, 3> Y{Vec3(0.1, -0.2, 0.05), Vec3(1.3, 0.1, -0.2), Vec3(0.4, 0.9, 0.3)};
  const auto g = MembraneGeometry<3>::make(Y, "triangle");
  std::array<Vec3, 3> x{Vec3(0.12, -0.18, 0.07), Vec3(1.35, 0.08, -0.1), Vec3(0.38, 0.95, 0.41)};
  const double p = 137.0;
  MembraneVec<3> F, Fp, Fm;
  MembraneMat<3> Kp, K_fd;
  membrane_pressure<3>(g, p, x, F, &Kp);
  const Vec3 expected = p * (x[1] - x[0]).cross(x[2] - x[0]) / 6;
  for (int N = 0; N < 3; ++N)
    EXPECT_LE((F.segment<3>(3 * N) - expected).norm(), 1e-14 * expected.norm()) << "node " << N;
  const double h = 1e-6;
  for (int j = 0; j < 9; ++j) {
    auto xp = x, xm = x;
    xp[j / 3][j % 3] += h;
    xm[j / 3][j % 3] -= h;
    membrane_pressure<3>(g, p, xp, Fp, nullptr);
    membrane_pressure<3>(g, p, xm, Fm, nullptr);
    K_fd.col(j) = (Fp - Fm) / (2 * h);
  }
  EXPECT_LE((Kp - K_fd).cwiseAbs().maxCoeff(), 1e-8 * Kp.cwiseAbs().maxCoeff()) << Kp - K_fd;
}

}  // namespace
}  // namespace para
