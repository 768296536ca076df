#include "para/cli/run_config.hpp"

#include <filesystem>

#include "para/io/json.hpp"
#include "para/io/json_reader.hpp"

namespace para {

const std::vector<RunConfigKey>& run_config_keys() {
  using K = RunConfigKey::Kind;
  static const std::vector<RunConfigKey> keys = {
      {"dt", K::Real},
      {"t_end", K::Real},
      {"output_every", K::Real},
      {"snapshot_every", K::Count},
      {"min_dt", K::Real},
      {"max_steps", K::Count},
      {"max_newton", K::Count},
      {"grow_max_iters", K::Count},
      {"grow_hold_max", K::Count},
      {"max_wall", K::Real},
      {"max_snapshots", K::Count},
      {"checkpoint_every", K::Real},
      {"energy_tol", K::Real},
      {"unstable_energy_factor", K::Real},
      {"stability_check", K::Flag},
      {"steady", K::Flag},
      {"steady_ke_tol", K::Real},
      {"steady_residual_tol", K::Real},
      {"adaptive", K::Flag},
      {"rtol", K::Real},
      {"atol", K::Real},
      {"error_per", K::Text},
  };
  return keys;
}

namespace {

using json::Value;

/// A parameter value as text: a number (read back as the same double), a boolean or a string.
std::string parameter_text(const json::Reader& r, const Value& v, const std::string& path) {
  if (v.is_number()) return json::number_text(v.as_number());
  if (v.is_bool()) return v.as_bool() ? "true" : "false";
  if (v.is_string()) return v.as_string();
  r.expected(v, path, "a number, a boolean or a string");
}

ConfigEntry entry(const json::Reader& r, const Value& v, const std::string& key, const std::string& path,
                  std::string value) {
  return ConfigEntry{key, std::move(value), r.where(v.location()) + ": " + path};
}

std::vector<ConfigEntry> parameter_entries(const json::Reader& r, const Value& obj, const std::string& path) {
  r.object(obj, path, "an object of parameter values");
  std::vector<ConfigEntry> out;
  for (std::size_t i = 0; i < obj.size(); ++i) {
    const std::string p = json::child(path, obj.key(i));
    out.push_back(entry(r, obj.items()[i], obj.key(i), p, parameter_text(r, obj.items()[i], p)));
  }
  return out;
}

}  // namespace

RunConfig read_run_config(const std::string& path) {
  return parse_run_config(json::read_text_file(path), path);
}

RunConfig parse_run_config(std::string_view text, const std::string& path) {
  const Value root = json::parse(text, path);
  const json::Reader r(path);
  r.object(root, "(top level)", "a JSON object at the top level");
  json::reject_nul(r, root, "");
  r.keys(root, "",
         {"description", "problem", "scene", "parameters", "integrator", "integrator_parameters", "run"});
  RunConfig c;
  c.path = path;
  if (root.find("problem") && root.find("scene"))
    r.fail(*root.find("scene"), "scene", "give \"problem\" or \"scene\", not both");
  if (const Value* v = root.find("description")) r.string(*v, "description", "a string");
  if (const Value* v = root.find("problem")) {
    const std::string& name = r.string(*v, "problem", "a registered problem name");
    if (name.empty()) r.expected(*v, "problem", "a registered problem name");
    c.problem = entry(r, *v, "problem", "problem", name);
  }
  if (const Value* v = root.find("scene")) {
    const std::string& file = r.string(*v, "scene", "a scene file's path");
    if (file.empty()) r.expected(*v, "scene", "a scene file's path");
    // Relative to the configuration file, as a scene file's mesh is to the scene file.
    const std::filesystem::path p(file);
    c.scene = entry(r, *v, "scene", "scene",
                    p.is_absolute() ? file : (std::filesystem::path(path).parent_path() / p).string());
  }
  if (const Value* v = root.find("integrator")) {
    const std::string& name = r.string(*v, "integrator", "an integrator name");
    if (name.empty()) r.expected(*v, "integrator", "an integrator name");
    c.integrator = entry(r, *v, "integrator", "integrator", name);
  }
  if (const Value* v = root.find("parameters")) c.parameters = parameter_entries(r, *v, "parameters");
  if (const Value* v = root.find("integrator_parameters"))
    c.integrator_parameters = parameter_entries(r, *v, "integrator_parameters");
  if (const Value* run = root.find("run")) {
    r.object(*run, "run", "an object of run options");
    std::vector<std::string> names;
    for (const RunConfigKey& k : run_config_keys()) names.emplace_back(k.name);
    r.keys(*run, "run", names);
    for (std::size_t i = 0; i < run->size(); ++i) {
      const Value& v = run->items()[i];
      const std::string& key = run->key(i);
      const std::string p = json::child("run", key);
      std::string text;
      for (const RunConfigKey& k : run_config_keys()) {
        if (key != k.name) continue;
        switch (k.kind) {
          case RunConfigKey::Kind::Real:
            text = json::number_text(r.number(v, p, "a number"));
            break;
          case RunConfigKey::Kind::Count:
            text = std::to_string(r.integer(v, p, "an integer"));
            break;
          case RunConfigKey::Kind::Flag:
            text = r.boolean(v, p, "true or false") ? "true" : "false";
            break;
          case RunConfigKey::Kind::Text:
            text = r.string(v, p, "a string");
            break;
        }
      }
      c.run.push_back(entry(r, v, key, p, text));
    }
  }
  return c;
}

}  // namespace para
