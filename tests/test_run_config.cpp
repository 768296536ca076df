// Run configuration files (docs/run-config.md): `parabench --config run.json` runs what the file
// says, the command line replaces its values, every bad value is named with file, line, column
// and key path, and `--write-config RUN.h5` gives back the configuration a run resolved to, from
// which the same run comes out again (same counters, energy ledger and quantities of interest).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "para/io/hdf5_reader.hpp"
#include "para/io/json.hpp"
#include "run_parabench.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;
using test_support::at;
using test_support::contains;
using test_support::fresh_dir;
using test_support::Result;
using test_support::run_parabench;

void write(const fs::path& file, const std::string& text) {
  std::ofstream(file) << text;
}

json::Value summary_of(const fs::path& file) {
  return json::parse_file(file.string());
}

/// The summary's numbers that a repeated run must reproduce exactly: every counter, every energy
/// entry, every quantity of interest, t_final and status.
void expect_same_results(const json::Value& a, const json::Value& b) {
  EXPECT_EQ(at(a, "status").as_string(), at(b, "status").as_string());
  EXPECT_EQ(at(a, "t_final").as_number(), at(b, "t_final").as_number());
  for (const char* group : {"counters", "energy"}) {
    const json::Value& ga = at(a, group);
    const json::Value& gb = at(b, group);
    ASSERT_EQ(ga.size(), gb.size()) << group;
    for (std::size_t i = 0; i < ga.size(); ++i) {
      ASSERT_EQ(ga.key(i), gb.key(i)) << group;
      if (ga.items()[i].is_number()) {
        EXPECT_EQ(ga.items()[i].as_number(), gb.items()[i].as_number()) << group << "." << ga.key(i);
      }
    }
  }
  const json::Value& qa = at(a, "qoi");
  const json::Value& qb = at(b, "qoi");
  ASSERT_EQ(qa.size(), qb.size());
  for (std::size_t i = 0; i < qa.size(); ++i)
    EXPECT_EQ(at(qa.items()[i], "value").as_number(), at(qb.items()[i], "value").as_number()) << qa.key(i);
}

std::string parameter(const json::Value& summary, const std::string& key) {
  return at(at(summary, "parameters"), key).as_string();
}

TEST(RunConfig, RunIsRepeatedFromTheConfigurationItsRunFileRecords) {
  const fs::path d = fresh_dir("run-config-repeat");
  // Newmark's gamma by its alias, a derived beta, a problem parameter, a step and a limit.
  const Result first = run_parabench({"--problem",   "cross",
                                      "--smoke",     "--t-end",
                                      "1",           "--integrator",
                                      "newmark",     "--alpha",
                                      "0.6",         "--set",
                                      "pressure=20", "--dt",
                                      "0.025",       "--max-newton",
                                      "100000",      "--grow-max-iters",
                                      "3",           "--grow-hold-max",
                                      "5",           "--quiet",
                                      "--out",       (d / "a.h5").string()});
  ASSERT_EQ(first.code, 0) << first.err;
  const Result extracted = run_parabench({"--write-config", (d / "a.h5").string()});
  ASSERT_EQ(extracted.code, 0) << extracted.err;
  write(d / "run.json", extracted.out);

  // The file is a configuration with every parameter resolved, each as the run used it.
  const json::Value cfg = json::parse(extracted.out, "written configuration");
  EXPECT_EQ(at(cfg, "problem").as_string(), "cross");
  EXPECT_EQ(at(cfg, "integrator").as_string(), "newmark");
  EXPECT_EQ(at(at(cfg, "integrator_parameters"), "gamma").as_number(), 0.6);
  EXPECT_EQ(at(at(cfg, "integrator_parameters"), "beta").as_number(),
            0.25 * 1.1 * 1.1);  // (1/4)(1/2 + gamma)^2
  EXPECT_EQ(at(at(cfg, "parameters"), "pressure").as_number(), 20);
  EXPECT_TRUE(at(at(cfg, "parameters"), "smoke").as_bool());
  EXPECT_EQ(at(at(cfg, "run"), "dt").as_number(), 0.025);
  EXPECT_EQ(at(at(cfg, "run"), "t_end").as_number(), 1);
  EXPECT_EQ(at(at(cfg, "run"), "max_newton").as_number(), 100000);
  EXPECT_EQ(at(at(cfg, "run"), "grow_max_iters").as_number(), 3);
  EXPECT_EQ(at(at(cfg, "run"), "grow_hold_max").as_number(), 5);

  const Result again =
      run_parabench({"--config", (d / "run.json").string(), "--quiet", "--out", (d / "b.h5").string()});
  ASSERT_EQ(again.code, 0) << again.err;
  const json::Value a = summary_of(d / "a.summary.json"), b = summary_of(d / "b.summary.json");
  expect_same_results(a, b);
  EXPECT_GT(at(at(a, "counters"), "steps").as_number(), 0);
  // Every resolved parameter is the same; the repeat records its configuration file.
  for (const auto* key :
       {"integrator.gamma", "integrator.beta", "problem.pressure", "problem.mesh_size", "run.dt",
        "run.max_newton", "run.min_dt", "run.grow_max_iters", "run.grow_hold_max"})
    EXPECT_EQ(parameter(a, key), parameter(b, key)) << key;
  EXPECT_EQ(parameter(b, "input.config_file"), fs::absolute(d / "run.json").string());
  // ... and records the same resolved configuration (but for nothing).
  EXPECT_EQ(parameter(a, "run.config"), parameter(b, "run.config"));
}

TEST(RunConfig, SceneRunIsRepeatedWithItsDampingOverride) {
  const fs::path d = fresh_dir("run-config-scene");
  const fs::path data = fs::path(__FILE__).parent_path() / "data";
  const Result first = run_parabench({"--scene", (data / "square_scene.json").string(), "--t-end", "0.2",
                                      "--eta", "0.5", "--quiet", "--out", (d / "a.h5").string()});
  ASSERT_EQ(first.code, 0) << first.err;
  const Result extracted = run_parabench({"--write-config", (d / "a.h5").string()});
  ASSERT_EQ(extracted.code, 0) << extracted.err;
  const json::Value cfg = json::parse(extracted.out, "written configuration");
  EXPECT_EQ(at(cfg, "scene").as_string(), fs::absolute(data / "square_scene.json").string());
  EXPECT_EQ(at(at(cfg, "parameters"), "eta").as_number(), 0.5);
  write(d / "run.json", extracted.out);
  const Result again =
      run_parabench({"--config", (d / "run.json").string(), "--quiet", "--out", (d / "b.h5").string()});
  ASSERT_EQ(again.code, 0) << again.err;
  expect_same_results(summary_of(d / "a.summary.json"), summary_of(d / "b.summary.json"));
}

TEST(RunConfig, CommandLineReplacesTheFilesValues) {
  const fs::path d = fresh_dir("run-config-override");
  write(d / "run.json", R"({
  "problem": "taut_string",
  "integrator": "newmark",
  "integrator_parameters": {"gamma": 0.7},
  "run": {"dt": 0.0001, "t_end": 0.002, "output_every": 0.001}
})");
  // The file alone.
  const Result plain = run_parabench(
      {"--config", (d / "run.json").string(), "--quiet", "--summary", (d / "plain.json").string()});
  ASSERT_EQ(plain.code, 0) << plain.err;
  const json::Value p = summary_of(d / "plain.json");
  EXPECT_EQ(parameter(p, "integrator.gamma"), "0.7");
  EXPECT_EQ(parameter(p, "run.dt"), "0.0001");
  EXPECT_EQ(at(at(p, "counters"), "steps").as_number(), 20);
  // gamma replaced through its alias --alpha (no "given twice"), dt and the integrator's own
  // parameters from the command line.
  const Result over = run_parabench({"--config", (d / "run.json").string(), "--alpha", "0.6", "--dt",
                                     "0.0002", "--quiet", "--summary", (d / "over.json").string()});
  ASSERT_EQ(over.code, 0) << over.err;
  const json::Value o = summary_of(d / "over.json");
  EXPECT_EQ(parameter(o, "integrator.gamma"), "0.6");
  EXPECT_EQ(parameter(o, "run.dt"), "0.0002");
  EXPECT_EQ(parameter(o, "run.t_end"), "0.002");
  EXPECT_EQ(at(at(o, "counters"), "steps").as_number(), 10);
  // Another problem from the command line replaces the file's.
  const Result other = run_parabench({"--config", (d / "run.json").string(), "--problem", "sdof", "--quiet",
                                      "--summary", (d / "other.json").string()});
  ASSERT_EQ(other.code, 0) << other.err;
  EXPECT_EQ(parameter(summary_of(d / "other.json"), "problem"), "sdof");
  // --static replaces the file's integrator.
  write(d / "static.json", R"({"problem": "catenary", "integrator": "newmark", "run": {"t_end": 1}})");
  const Result st = run_parabench({"--config", (d / "static.json").string(), "--static", "--quiet"});
  EXPECT_EQ(st.code, 0) << st.err;
}

/// The InputError message of a run with configuration `text` and the extra `args`.
std::string config_error(const std::string& text, const std::vector<std::string>& args = {}) {
  const fs::path d = fresh_dir("run-config-error");
  write(d / "run.json", text);
  std::vector<std::string> a = {"--config", (d / "run.json").string(), "--quiet"};
  a.insert(a.end(), args.begin(), args.end());
  const Result r = run_parabench(a);
  EXPECT_EQ(r.code, 2) << text << "\n" << r.out;
  return r.err;
}

TEST(RunConfig, BadValuesAreNamedWithFileLineAndKey) {
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\",\n \"run\": {\"dtt\": 0.1}}"),
                       "run.json:2:10: run.dtt: unknown key; did you mean 'dt'?"));
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\",\n \"run\": {\"dt\": \"0.1\"}}"),
                       "run.json:2:16: run.dt: expected a number, got \"0.1\""));
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\",\n \"run\": {\"dt\": -1}}"),
                       "run.json:2:16: run.dt: -1 is out of range (expected > 0)"));
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\", \"run\": {\"max_steps\": 2.5}}"),
                       "run.max_steps: expected an integer, got 2.5"));
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\", \"run\": {\"steady\": 1}}"),
                       "run.steady: expected true or false, got 1"));
  EXPECT_TRUE(
      contains(config_error("{\"problem\": \"sdof\",\n \"integrator_parameters\": {\"gama\": 0.6}}"),
               "run.json:2:36: integrator_parameters.gama: not a parameter of integrator 'newmark'; did "
               "you mean 'gamma'?"));
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\",\n \"integrator_parameters\": {\"gamma\": 0.2}}"),
                       "run.json:2:37: integrator_parameters.gamma: integrator 'newmark': parameter 'gamma' "
                       "= '0.2': out of range"));
  EXPECT_TRUE(contains(
      config_error("{\"problem\": \"cross\",\n \"parameters\": {\"mesh_size\": -1}}"),
      "run.json:2:30: parameters.mesh_size: problem 'cross': parameter 'mesh_size' = '-1': out of range"));
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\", \"integrator\": \"newmrk\"}"),
                       "run.json:1:35: integrator: unknown integrator 'newmrk'"));
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\", \"scene\": \"x.json\"}"),
                       "scene: give \"problem\" or \"scene\", not both"));
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\", \"out\": \"x.h5\"}"), "out: unknown key"));
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\", }"), "run.json:1:"));  // strict JSON
  const std::string scene = (fs::path(__FILE__).parent_path() / "data" / "square_scene.json").string();
  EXPECT_TRUE(contains(config_error("{\"scene\": \"" + scene + "\",\n \"parameters\": {\"mesh_size\": 0.1}}"),
                       "run.json:2:30: parameters.mesh_size: a scene file has no problem parameters"));
  // The cross-option checks see both sources: a tolerance without --steady.
  EXPECT_TRUE(contains(config_error("{\"problem\": \"sdof\", \"run\": {\"steady_ke_tol\": 1e-6}}"),
                       "--steady-ke-tol: only with --steady"));
  // A file that is not there, and the option given twice.
  const Result missing = run_parabench({"--config", "/nonexistent/run.json"});
  EXPECT_EQ(missing.code, 2);
  EXPECT_TRUE(contains(missing.err, "/nonexistent/run.json")) << missing.err;
  const Result twice = run_parabench({"--config", "a.json", "--config", "b.json"});
  EXPECT_EQ(twice.code, 2);
  EXPECT_TRUE(contains(twice.err, "--config: given twice")) << twice.err;
}

TEST(RunConfig, WriteConfigNeedsARunFileThatRecordsOne) {
  const fs::path d = fresh_dir("run-config-write");
  write(d / "not.h5", "not HDF5");
  const Result bad = run_parabench({"--write-config", (d / "not.h5").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(contains(bad.err, "--write-config")) << bad.err;
  const Result none = run_parabench({"--write-config", (d / "none.h5").string()});
  EXPECT_EQ(none.code, 2);
  EXPECT_TRUE(contains(none.err, "no such file")) << none.err;
  const Result with_more = run_parabench({"--write-config", (d / "not.h5").string(), "--quiet"});
  EXPECT_EQ(with_more.code, 2);
  EXPECT_TRUE(contains(with_more.err, "--write-config: given alone")) << with_more.err;
}

TEST(RunConfig, RestartOfARunStartedFromAConfigurationChecksItIsUnchanged) {
  const fs::path d = fresh_dir("run-config-restart");
  const std::string cfg =
      R"({"problem": "taut_string", "run": {"dt": 0.0001, "t_end": 0.002, "output_every": 0.001}})";
  write(d / "run.json", cfg);
  const Result half =
      run_parabench({"--config", (d / "run.json").string(), "--quiet", "--out", (d / "half.h5").string()});
  ASSERT_EQ(half.code, 0) << half.err;
  const Result rest = run_parabench({"--restart", (d / "half.h5").string(), "--t-end", "0.004", "--quiet",
                                     "--out", (d / "rest.h5").string()});
  ASSERT_EQ(rest.code, 0) << rest.err;
  EXPECT_EQ(Hdf5Reader((d / "rest.h5").string()).attribute("/run", "run.t_end"), "0.004");
  // A restart may not bring a configuration of its own ...
  const Result with_config = run_parabench({"--restart", (d / "half.h5").string(), "--config",
                                            (d / "run.json").string(), "--out", (d / "x.h5").string()});
  EXPECT_EQ(with_config.code, 2);
  EXPECT_TRUE(contains(with_config.err, "--config would change the recorded configuration"))
      << with_config.err;
  // ... and the recorded one must be unchanged.
  write(d / "run.json",
        R"({"problem": "taut_string", "run": {"dt": 0.0002, "t_end": 0.002, "output_every": 0.001}})");
  const Result changed = run_parabench({"--restart", (d / "half.h5").string(), "--t-end", "0.004", "--quiet",
                                        "--out", (d / "rest2.h5").string()});
  EXPECT_EQ(changed.code, 2);
  EXPECT_TRUE(contains(changed.err, "has changed since the run")) << changed.err;
}

}  // namespace
}  // namespace para
