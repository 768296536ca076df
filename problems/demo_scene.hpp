#pragma once
/// A small canopy-like scene that has every term of the FE core: a square membrane of mixed
/// quadrilaterals and triangles, edge tapes, four suspension lines to a payload with drag,
/// follower pressure, gravity, air drag and Rayleigh damping. Used by the demo program, the
/// assembled-model tests and the benchmarks (its size scales with `cells`).
#include "para/fe/scene.hpp"

namespace para {

struct DemoSceneOptions {
  int cells = 8;              ///< cells per side of the square canopy (≥ 2)
  double side = 2.0;          ///< m
  double line_length = 3.0;   ///< cut length of each suspension line (m)
  int line_segments = 4;      ///< cable elements per line
  double pressure = 10.0;     ///< Pa (p·A ≈ 40 N against a 49 N payload: the canopy holds the payload)
  double payload_mass = 5.0;  ///< kg
  double eta = 0.5;           ///< mass damping (1/s)
  double lambda = 0.0;        ///< stiffness damping (s)
};

/// Paper material (E = 0.207 GPa, ν = 0.3, h = 3.048e-5 m, ρ = 309.3 kg/m³, cable area 9.29e-6 m²).
Scene demo_scene(const DemoSceneOptions& o = {});

}  // namespace para
