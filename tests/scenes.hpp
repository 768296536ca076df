#pragma once
// Small scenes for the FE tests, in the paper's material (docs/formulation.md; docs/problems.md).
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

}  // namespace para::test
