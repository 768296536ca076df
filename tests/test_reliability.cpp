// What a run file promises (docs/reliability.md), tried with real processes where it matters:
// a second run on the same --out cannot harm a running one; --out never replaces the scene, the
// mesh, a non-run file or (without --force) anything at all, nor makes the sidecar the run file;
// a full disk ends with a clear error, exit 1, no crash at exit and the outputs before it readable.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "delegating_model.hpp"
#include "demo_scene.hpp"
#include "driver.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/hdf5_writer.hpp"
#include "para/run.hpp"
#include "para/structural_model.hpp"
#include "problem_registry.hpp"
#include "register.hpp"

extern char** environ;

namespace para {
namespace {

namespace fs = std::filesystem;

/// A fresh directory under the system temporary directory, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("parabench-rel-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(counter++) + "-" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

struct Result {
  int code;
  std::string out, err;
};

Result run_parabench(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = app::run_command(args, app::Io{out, err, false});
  return {code, out.str(), err.str()};
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// How a child process ended.
struct Exit {
  bool exited = false;  ///< normally (else killed by `signal`)
  int code = -1, signal = 0;
  std::string err;  ///< its standard error
};

/// Runs the parabench executable with `args` to its end (killed after `timeout`).
Exit spawn_parabench(const std::vector<std::string>& args, const fs::path& err_file,
                     std::chrono::seconds timeout = std::chrono::seconds(120)) {
  std::vector<std::string> all = {PARABENCH_EXE};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  pid_t pid = 0;
  Exit e;
  const int rc = posix_spawn(&pid, PARABENCH_EXE, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return e;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  e.exited = WIFEXITED(status);
  e.code = e.exited ? WEXITSTATUS(status) : -1;
  e.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  e.err = read_text(err_file);
  return e;
}

Scene small_scene() {
  return demo_scene({.cells = 2});
}

State at_rest(const Model& m) {
  const int n = m.n_dofs();
  return {0.0, Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
}

/// Writes `n` outputs of a resting state at t = 0, 0.1, ... through `w`.
void write_outputs(Hdf5Writer& w, const Model& m, int n, double t0 = 0) {
  State s = at_rest(m);
  EnergyLedger ledger;
  for (int i = 0; i < n; ++i) {
    s.t = t0 + 0.1 * i;
    w.output(s, StepResult{}, StepStats{}, ledger);
  }
}

/// A falling point mass whose model misbehaves on request: `fail_init` makes the residual at
/// t0 non-finite (Recoverable), so that an integrator's init() fails.
class HostileModel final : public test::DelegatingModel {
 public:
  HostileModel(std::unique_ptr<StructuralModel> inner, bool fail_init)
      : DelegatingModel(*inner), owned_(std::move(inner)), fail_init_(fail_init) {}
  Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const override {
    const Status st = inner_.residual(t, u, v, a, r);
    if (fail_init_ && t == 0) {
      r.setConstant(std::numeric_limits<double>::quiet_NaN());
      return Status::Recoverable;
    }
    return st;
  }

 private:
  std::unique_ptr<StructuralModel> owned_;
  bool fail_init_;
};

class HostileProblem final : public Problem {
 public:
  explicit HostileProblem(const ResolvedParams& p)
      : params_(p.as_param_set()), fail_init_(p.boolean("fail_init")) {}
  std::string_view name() const override { return "test_hostile"; }
  std::unique_ptr<Model> make_model() const override {
    Scene s;
    s.nodes = {Vec3::Zero()};
    s.point_masses = {{0, 1.0, 0.1}};
    s.gravity = Vec3(0, 0, -9.81);
    return std::make_unique<HostileModel>(std::make_unique<StructuralModel>(std::move(s)), fail_init_);
  }
  State initial_state(const Model& m) const override {
    State s;
    s.u = s.v = Vec::Zero(m.n_dofs());
    return s;
  }
  TimeSpan time_span() const override { return {0.0, 0.1, 0.01, 0.05, {}}; }
  ParamSet describe() const override { return params_; }

 private:
  ParamSet params_;
  bool fail_init_;
};

void register_hostile_problem() {
  static const bool done = [] {
    problems().add(
        "test_hostile", {ParamSpec::boolean("fail_init", false, "non-finite residual at t0")},
        [](const ResolvedParams& p) { return std::make_unique<HostileProblem>(p); }, "test problem");
    return true;
  }();
  (void)done;
}

// --- 8. a failed init says why ----------------------------------------------------------------

TEST(Reliability, FailedInitGivesTheIntegratorsReason) {
  register_hostile_problem();
  for (const char* integrator : {"newmark", "generalized_alpha", "central_difference", "ida", "gsl"}) {
    const Result r = run_parabench(
        {"--problem", "test_hostile", "--set", "fail_init=true", "--integrator", integrator, "--quiet"});
    EXPECT_EQ(r.code, 1) << integrator << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "init failed")) << r.err;
    EXPECT_TRUE(contains(r.err, "t0")) << integrator << ": " << r.err;  // the reason names the start
    EXPECT_FALSE(contains(r.err, "no reason given")) << r.err;
  }
  EXPECT_EQ(run_parabench({"--problem", "test_hostile", "--quiet"}).code, 0);
}

// --- 1. a second run on the same --out ----------------------------------------------------

TEST(Reliability, SecondRunOnTheSameOutCannotHarmARunningOne) {
  // The first run (this process) holds its run file open; a second parabench process aimed at
  // the same file (with --force, so that only the lock can stop it) must be refused without
  // touching it, and the first run then finishes a complete file.
  TempDir dir;
  const fs::path path = dir / "run.h5";
  const StructuralModel model(small_scene());
  RunControl c;
  c.t_end = 1, c.dt = 0.1, c.output_every = 0.1;
  auto integ = integrators().make("newmark", {});
  {
    Hdf5Writer first(path, make_run_info("demo", {}, *integ, c), model, {{"payload", 9}});
    write_outputs(first, model, 3);
    const Exit second = spawn_parabench(
        {"--problem", "taut_string", "--t-end", "0.01", "--quiet", "--out", path.string(), "--force"},
        dir / "second.err");
    ASSERT_TRUE(second.exited) << "signal " << second.signal;
    EXPECT_EQ(second.code, 2) << second.err;
    EXPECT_TRUE(contains(second.err, "being written by another run")) << second.err;
    write_outputs(first, model, 2, 0.3);
    RunSummary sum;
    sum.steps = 5;
    sum.t_final = 0.4;
    first.end(at_rest(model), sum, EnergyLedger{});
  }
  const Hdf5Reader r(path);
  EXPECT_EQ(r.attribute("/run", "status"), "ok");
  EXPECT_EQ(r.attribute("/run", "problem"), "demo");
  EXPECT_EQ(r.read("/probes/payload/t").size(), 5u);
  EXPECT_EQ(r.shape("/snapshots/x")[0], 5u);
}

// --- 2. the sidecar may not be the run file, the scene or the mesh --------------------------

TEST(Reliability, OutWhoseSidecarIsTheRunFileIsRejected) {
  TempDir dir;
  const fs::path out = dir / "run.xdmf";
  const Result r =
      run_parabench({"--problem", "taut_string", "--t-end", "0.01", "--quiet", "--out", out.string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "sidecar")) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Reliability, OutNeverReplacesTheSceneOrTheMesh) {
  TempDir dir;
  const fs::path data = fs::path(__FILE__).parent_path() / "data";
  fs::copy_file(data / "square_scene.json", dir / "square_scene.json");
  fs::copy_file(data / "square.msh", dir / "square.msh");
  const std::string scene_text = read_text(dir / "square_scene.json");
  const std::string mesh_text = read_text(dir / "square.msh");
  const std::string scene = (dir / "square_scene.json").string();
  for (const fs::path& out : {dir / "square_scene.json", dir / "square.msh", dir / "square_scene.xdmf",
                              dir / "sub" / ".." / "square.msh"}) {
    for (const bool force : {false, true}) {
      std::vector<std::string> args = {"--scene", scene, "--t-end", "0.01", "--quiet", "--out", out.string()};
      if (force) args.push_back("--force");
      const Result r = run_parabench(args);
      EXPECT_EQ(r.code, 2) << out << ": " << r.err;
      EXPECT_TRUE(contains(r.err, "--out")) << r.err;
      EXPECT_TRUE(read_text(dir / "square_scene.json") == scene_text) << out << ": the scene was changed";
      EXPECT_TRUE(read_text(dir / "square.msh") == mesh_text) << out << ": the mesh was changed";
    }
  }
  // The sidecar of square_scene.h5 is square_scene.xdmf: fine, no input there.
  EXPECT_EQ(run_parabench(
                {"--scene", scene, "--t-end", "0.01", "--quiet", "--out", (dir / "square_scene.h5").string()})
                .code,
            0);
  EXPECT_TRUE(read_text(dir / "square_scene.json") == scene_text);
}

// --- 3. an existing file is replaced only with --force, and only if it is a run file --------

TEST(Reliability, ExistingFilesAreReplacedOnlyWithForceAndOnlyIfRunFiles) {
  TempDir dir;
  const fs::path out = dir / "run.h5";
  const std::vector<std::string> base = {"--problem", "taut_string", "--t-end",   "0.002",
                                         "--quiet",   "--out",       out.string()};
  ASSERT_EQ(run_parabench(base).code, 0);
  const std::string created = Hdf5Reader(out).attribute("/run", "created");
  const auto size = fs::file_size(out);

  Result r = run_parabench(base);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "already exists")) << r.err;
  EXPECT_TRUE(contains(r.err, "--force")) << r.err;
  EXPECT_EQ(fs::file_size(out), size);
  EXPECT_EQ(Hdf5Reader(out).attribute("/run", "status"), "ok");

  std::vector<std::string> forced = base;
  forced.push_back("--force");
  r = run_parabench(forced);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Hdf5Reader(out).attribute("/run", "status"), "ok");

  // Not a run file: never replaced, even with --force.
  const fs::path text = dir / "notes.h5";
  std::ofstream(text) << "my notes\n";
  std::vector<std::string> on_text = {"--problem", "taut_string", "--t-end",     "0.002",
                                      "--quiet",   "--out",       text.string(), "--force"};
  r = run_parabench(on_text);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "not a parabench run file")) << r.err;
  EXPECT_EQ(read_text(text), "my notes\n");
  EXPECT_FALSE(fs::exists(dir / "notes.xdmf"));

  // A file that starts like HDF5 but is no run file: the same.
  const fs::path foreign = dir / "foreign.h5";
  {
    std::ofstream f(foreign, std::ios::binary);
    f << "\x89HDF\r\n\x1a\n" << std::string(100, '\0');
  }
  const std::string foreign_bytes = read_text(foreign);
  on_text[6] = foreign.string();
  r = run_parabench(on_text);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(read_text(foreign) == foreign_bytes) << "the file was changed";

  // A sidecar place holding something else: never replaced.
  const fs::path out2 = dir / "second.h5";
  std::ofstream(dir / "second.xdmf") << "not xdmf\n";
  std::vector<std::string> second = {"--problem", "taut_string", "--t-end",    "0.002",
                                     "--quiet",   "--out",       out2.string()};
  r = run_parabench(second);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "second.xdmf")) << r.err;
  second.push_back("--force");
  r = run_parabench(second);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(read_text(dir / "second.xdmf"), "not xdmf\n");
  EXPECT_FALSE(fs::exists(out2));

  // --force alone means nothing.
  EXPECT_EQ(run_parabench({"--problem", "taut_string", "--force"}).code, 2);
}

// --- 4. a full disk --------------------------------------------------------------------------

/// A tmpfs of `bytes` mounted on a fresh folder for the test's lifetime (needs CAP_SYS_ADMIN).
class SmallDisk {
 public:
  explicit SmallDisk(long bytes) {
    const std::string opts = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", dir_.path().c_str(), "tmpfs", 0, opts.c_str()) == 0)
      mounted_ = true;
    else
      why_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.path().c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& why() const { return why_; }
  fs::path operator/(const std::string& name) const { return dir_ / name; }

 private:
  TempDir dir_;
  bool mounted_ = false;
  std::string why_;
};

TEST(Reliability, FullDiskStopsWithAClearErrorAndAReadableFile) {
  SmallDisk disk(2 * 1024 * 1024);
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a small tmpfs here: " << disk.why();
  TempDir logs;
  const fs::path out = disk / "run.h5";
  const Exit e = spawn_parabench({"--problem", "taut_string", "--t-end", "100", "--output-every", "1e-3",
                                  "--snapshot-every", "1", "--quiet", "--out", out.string()},
                                 logs / "err");
  ASSERT_TRUE(e.exited) << "killed by signal " << e.signal << ": " << e.err;
  EXPECT_EQ(e.code, 1) << e.err;
  EXPECT_TRUE(contains(e.err, "free space")) << e.err;
  const Hdf5Reader r(out);
  EXPECT_EQ(r.attribute("/run", "status"), "interrupted");
  EXPECT_TRUE(contains(r.attribute("/run", "reason"), "free space")) << r.attribute("/run", "reason");
  const std::vector<double> t = r.read("/probes/midspan/t");
  ASSERT_GE(t.size(), 10u);
  EXPECT_EQ(r.shape("/stats/t")[0], t.size());
  EXPECT_DOUBLE_EQ(r.attribute_real("/run", "t_final"), t.back());
  const auto snaps = r.shape("/snapshots/x")[0];
  ASSERT_GE(snaps, 1u);
  EXPECT_EQ(r.read("/snapshots/t").size(), snaps);
  EXPECT_EQ(r.slice("/snapshots/x", 0), r.matrix("/mesh/x0") + r.slice("/snapshots/u", 0));
  EXPECT_FALSE(fs::exists(disk / "run.xdmf.tmp"));
}

TEST(Reliability, WriteFailureOnAFullDiskLeavesTheFlushedOutputsAndNoCrashAtExit) {
  // Without the free-space check the disk fills under HDF5 itself (ENOSPC in a write or a
  // flush). A child process writes until output() throws, then exits normally (running the
  // exit handlers, where HDF5's shutdown used to crash): it must exit 0, not by a signal, and
  // the file must read back with every output that completed.
  SmallDisk disk(1024 * 1024);
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a small tmpfs here: " << disk.why();
  const fs::path out = disk / "run.h5";
  TempDir logs;
  const fs::path count_file = logs / "count";  // written by the child: outputs completed
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    long done = 0;
    bool threw = false;
    try {
      const StructuralModel model(demo_scene({.cells = 6}));
      RunFileOptions o;
      o.check_free_space = false;
      SnapshotOptions snap;
      snap.every = 1;
      Hdf5Writer w(out, RunInfo{}, model, {{"payload", 49}}, snap, o);
      State s = at_rest(model);
      EnergyLedger ledger;
      for (long i = 0; i < 100000; ++i) {
        s.t = 0.01 * static_cast<double>(i);
        w.output(s, StepResult{}, StepStats{}, ledger);
        done = i + 1;
      }
    } catch (const std::exception&) {
      threw = true;
    }
    { std::ofstream(count_file, std::ios::trunc) << done; }
    std::exit(threw ? 0 : 3);  // exit(), not _exit(): the exit handlers run
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  ASSERT_EQ(WEXITSTATUS(status), 0) << "the writes never failed";
  long done = 0;
  std::ifstream(count_file) >> done;
  ASSERT_GE(done, 1);
  const Hdf5Reader r(out);
  EXPECT_EQ(r.attribute("/run", "status"), "running");
  const std::vector<double> t = r.read("/probes/payload/t");
  // Every output that completed (its flush returned) is there; the failed one may be too.
  EXPECT_GE(static_cast<long>(t.size()), done);
  EXPECT_LE(static_cast<long>(t.size()), done + 1);
  EXPECT_DOUBLE_EQ(t[0], 0.0);
  EXPECT_EQ(r.slice("/snapshots/x", 0), r.matrix("/mesh/x0"));
}

}  // namespace
}  // namespace para
