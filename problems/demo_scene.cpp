#include "demo_scene.hpp"

#include <cmath>
#include "para/status.hpp"

namespace para {

Scene demo_scene(const DemoSceneOptions& o) {
  if (o.cells < 2) throw InputError("demo scene: cells must be >= 2");
  if (o.line_segments < 1) throw InputError("demo scene: line_segments must be >= 1");
  Scene s;
  const double E = 0.207e9, nu = 0.3, h = 3.048e-5, rho = 309.3, area = 9.29e-6;
  s.membrane_properties.push_back({"fabric", E, nu, h, rho, nullptr});
  s.cable_properties.push_back({"tape", E * area, rho * area, 0.0034, 1.0});
  const int n = o.cells;
  const double dx = o.side / n;
  auto node_id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.nodes.emplace_back(i * dx - 0.5 * o.side, j * dx - 0.5 * o.side, 0.0);
  // Left half quadrilaterals, right half two triangles per cell.
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = node_id(i, j), b = node_id(i + 1, j), c = node_id(i + 1, j + 1), d = node_id(i, j + 1);
      if (i < n / 2) {
        s.membranes.push_back({{a, b, c, d}, 0});
      } else {
        s.membranes.push_back({{a, b, c}, 0});
        s.membranes.push_back({{a, c, d}, 0});
      }
    }
  // Edge tapes along the boundary, cut at the node distance.
  auto tape = [&](int p, int q) { s.cables.push_back({{p, q}, 0, (s.nodes[q] - s.nodes[p]).norm(), -1}); };
  for (int i = 0; i < n; ++i) {
    tape(node_id(i, 0), node_id(i + 1, 0));
    tape(node_id(i, n), node_id(i + 1, n));
    tape(node_id(0, i), node_id(0, i + 1));
    tape(node_id(n, i), node_id(n, i + 1));
  }
  // Payload below the centre, four lines from the corners.
  const int payload = static_cast<int>(s.nodes.size());
  s.nodes.emplace_back(0.0, 0.0, -0.8 * o.line_length);
  const int corners[4] = {node_id(0, 0), node_id(n, 0), node_id(n, n), node_id(0, n)};
  for (int corner : corners) {
    const Vec3 p0 = s.nodes[corner], p1 = s.nodes[payload];
    int prev = corner;
    for (int k = 1; k <= o.line_segments; ++k) {
      int next = payload;
      if (k < o.line_segments) {
        next = static_cast<int>(s.nodes.size());
        s.nodes.push_back(p0 + (p1 - p0) * (static_cast<double>(k) / o.line_segments));
      }
      s.cables.push_back({{prev, next}, 0, o.line_length / o.line_segments, -1});
      prev = next;
    }
  }
  s.point_masses.push_back({payload, o.payload_mass, 0.5});
  PressureGroup g;
  g.name = "canopy";
  for (int e = 0; e < static_cast<int>(s.membranes.size()); ++e) g.membranes.push_back(e);
  g.pressure = o.pressure;
  g.factor = TimeFunction::ramp(0.0, 0.0, 0.5, 1.0);
  s.pressure_groups.push_back(std::move(g));
  s.gravity = Vec3(0, 0, -9.81);
  s.air.density = 1.222;
  s.damping.eta = TimeFunction::ramp(0.0, o.eta, 2.0, 0.1 * o.eta);
  s.damping.lambda = o.lambda;
  return s;
}

}  // namespace para
