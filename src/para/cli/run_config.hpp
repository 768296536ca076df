#pragma once
/// A run configuration file (`parabench --config run.json`): the problem or scene, the
/// integrator, the parameters of both and the run options in one strict JSON file, read by the
/// checked reader (json_reader.hpp). Its format (docs/run-config.md):
///
///   { "description": "...",
///     "problem": "cross",               (or "scene": "my_scene.json", relative to this file)
///     "parameters": {"smoke": true},    (problem parameters; for a scene only eta, lambda)
///     "integrator": "newmark",
///     "integrator_parameters": {"gamma": 0.6},
///     "run": {"dt": 0.01, "t_end": 15, "max_newton": 50000, "steady": false, ...} }
///
/// Every value keeps where it was written: the command line checks it and names the place
/// ("run.json:7:13: run.dt: ..."). The command line overrides the file (command_line.hpp).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace para {

/// One value of the file: its key, its text (numbers written so that they read back as the same
/// double; booleans "true"/"false") and "FILE:LINE:COL: KEYPATH" for messages.
struct ConfigEntry {
  std::string key;
  std::string value;
  std::string where;
};

struct RunConfig {
  std::string path;
  std::optional<ConfigEntry> problem;     ///< a registered problem
  std::optional<ConfigEntry> scene;       ///< a scene file, its path made relative to the cwd
  std::optional<ConfigEntry> integrator;  ///< an integrator name
  std::vector<ConfigEntry> parameters;    ///< problem parameters
  std::vector<ConfigEntry> integrator_parameters;
  /// Run options, keyed by their command-line names with '_' ("t_end", "stability_check").
  std::vector<ConfigEntry> run;
};

/// The keys of the file's "run" object and what each holds.
struct RunConfigKey {
  const char* name;
  enum class Kind { Real, Count, Flag, Text } kind;
};
const std::vector<RunConfigKey>& run_config_keys();

/// Checks the configuration `text`, named `path` in messages (relative scene paths are taken
/// relative to `path`'s folder).
RunConfig parse_run_config(std::string_view text, const std::string& path);

/// Reads and checks `path`: unknown keys (with the nearest known one), wrong types, both
/// "problem" and "scene", are InputErrors naming the file, line, column and key path.
RunConfig read_run_config(const std::string& path);

}  // namespace para
