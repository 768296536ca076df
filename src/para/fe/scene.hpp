#pragma once
/// A cable–membrane model as plain data (SI units): what a problem generator or a scene file
/// produces and StructuralModel validates and assembles. Indices are 0-based.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "para/fe/material.hpp"
#include "para/fe/time_function.hpp"
#include "para/types.hpp"

namespace para {

struct MembraneProperties {
  std::string name = "membrane";
  double youngs_modulus = 0;  ///< E (Pa)
  double poisson_ratio = 0;   ///< ν
  double thickness = 0;       ///< h (m)
  double density = 0;         ///< ρ (kg/m³)
  /// Optional constitutive law; St Venant–Kirchhoff from (E, ν, h) when null.
  std::shared_ptr<const MembraneMaterial> material;
  /// Isotropic prestretch s > 0 of the mesh over the stress-free fabric (1: the mesh is stress-free;
  /// MembraneGeometry::make).
  double prestretch = 1.0;
};

struct CableProperties {
  std::string name = "cable";
  double axial_stiffness = 0;   ///< EA (N)
  double linear_density = 0;    ///< ρ_c A_c (kg/m)
  double diameter = 0;          ///< d_c (m), for drag
  double drag_coefficient = 0;  ///< C_D,n of the normal flow (0: no drag)
  bool tension_only = true;     ///< false: a bar that also carries compression (fe/cable.hpp)
};

struct MembraneElement {
  std::vector<int> nodes;  ///< 3 (triangle) or 4 (quadrilateral), counter-clockwise about the normal
  int property = 0;
};

struct CableElement {
  std::array<int, 2> nodes{};
  int property = 0;
  double cut_length = 0;  ///< L0 (m) at t = 0 scale; may exceed the node distance (slack)
  int schedule = -1;      ///< index into Scene::schedules: L0(t) = L0 · s(t); -1 = constant
};

/// A named set of cable elements, reported together in the run file (group tension series).
/// In a line group the elements form lines: maximal chains whose interior nodes are shared by
/// exactly two cable elements and carry no membrane or point mass; each line's two end elements
/// give the tension at its ends.
struct CableGroup {
  std::string name;         ///< letters, digits, '_', '-', '.' (an HDF5 group name)
  std::vector<int> cables;  ///< cable element indices, each at most once
  bool is_line = true;      ///< report the tension at the ends of each line
};

struct PointMass {
  int node = 0;
  double mass = 0;       ///< kg
  double drag_area = 0;  ///< C_D S (m²), 0 = no drag
};

struct NodalLoad {
  int node = 0;
  Vec3 force = Vec3::Zero();  ///< N
  int schedule = -1;          ///< force · s(t); -1 = constant
};

struct PressureGroup {
  std::string name = "pressure";
  std::vector<int> membranes;  ///< membrane element indices
  double pressure = 0;         ///< net pressure p (Pa) along g₁ × g₂
  TimeFunction factor{1.0};    ///< ψ(t)
};

struct Air {
  double density = 0;        ///< ρ_air (kg/m³); 0 = no drag anywhere
  Vec3 wind = Vec3::Zero();  ///< m/s
};

/// A prescribed displacement of one constrained component: u(t) = amplitude · ψ(t), velocity
/// amplitude · ψ'(t) (the slope of the segment ending at t), acceleration 0 between the
/// schedule's breakpoints (docs/scene-format.md, "fixed").
struct PrescribedMotion {
  int node = 0;
  int component = 0;     ///< 0 x, 1 y, 2 z
  double amplitude = 0;  ///< m
  int schedule = -1;     ///< index into Scene::schedules; -1 = constant 1
};

/// Rayleigh damping C = η(t) M + λ K(u) (docs/formulation.md §6).
struct Damping {
  TimeFunction eta{0.0};  ///< η(t) (1/s)
  double lambda = 0;      ///< λ (s)
};

struct Scene {
  std::vector<Vec3> nodes;                   ///< reference (cut-pattern) coordinates Y
  std::vector<std::array<bool, 3>> fixed;    ///< per node (empty: all free)
  std::vector<PrescribedMotion> prescribed;  ///< non-zero motions of fixed components (others stay at 0)
  std::vector<MembraneProperties> membrane_properties;
  std::vector<CableProperties> cable_properties;
  std::vector<MembraneElement> membranes;
  std::vector<CableElement> cables;
  std::vector<CableGroup> cable_groups;  ///< named cable sets (an element may be in several)
  std::vector<PointMass> point_masses;
  std::vector<NodalLoad> nodal_loads;
  std::vector<PressureGroup> pressure_groups;
  std::vector<TimeFunction> schedules;
  Vec3 gravity = Vec3::Zero();  ///< m/s²
  Air air;
  Damping damping;
  bool lumped_mass = false;       ///< use the lumped mass in r (default consistent)
  bool lumped_cable_mass = true;  ///< cable mass half to each node, else (1/3, 1/6)
};

}  // namespace para
