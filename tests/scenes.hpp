#pragma once
// Small scenes for the FE tests, in the paper's material (docs/formulation.md; docs/problems.md).
#include <cstring>

#include "para/fe/scene.hpp"

namespace para::test {

constexpr double kE = 0.207e9, kNu = 0.3, kH = 3.048e-5, kRho = 309.3, kCableArea = 9.29e-6;

inline MembraneProperties fabric() {
  return {"fabric", kE, kNu, kH, kRho, nullptr};
}
inline CableProperties tape(double diameter = 0.0, double cd = 0.0) {
  return {"tape", kE * kCableArea, kRho * kCableArea, diameter, cd};
}

/// Scene with the given nodes, one fabric and one tape property, nothing else.
inline Scene bare_scene(std::vector<Vec3> nodes) {
  Scene s;
  s.nodes = std::move(nodes);
  s.membrane_properties.push_back(fabric());
  s.cable_properties.push_back(tape());
  return s;
}

/// A point mass m on a massless tension-only cable (axial stiffness EA, rest length L) from a
/// fixed node at the origin to `bob`, under gravity g along −z: the pendulum of the
/// verification tests.
inline Scene pendulum_scene(const Vec3& bob, double EA, double m, double L, double g) {
  Scene s;
  s.nodes = {Vec3(0, 0, 0), bob};
  s.fixed = {{true, true, true}, {false, false, false}};
  s.cable_properties.push_back({"rod", EA, 0.0, 0.0, 0.0});
  s.cables.push_back({{0, 1}, 0, L, -1});
  s.point_masses.push_back({1, m, 0.0});
  s.gravity = Vec3(0, 0, -g);
  return s;
}

/// a and b the same bytes (−0 ≠ +0; a NaN equals only the same NaN).
inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
inline bool same_bits(const Vec& a, const Vec& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same_bits(a[i], b[i])) return false;
  return true;
}

}  // namespace para::test
