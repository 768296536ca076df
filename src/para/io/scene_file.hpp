#pragma once
/// Scene files: a user's model in JSON, read into a Scene plus the run settings it carries
/// (end time, step, output schedule, initial state, probes). The format is documented in
/// docs/scene-format.md; in short, a top-level object with
///   units, description, nodes | mesh, node_sets, materials, membrane_properties,
///   cable_properties, membranes, cables, point_masses, nodal_loads, gravity, pressure_groups,
///   schedules, air, damping, mass_matrix, fixed, initial, probes, time.
/// Node references are 0-based indices into "nodes", or Gmsh node tags when the nodes come
/// from "mesh"; a string names a one-node group. Unknown keys are errors.
///
/// Every error is an InputError "FILE:LINE:COL: KEY.PATH: expected ..., got ...": the file,
/// the place in it, the key path (e.g. cables[3].cut_length) and what was expected. Values are
/// checked, never clamped. A mesh error carries the mesh file's own "MESH:LINE:" after the
/// scene's place. The finished Scene is handed to StructuralModel, whose own checks (degenerate
/// elements, massless nodes, ...) are rethrown as "FILE: ...".
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "para/fe/dof_map.hpp"
#include "para/fe/scene.hpp"
#include "para/problem.hpp"  // Probe (node = Scene node index)
#include "para/state.hpp"

namespace para {

/// A scene file, read and checked.
struct SceneFile {
  std::string path;         ///< the scene file, as given
  std::string description;  ///< "description", if any
  Scene scene;
  // Run settings ("time").
  double t_end = 0;                    ///< end time (s), > 0
  std::optional<double> dt;            ///< step (s), > 0, if given
  double output_every = 0;             ///< output interval (s); 0 = after every accepted step
  double snapshot_interval = 0;        ///< full-field snapshot interval (s); 0 = none or snapshot_times
  std::vector<double> snapshot_times;  ///< explicit snapshot times (s), increasing, in [0, t_end]
  // Initial state ("initial"), per node; zero where not given.
  Eigen::Matrix3Xd initial_displacement;  ///< 3 × n_nodes (m)
  Eigen::Matrix3Xd initial_velocity;      ///< 3 × n_nodes (m/s)
  std::vector<Probe> probes;              ///< in file order
  // Mesh provenance.
  std::string mesh_file;                ///< the mesh file read (resolved path), empty for inline nodes
  std::vector<std::int64_t> node_tags;  ///< Gmsh tag of each Scene node; empty for inline nodes
};

/// A problem file: a registered problem with parameter overrides, written as
///   {"problem": "cross", "description": "...", "parameters": {"mesh_size": 0.2, "smoke": true}}
/// Parameter values are numbers, booleans or strings; they are checked by the problem's own
/// declared specs when the problem is made (command-line --set values override them).
struct ProblemFile {
  std::string path;
  std::string problem;
  std::string description;
  ParamSet parameters;                       ///< key → value text
  std::map<std::string, std::string> where;  ///< key → "FILE:LINE:COL", for messages
};

/// The problem file at `path`, or nullopt if the file is a scene (its top level has no "problem"
/// key). Throws InputError naming the file, line and key on malformed JSON or a bad key/value.
std::optional<ProblemFile> read_problem_file(const std::string& path);

/// Reads, checks and validates the scene file at `path` (a StructuralModel is built from it and
/// discarded). Throws InputError naming the file, key path, line and expectation.
SceneFile load_scene_file(const std::string& path);

/// The same for scene text already in memory; `path` names it in messages and its folder is
/// where a relative "mesh.file" is looked for.
SceneFile parse_scene_file(std::string_view text, const std::string& path);

/// The initial State (t = 0) on the free DOFs of `dofs`: u and v from the file's initial
/// displacement and velocity, a = 0 (an integrator's init() makes it consistent).
State initial_state(const SceneFile& file, const DofMap& dofs);

}  // namespace para
