#include "para/fe/scene_measures.hpp"

#include <stdexcept>

namespace para {

namespace {

/// ½ (x₂ − x₀) × (x₃ − x₁) of a triangle (x₃ = x₂) or quadrilateral: its vector area.
Vec3 vector_area(const Eigen::Matrix3Xd& x, const std::vector<int>& n) {
  const int last = n.size() == 4 ? n[3] : n[2];
  return 0.5 * (x.col(n[2]) - x.col(n[0])).cross(x.col(last) - x.col(n[1]));
}

}  // namespace

double projected_area(const StructuralModel& m, const Eigen::Matrix3Xd& x, const std::vector<int>& elements,
                      const Vec3& n) {
  Vec3 a = Vec3::Zero();
  for (int e : elements) a += vector_area(x, m.scene().membranes[e].nodes);
  return a.dot(n);
}

double volume_with_symmetry_plane(const StructuralModel& m, const Eigen::Matrix3Xd& x,
                                  const std::vector<int>& elements) {
  double v = 0;
  for (int e : elements) {
    const std::vector<int>& n = m.scene().membranes[e].nodes;
    if (n.size() == 3) {
      v += (x(1, n[0]) + x(1, n[1]) + x(1, n[2])) / 3 * vector_area(x, n)(1);
    } else {  // two triangles (0, 1, 2) and (0, 2, 3)
      const std::vector<int> t1{n[0], n[1], n[2]}, t2{n[0], n[2], n[3]};
      v += (x(1, n[0]) + x(1, n[1]) + x(1, n[2])) / 3 * vector_area(x, t1)(1);
      v += (x(1, n[0]) + x(1, n[2]) + x(1, n[3])) / 3 * vector_area(x, t2)(1);
    }
  }
  return v;
}

const std::vector<int>& cable_group(const StructuralModel& m, const std::string& name) {
  for (const CableGroup& g : m.scene().cable_groups)
    if (g.name == name) return g.cables;
  throw std::logic_error("QoI: the scene has no cable group '" + name + "'");
}

}  // namespace para
