#pragma once
/// Measures of a structural model's configuration that the problems' quantities of interest use
/// (para/qoi.hpp has the model-free signal tools).
#include <string>
#include <vector>

#include "para/fe/structural_model.hpp"
#include "para/types.hpp"

namespace para {

/// Signed area of the membranes `elements` (scene indices) projected on the plane normal to the
/// unit vector `n`: Σ_e a_e · n, a_e = ½ (x₂ − x₀) × (x₃ − x₁) the element's vector area (a
/// triangle repeats its last node); positive where the elements' normals point along n.
double projected_area(const StructuralModel& m, const Eigen::Matrix3Xd& x, const std::vector<int>& elements,
                      const Vec3& n);

/// Volume enclosed by the membranes `elements` and the symmetry plane y = 0, by the divergence
/// theorem with the field (0, y, 0): V = Σ_e ȳ_e a_e,y (ȳ the centroid; exact for flat
/// triangles, a quadrilateral split into two; faces on y = 0 contribute nothing). The
/// elements' normals must point out of the volume.
double volume_with_symmetry_plane(const StructuralModel& m, const Eigen::Matrix3Xd& x,
                                  const std::vector<int>& elements);

/// The cable elements of the scene's cable group `name`; throws std::logic_error if the scene
/// has no such group (a problem's own error).
const std::vector<int>& cable_group(const StructuralModel& m, const std::string& name);

}  // namespace para
