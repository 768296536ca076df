// The parabench options that reach a problem's parameters (--eta, --lambda, --mesh-size, --smoke),
// problem files (a registered problem with parameter overrides, read through --scene), a
// problem's default integrator, and an interrupted run: a real parabench process sent SIGINT
// leaves a readable run file marked interrupted and exits 130.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "driver.hpp"
#include "para/fe/structural_model.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/hdf5_writer.hpp"
#include "problem_registry.hpp"
#include "run_parabench.hpp"

extern char** environ;

namespace para {
namespace {

namespace fs = std::filesystem;

using test_support::Result;
using test_support::run_parabench;

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// A falling drag body with the four shorthand parameters and a default integrator, registered
/// once in the process-wide registry under a name no real problem uses.
class KnobProblem final : public Problem {
 public:
  KnobProblem(const ResolvedParams& p, IntegratorChoice choice)
      : params_(p.as_param_set()), eta_(p.real("eta")), choice_(std::move(choice)) {}
  std::string_view name() const override { return "test_knobs"; }
  std::unique_ptr<Model> make_model() const override {
    Scene s;
    s.nodes = {Vec3::Zero()};
    s.point_masses = {{0, 1.0, 0.1}};
    s.gravity = Vec3(0, 0, -9.81);
    s.air.density = 1.2;
    s.damping.eta = TimeFunction(eta_);
    return std::make_unique<StructuralModel>(std::move(s));
  }
  State initial_state(const Model& m) const override {
    State s;
    s.u = s.v = Vec::Zero(m.n_dofs());
    return s;
  }
  TimeSpan time_span() const override { return {0.0, 0.1, 0.01, 0.05, {}}; }
  std::vector<Probe> probes() const override { return {{"payload", 0}}; }
  IntegratorChoice default_integrator() const override { return choice_; }
  ParamSet describe() const override { return params_; }

 private:
  ParamSet params_;
  double eta_;
  IntegratorChoice choice_;
};

void register_knob_problem() {
  static const bool done = [] {
    using S = ParamSpec;
    const std::vector<ParamSpec> specs = {S::real("mesh_size", 0.1, 0, 1, "element size (m)").open_min(),
                                          S::boolean("smoke", false, "smoke variant"),
                                          S::real("eta", 0.5, 0, 10, "mass damping (1/s)"),
                                          S::real("lambda", 0.0, 0, 1, "stiffness damping (s)")};
    problems().add(
        "test_knobs", specs,
        [](const ResolvedParams& p) {
          return std::make_unique<KnobProblem>(
              p, IntegratorChoice{"generalized_alpha", {{"rho_inf", "0.7"}}, "dissipation for the test"});
        },
        "test problem");
    problems().add(
        "test_knobs_newmark", specs,
        [](const ResolvedParams& p) {
          return std::make_unique<KnobProblem>(p,
                                               IntegratorChoice{"newmark", {{"gamma", "0.6"}}, "gamma 0.6"});
        },
        "test problem with a Newmark default");
    return true;
  }();
  (void)done;
}

TEST(CliOptions, ShorthandsReachTheProblemParameters) {
  register_knob_problem();
  const Result r = run_parabench({"--problem", "test_knobs", "--eta", "2", "--lambda", "0.01", "--mesh-size",
                                  "0.25", "--smoke", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "mesh_size = 0.25 (given)")) << r.out;
  EXPECT_TRUE(contains(r.out, "smoke = true (given)")) << r.out;
  EXPECT_TRUE(contains(r.out, "eta = 2 (given)")) << r.out;
  EXPECT_TRUE(contains(r.out, "lambda = 0.01 (given)")) << r.out;
}

TEST(CliOptions, ShorthandErrorsNameTheOption) {
  register_knob_problem();
  // A problem without the parameter.
  Result r = run_parabench({"--problem", "catenary", "--mesh-size", "0.1", "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--mesh-size")) << r.err;
  EXPECT_EQ(run_parabench({"--problem", "sdof", "--smoke", "--quiet"}).code, 2);
  // The same parameter twice, a negative value, a value outside the problem's range.
  r = run_parabench({"--problem", "test_knobs", "--eta", "1", "--set", "eta=2", "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "given twice")) << r.err;
  r = run_parabench({"--problem", "test_knobs", "--eta", "-1", "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--eta")) << r.err;
  r = run_parabench({"--problem", "test_knobs", "--mesh-size", "5", "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "mesh_size")) << r.err;
  EXPECT_EQ(run_parabench({"--problem", "test_knobs", "--smoke=yes", "--quiet"}).code, 2);
}

/// The value of a resolved parameter (`run.<name>`) in a run summary.
std::string summary_parameter(const std::filesystem::path& summary, const std::string& key) {
  std::ifstream in(summary);
  std::stringstream text;
  text << in.rdbuf();
  using test_support::at;
  return at(at(json::parse(text.str(), "summary"), "parameters"), key).as_string();
}

/// `key` as the ring-slot smoke run records it, stopped after one step, with `extra` options.
std::string recorded_by_ringslot(const std::filesystem::path& d, const std::string& key,
                                 const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"--problem", "ringslot", "--smoke",   "--max-steps",
                                   "1",         "--quiet",  "--summary", (d / "s.json").string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const Result r = run_parabench(args);
  EXPECT_EQ(r.code, 1) << r.err;  // stopped by --max-steps
  return summary_parameter(d / "s.json", key);
}

/// `key` as a restart records it, of a ring-slot smoke run given `option given` (none if empty).
std::string recorded_after_restart(const std::filesystem::path& d, const std::string& key,
                                   const std::string& option, const std::string& given) {
  const std::string first = (d / ("first" + given + ".h5")).string();
  std::vector<std::string> args = {"--problem", "ringslot", "--smoke", "--max-steps",
                                   "1",         "--quiet",  "--out",   first};
  if (!given.empty()) args.insert(args.end(), {option, given});
  EXPECT_EQ(run_parabench(args).code, 1);
  const std::string second = (d / ("second" + given + ".h5")).string();
  const Result r = run_parabench({"--restart", first, "--max-steps", "2", "--quiet", "--out", second});
  EXPECT_EQ(r.code, 1) << r.err;
  return summary_parameter(d / ("second" + given + ".summary.json"), key);
}

TEST(CliOptions, GrowMaxItersFromTheProblemOrTheCommandLine) {
  // The ring-slot suggests 5 (problems/ringslot.cpp), every other problem 0; --grow-max-iters
  // replaces it; the run header and the summary record the value used.
  const std::filesystem::path d = test_support::fresh_dir("cli-grow-max-iters");
  auto recorded = [&](const std::vector<std::string>& extra) {
    return recorded_by_ringslot(d, "run.grow_max_iters", extra);
  };
  EXPECT_EQ(recorded({}), "5");
  EXPECT_EQ(recorded({"--grow-max-iters", "0"}), "0");
  EXPECT_EQ(recorded({"--grow-max-iters", "12"}), "12");
  // Not for IDA, whose steps are many internal steps each (the problem's suggestion is for the
  // one-step schemes), unless given.
  EXPECT_EQ(recorded({"--integrator", "ida"}), "0");
  EXPECT_EQ(recorded({"--integrator", "ida", "--grow-max-iters", "3"}), "3");
  // A restart continues with the value its run used, given or suggested.
  for (const std::string given : {"", "7"})
    EXPECT_EQ(recorded_after_restart(d, "run.grow_max_iters", "--grow-max-iters", given),
              given.empty() ? "5" : given);
  const Result pendulum = run_parabench({"--problem", "pendulum", "--max-steps", "1", "--quiet"});
  EXPECT_TRUE(contains(pendulum.out, "snapshot_every")) << pendulum.out;
  EXPECT_FALSE(contains(pendulum.out, "grow_max_iters")) << pendulum.out;  // 0: not in the header
  for (const char* bad : {"-1", "2.5", "many"}) {
    const Result r = run_parabench({"--problem", "pendulum", "--grow-max-iters", bad, "--quiet"});
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_TRUE(contains(r.err, "--grow-max-iters")) << r.err;
  }
}

TEST(CliOptions, GrowHoldMaxFromTheProblemOrTheCommandLine) {
  // The ring-slot's default integrator comes with 48 (problems/ringslot.cpp), every other problem's
  // with 0, and a named integrator with 0 (the bound was measured for the default's Newton guess);
  // resolved, recorded and continued on a restart as grow_max_iters is.
  const std::filesystem::path d = test_support::fresh_dir("cli-grow-hold-max");
  auto recorded = [&](const std::vector<std::string>& extra) {
    return recorded_by_ringslot(d, "run.grow_hold_max", extra);
  };
  EXPECT_EQ(recorded({}), "48");
  EXPECT_EQ(recorded({"--grow-hold-max", "0"}), "0");
  EXPECT_EQ(recorded({"--grow-hold-max", "9"}), "9");
  EXPECT_EQ(recorded({"--integrator", "ida"}), "0");
  EXPECT_EQ(recorded({"--integrator", "newmark"}), "0");
  EXPECT_EQ(recorded({"--integrator", "newmark", "--grow-hold-max", "6"}), "6");
  for (const std::string given : {"", "7"})
    EXPECT_EQ(recorded_after_restart(d, "run.grow_hold_max", "--grow-hold-max", given),
              given.empty() ? "48" : given);
  const Result ring = run_parabench({"--problem", "ringslot", "--smoke", "--max-steps", "1", "--quiet"});
  EXPECT_TRUE(contains(ring.out, "grow_hold_max = 48")) << ring.out;
  const Result pendulum = run_parabench({"--problem", "pendulum", "--max-steps", "1", "--quiet"});
  EXPECT_FALSE(contains(pendulum.out, "grow_hold_max")) << pendulum.out;  // 0: not in the header
  // Out of range: negative, not a count, or a bound below grow_after (4), which would double the
  // step sooner than the rule it bounds.
  for (const char* bad : {"-1", "2.5", "many", "3"}) {
    const Result r = run_parabench({"--problem", "pendulum", "--grow-hold-max", bad, "--quiet"});
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_TRUE(contains(r.err, "grow_hold_max") || contains(r.err, "--grow-hold-max"))
        << bad << ": " << r.err;
  }
}

TEST(CliOptions, ProblemDefaultIntegratorAndOverrides) {
  register_knob_problem();
  Result r = run_parabench({"--problem", "test_knobs", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "integrator generalized_alpha: rho_inf = 0.7")) << r.out;
  EXPECT_TRUE(contains(r.out, "default: dissipation for the test")) << r.out;
  // A parameter on the command line overrides the problem's choice of it.
  r = run_parabench({"--problem", "test_knobs", "--rho-inf", "0.5", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "rho_inf = 0.5 (given)")) << r.out;
  // --integrator wins over the problem's default.
  r = run_parabench({"--problem", "test_knobs", "--integrator", "newmark", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "integrator newmark: gamma = 0.5")) << r.out;
  EXPECT_FALSE(contains(r.out, "problem test_knobs's default")) << r.out;
  // The user's alias of a parameter the problem sets replaces it (gamma given as alpha).
  r = run_parabench({"--problem", "test_knobs_newmark", "--alpha", "0.9", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "gamma = 0.9 (given as alpha)")) << r.out;
  r = run_parabench({"--problem", "test_knobs_newmark", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "gamma = 0.6 (given)")) << r.out;
  // A parameter of neither the problem's default nor --integrator's integrator.
  EXPECT_EQ(run_parabench({"--problem", "test_knobs", "--alpha", "0.6", "--quiet"}).code, 2);
}

TEST(CliOptions, IntegratorNameAliases) {
  Result r = run_parabench(
      {"--problem", "sdof", "--integrator", "genalpha", "--rho-inf", "0.9", "--t-end", "0.1", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "integrator generalized_alpha: rho_inf = 0.9")) << r.out;
  r = run_parabench({"--problem", "sdof", "--integrator", "central", "--t-end", "0.1", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "integrator central_difference:")) << r.out;
  EXPECT_TRUE(contains(run_parabench({"--help"}).out, "generalized_alpha (also: genalpha)"));
  EXPECT_EQ(run_parabench({"--problem", "sdof", "--integrator", "genalfa", "--quiet"}).code, 2);
}

TEST(CliOptions, ProblemFileOverridesAndErrors) {
  register_knob_problem();
  const fs::path ok =
      write_file("parabench_problem_file.json",
                 "{\n  \"problem\": \"test_knobs\",\n  \"description\": \"overrides\",\n"
                 "  \"parameters\": {\"eta\": 1.5, \"smoke\": true, \"mesh_size\": 0.2}\n}\n");
  Result r = run_parabench({"--scene", ok.string(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "problem test_knobs (from " + ok.string() + ")")) << r.out;
  EXPECT_TRUE(contains(r.out, "eta = 1.5 (given)")) << r.out;
  EXPECT_TRUE(contains(r.out, "mesh_size = 0.2 (given)")) << r.out;
  // The command line overrides the file.
  r = run_parabench({"--scene", ok.string(), "--set", "eta=3", "--mesh-size", "0.3", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "eta = 3 (given)")) << r.out;
  EXPECT_TRUE(contains(r.out, "mesh_size = 0.3 (given)")) << r.out;

  // An out-of-range value names the file, its line and the key.
  const fs::path bad =
      write_file("parabench_problem_bad.json",
                 "{\n  \"problem\": \"test_knobs\",\n  \"parameters\": {\n    \"eta\": 99\n  }\n}\n");
  r = run_parabench({"--scene", bad.string(), "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, bad.string() + ":4:")) << r.err;
  EXPECT_TRUE(contains(r.err, "parameters.eta")) << r.err;
  // An unknown top-level key, a parameter that is an array, an unknown problem.
  const fs::path extra =
      write_file("parabench_problem_extra.json", "{\"problem\": \"test_knobs\", \"nodes\": []}");
  r = run_parabench({"--scene", extra.string(), "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "nodes")) << r.err;
  const fs::path array = write_file("parabench_problem_array.json",
                                    "{\"problem\": \"test_knobs\", \"parameters\": {\"eta\": [1]}}");
  r = run_parabench({"--scene", array.string(), "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "parameters.eta")) << r.err;
  const fs::path unknown = write_file("parabench_problem_unknown.json", "{\"problem\": \"no_such_problem\"}");
  r = run_parabench({"--scene", unknown.string(), "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "no_such_problem")) << r.err;
  for (const auto& p : {ok, bad, extra, array, unknown}) fs::remove(p);
}

TEST(CliOptions, SceneFileDampingFromTheCommandLine) {
  const fs::path scene = fs::path(__FILE__).parent_path() / "data" / "inline_scene.json";
  Result r = run_parabench({"--scene", scene.string(), "--eta", "0.25", "--lambda", "0.001", "--t-end",
                            "0.01", "--dt", "0.001", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path path =
      fs::temp_directory_path() / ("parabench_scene_eta_" + std::to_string(::getpid()) + ".h5");
  r = run_parabench({"--scene", scene.string(), "--eta", "0.25", "--t-end", "0.01", "--dt", "0.001",
                     "--quiet", "--out", path.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Hdf5Reader(path).attribute("/run", "problem.eta"), "0.25 (--eta)");
  fs::remove(path);
  fs::remove(xdmf_path_for(path));
  EXPECT_EQ(run_parabench({"--scene", scene.string(), "--mesh-size", "0.1", "--quiet"}).code, 2);
  EXPECT_EQ(run_parabench({"--scene", scene.string(), "--smoke", "--quiet"}).code, 2);
}

// A real process, a real signal: parabench is started on a long run, sent SIGINT once it is
// running, and must exit 130 leaving a run file that reads back as interrupted with its outputs.
TEST(CliOptions, SigintLeavesAReadableRunFile) {
  const fs::path path = fs::temp_directory_path() / ("parabench_sigint_" + std::to_string(getpid()) + ".h5");
  const fs::path log = fs::temp_directory_path() / ("parabench_sigint_" + std::to_string(getpid()) + ".log");
  fs::remove(path);
  std::vector<std::string> args = {PARABENCH_EXE, "--problem", "taut_string", "--t-end", "1e6",
                                   "--output-every", "1e-3", "--snapshot-every", "100", "--out",
                                   path.string(),
                                   // the schedule could write 1e7 snapshots: above the default bound
                                   "--max-snapshots", "1000000000"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, PARABENCH_EXE, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  // Whatever fails below, the child does not outlive the test.
  struct Reaper {
    pid_t pid;
    bool reaped = false;
    ~Reaper() {
      if (!reaped) kill(pid, SIGKILL), waitpid(pid, nullptr, 0);
    }
  } reaper{pid};

  // Wait for the run header ("run: ...", printed just before the run loop starts), then a little.
  bool started = false;
  for (int i = 0; i < 600 && !started; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    started = contains(text.str(), "\nrun: ");
  }
  ASSERT_TRUE(started) << "parabench did not start its run";
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  reaper.reaped = true;
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping cleanly";
  EXPECT_EQ(WEXITSTATUS(status), 130);

  const Hdf5Reader file(path);
  EXPECT_EQ(file.attribute("/run", "status"), "interrupted");
  EXPECT_EQ(file.attribute("/run", "reason"), "SIGINT");
  const std::vector<double> t = file.read("/probes/midspan/t");
  ASSERT_GE(t.size(), 2u);
  EXPECT_EQ(file.shape("/probes/midspan/x")[0], t.size());
  EXPECT_DOUBLE_EQ(file.attribute_real("/run", "t_final"), t.back());
  EXPECT_GE(file.attribute_real("/run", "snapshots"), 1);
  fs::remove(path);
  fs::remove(xdmf_path_for(path));
  fs::remove(log);
}

}  // namespace
}  // namespace para
