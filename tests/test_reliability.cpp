// What a run file promises (docs/reliability.md), tried with real processes where it matters:
// a second run on the same --out cannot harm a running one; --out never replaces the scene, the
// mesh, a non-run file or (without --force) anything at all, nor makes the sidecar the run file;
// a full disk ends with a clear error, exit 1, no crash at exit and the outputs before it readable.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "background_process.hpp"
#include "delegating_model.hpp"
#include "demo_scene.hpp"
#include "driver.hpp"
#include "para/cli/command_line.hpp"
#include "para/fe/structural_model.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/hdf5_writer.hpp"
#include "para/io/json.hpp"
#include "para/params.hpp"
#include "para/run.hpp"
#include "problem_registry.hpp"
#include "register.hpp"
#include "run_parabench.hpp"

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

using test_support::Result;
using test_support::run_parabench;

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
  // Other names of the inputs: a symbolic link to the scene, a hard link to the mesh, and a run
  // file whose sidecar (alias.xdmf) is a link to the mesh.
  fs::create_symlink(dir / "square_scene.json", dir / "scene_link.h5");
  fs::create_hard_link(dir / "square.msh", dir / "mesh_hard.h5");
  fs::create_symlink(dir / "square.msh", dir / "alias.xdmf");
  for (const fs::path& out :
       {dir / "square_scene.json", dir / "square.msh", dir / "square_scene.xdmf",
        dir / "sub" / ".." / "square.msh", dir / "scene_link.h5", dir / "mesh_hard.h5", dir / "alias.h5"}) {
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

/// What a run file stopped by a full disk must still hold: at least ten probe rows, as many
/// stats rows, t_final at the last probe row, the snapshot times, and the first (or the last)
/// snapshot's positions equal to x0 + u.
void expect_outputs_read_back(const Hdf5Reader& r, bool last_snapshot) {
  const std::vector<double> t = r.read("/probes/midspan/t");
  ASSERT_GE(t.size(), 10u);
  EXPECT_EQ(r.shape("/stats/t")[0], t.size());
  EXPECT_DOUBLE_EQ(r.attribute_real("/run", "t_final"), t.back());
  const auto snaps = r.shape("/snapshots/x")[0];
  ASSERT_GE(snaps, 1u);
  EXPECT_EQ(r.read("/snapshots/t").size(), snaps);
  const std::size_t k = last_snapshot ? snaps - 1 : 0;
  EXPECT_EQ(r.slice("/snapshots/x", k), r.matrix("/mesh/x0") + r.slice("/snapshots/u", k));
}

TEST(Reliability, FullDiskStopsWithAClearErrorAndAReadableFile) {
  SmallDisk disk(2 * 1024 * 1024);
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a small tmpfs here: " << disk.why();
  TempDir logs;
  const fs::path out = disk / "run.h5";
  const Exit e = spawn_parabench(
      {"--problem", "taut_string", "--t-end", "100", "--output-every", "1e-3", "--snapshot-every", "1",
       "--max-snapshots", "1000000", "--quiet", "--out", out.string()},
      logs / "err");
  ASSERT_TRUE(e.exited) << "killed by signal " << e.signal << ": " << e.err;
  EXPECT_EQ(e.code, 1) << e.err;
  EXPECT_TRUE(contains(e.err, "free space")) << e.err;
  const Hdf5Reader r(out);
  EXPECT_EQ(r.attribute("/run", "status"), "interrupted");
  EXPECT_TRUE(contains(r.attribute("/run", "reason"), "free space")) << r.attribute("/run", "reason");
  expect_outputs_read_back(r, /*last_snapshot=*/false);
  EXPECT_FALSE(fs::exists(disk / "run.xdmf.tmp"));
}

/// While alive: a soft limit on the size of any file this process and its children write
/// (RLIMIT_FSIZE), with SIGXFSZ ignored, so that a write beyond it fails with EFBIG as a write to
/// a full disk fails with ENOSPC — what a full disk does to HDF5, without a mount or privileges.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &old_limit_);
    old_handler_ = ::signal(SIGXFSZ, SIG_IGN);
    rlimit r = old_limit_;
    r.rlim_cur = bytes;
    ok_ = ::setrlimit(RLIMIT_FSIZE, &r) == 0;
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_limit_);
    ::signal(SIGXFSZ, old_handler_);
  }
  bool ok() const { return ok_; }

 private:
  rlimit old_limit_{};
  sighandler_t old_handler_ = SIG_DFL;
  bool ok_ = false;
};

TEST(Reliability, AWriteThatFailsMidRunEndsWithAClearErrorAndTheFlushedOutputs) {
  // Runs everywhere (the tmpfs tests above need a mount): parabench's writes fail once its run
  // file reaches 2 MB, under HDF5 and past the free-space check. The run must end with exit 1,
  // a message of a few lines naming the file and the system error (not HDF5's whole stack),
  // and the file must read back with every output before the failed one.
  TempDir dir;
  const fs::path out = dir / "run.h5";
  Exit e;
  {
    FileSizeLimit limit(2 * 1024 * 1024);
    ASSERT_TRUE(limit.ok());
    e = spawn_parabench(
        {"--problem", "taut_string", "--t-end", "100", "--output-every", "1e-3", "--snapshot-every", "1",
         "--max-snapshots", "1000000", "--quiet", "--out", out.string()},
        dir / "err");
  }
  ASSERT_TRUE(e.exited) << "killed by signal " << e.signal << ": " << e.err;
  EXPECT_EQ(e.code, 1) << e.err;
  EXPECT_TRUE(contains(e.err, "run file '" + out.string() + "'")) << e.err;
  EXPECT_TRUE(contains(e.err, "File too large")) << e.err;
  EXPECT_LT(e.err.size(), 1000u) << e.err;
  const Hdf5Reader r(out);
  EXPECT_EQ(r.attribute("/run", "status"), "running");  // what a failed write leaves (docs/run-file.md)
  expect_outputs_read_back(r, /*last_snapshot=*/true);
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

namespace para {
namespace {

// --- 6. limits: min_dt, the cut-back budget over a window, max_wall ------------------------

/// A fake integrator on a zero-DOF model: a step of size h succeeds iff h ≤ h_ok(t), and then
/// only advances the time.
class ThresholdIntegrator final : public Integrator {
 public:
  explicit ThresholdIntegrator(std::function<double(double)> h_ok) : h_ok_(std::move(h_ok)) {}
  std::string_view name() const override { return "threshold"; }
  Status init(const Model&, State&) override { return Status::Ok; }
  StepResult step(State& s, double h) override {
    StepResult r;
    ++attempts;
    if (h > h_ok_(s.t) * (1 + 1e-12)) {
      r.status = Status::Recoverable;
      r.note = "too large";
      return r;
    }
    s.t += h;
    r.dt_taken = h;
    return r;
  }
  ParamSet describe() const override { return {}; }
  long attempts = 0;

 private:
  std::function<double(double)> h_ok_;
};

class EmptyModel final : public Model {
 public:
  EmptyModel() : pattern_(SparsityPattern::from_elements(0, {})) {}
  int n_dofs() const override { return 0; }
  const SparsityPattern& pattern() const override { return pattern_; }
  void mass(PatternMatrix&) const override {}
  void lumped_mass(Vec& m) const override { m.resize(0); }
  Status residual(double, const Vec&, const Vec&, const Vec&, Vec& r) const override {
    r.resize(0);
    return Status::Ok;
  }
  Status jacobian(double, const Vec&, const Vec&, const Vec&, JacobianCoeffs, PatternMatrix&) const override {
    return Status::Ok;
  }
  void energy_parts(double, const Vec&, const Vec&, EnergyParts&) const override {}

 private:
  SparsityPattern pattern_;
};

State empty_state() {
  return {0.0, Vec(), Vec(), Vec()};
}

TEST(Reliability, AStepThatKeepsShrinkingStopsAtMinDt) {
  // The acceptable step halves every unit of time, h_ok(t) = 2^-t: each cut sequence is short
  // (never max_cuts in a row), so before min_dt the run crept on to ever smaller steps. With the
  // default min_dt = dt·2⁻¹⁰ it stops when a cut would go below it: where h_ok < 2⁻¹⁰, t > 10.
  const EmptyModel model;
  ThresholdIntegrator integ([](double t) { return std::exp2(-t); });
  State s = empty_state();
  RunControl c;
  c.t_end = 20, c.dt = 1, c.energy = false;
  const RunSummary sum = run(model, integ, s, c);
  EXPECT_EQ(sum.status, Status::Recoverable);
  EXPECT_NE(sum.reason.find("min_dt = 0.0009765625"), std::string::npos) << sum.reason;
  EXPECT_GT(sum.t_final, 9.0);
  EXPECT_LT(sum.t_final, 11.0);
  EXPECT_GE(sum.min_dt, std::exp2(-10));
  // A given min_dt: the same stop where h_ok < 1/8, 3 < t < 4.
  s = empty_state();
  c.min_dt = 0.125;
  const RunSummary sum8 = run(model, integ, s, c);
  EXPECT_NE(sum8.reason.find("min_dt = 0.125"), std::string::npos) << sum8.reason;
  EXPECT_GT(sum8.t_final, 2.0);
  EXPECT_LT(sum8.t_final, 4.0);
}

TEST(Reliability, CutsCountOverAWindowNotOnlyInARow) {
  // A step of dt fails, dt/2 succeeds, grows back to dt (grow_after 1) and fails again: one cut
  // in a row at most, but half of all attempts rejected. More than 4 of the last 10 stops it.
  const EmptyModel model;
  ThresholdIntegrator integ([](double) { return 0.5; });
  State s = empty_state();
  RunControl c;
  c.t_end = 100, c.dt = 1, c.energy = false, c.grow_after = 1;
  c.cut_window = 10, c.max_cuts_in_window = 4;
  const RunSummary sum = run(model, integ, s, c);
  EXPECT_EQ(sum.status, Status::Recoverable);
  EXPECT_NE(sum.reason.find("5 of the last 9 attempts rejected"), std::string::npos) << sum.reason;
  EXPECT_EQ(sum.rejected, 5);
  EXPECT_EQ(sum.steps, 4);  // r a r a r a r a r: the 5th rejection stops
  EXPECT_DOUBLE_EQ(sum.t_final, 2.0);
  // No window budget: it runs to the end.
  s = empty_state();
  c.max_cuts_in_window = 0;
  EXPECT_EQ(run(model, integ, s, c).status, Status::Ok);
}

TEST(Reliability, WallTimeAndStepLimitsStopTheRunAndAreRecorded) {
  TempDir dir;
  const fs::path out = dir / "run.h5";
  // 1e6 s of simulated time, about 1e8 steps: only the limit can end it (no wall-clock bound on
  // the test itself; the status, the reason and the steps taken say the limit ended it).
  Result r = run_parabench({"--problem", "taut_string", "--t-end", "1e6", "--output-every", "1",
                            "--snapshot-every", "0", "--max-wall", "0.5", "--quiet", "--out", out.string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "wall-time limit 0.5 s")) << r.err;
  Hdf5Reader h5(out);
  EXPECT_GT(std::stol(h5.attribute("/run", "steps")), 0L);
  EXPECT_DOUBLE_EQ(h5.read("/probes/midspan/t").back(), h5.attribute_real("/run", "t_final"));
  EXPECT_EQ(h5.attribute("/run", "status"), "fatal");
  EXPECT_TRUE(contains(h5.attribute("/run", "reason"), "wall-time limit")) << h5.attribute("/run", "reason");
  EXPECT_EQ(h5.attribute("/run", "run.max_wall"), "0.5");
  const double dt = h5.attribute_real("/run", "run.dt");
  EXPECT_DOUBLE_EQ(h5.attribute_real("/run", "run.min_dt"), std::ldexp(dt, -10));  // the default
  EXPECT_EQ(h5.attribute("/run", "run.cut_window"), "200");

  r = run_parabench({"--problem", "taut_string", "--max-steps", "7", "--min-dt", "1e-6", "--quiet", "--out",
                     (dir / "steps.h5").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "step limit 7")) << r.err;
  const Hdf5Reader h5s(dir / "steps.h5");
  EXPECT_EQ(h5s.attribute("/run", "steps"), "7");
  // The state reached is the file's last output (7 steps of 1e-4 s, between the 2e-4 s outputs).
  EXPECT_DOUBLE_EQ(h5s.read("/probes/midspan/t").back(), h5s.attribute_real("/run", "t_final"));
  EXPECT_NEAR(h5s.attribute_real("/run", "t_final"), 7e-4, 1e-12);
  EXPECT_EQ(h5s.attribute("/run", "run.min_dt"), "1e-06");
  EXPECT_EQ(h5s.attribute("/run", "run.max_steps"), "7");
  // A Newton-iteration limit: the same bound on any machine.
  r = run_parabench(
      {"--problem", "taut_string", "--max-newton", "50", "--quiet", "--out", (dir / "newton.h5").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "Newton-iteration limit 50")) << r.err;
  const Hdf5Reader h5n(dir / "newton.h5");
  EXPECT_EQ(h5n.attribute("/run", "run.max_newton"), "50");
  const json::Value sn = json::parse_file((dir / "newton.summary.json").string());
  const double newton = sn.find("counters")->find("newton_iters")->as_number();
  EXPECT_GE(newton, 50);
  EXPECT_LT(newton, 50 + 25);  // at most one step (max_iters 25) beyond the limit
  EXPECT_DOUBLE_EQ(h5n.read("/probes/midspan/t").back(), h5n.attribute_real("/run", "t_final"));
  EXPECT_EQ(run_parabench({"--problem", "taut_string", "--max-newton", "0", "--quiet"}).code, 2);
  EXPECT_EQ(run_parabench({"--problem", "taut_string", "--min-dt", "1", "--quiet"}).code, 2);  // > dt
  EXPECT_EQ(run_parabench({"--problem", "taut_string", "--max-wall", "-1", "--quiet"}).code, 2);
  EXPECT_EQ(run_parabench({"--problem", "taut_string", "--max-steps", "0", "--quiet"}).code, 2);
}

// --- 5. SIGINT/SIGTERM inside the step loop and inside Newton ------------------------------

using test_support::Background;

TEST(Reliability, SignalBetweenOutputsWritesTheLastAcceptedState) {
  // Outputs only at t0 (the next is 1e5 s away): SIGINT must still stop the run promptly, and
  // the state reached, not the one at t0, must be in the file as its last output and snapshot.
  TempDir dir;
  const fs::path out = dir / "run.h5";
  Background p({"--problem", "taut_string", "--t-end", "1e6", "--output-every", "1e5", "--out", out.string()},
               dir / "log");
  ASSERT_GT(p.pid(), 0);
  ASSERT_TRUE(p.started());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(kill(p.pid(), SIGTERM), 0);
  ASSERT_EQ(p.wait(std::chrono::seconds(10)), 143) << p.err();
  EXPECT_TRUE(contains(p.err(), "interrupted by SIGTERM")) << p.err();
  const Hdf5Reader h5(out);
  EXPECT_EQ(h5.attribute("/run", "status"), "interrupted");
  EXPECT_EQ(h5.attribute("/run", "reason"), "SIGTERM");
  const std::vector<double> t = h5.read("/probes/midspan/t");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_GT(t[1], 0.0);
  EXPECT_DOUBLE_EQ(h5.attribute_real("/run", "t_final"), t[1]);
  EXPECT_GT(h5.attribute_real("/run", "steps"), 0);
  const std::vector<double> snap_t = h5.read("/snapshots/t");
  ASSERT_FALSE(snap_t.empty());
  EXPECT_DOUBLE_EQ(snap_t.back(), t[1]);
}

/// An inline scene: an n × n grid of triangles (1 m square), corners fixed, under gravity.
std::string grid_scene(int n) {
  std::ostringstream o;
  o.precision(17);
  o << "{\"nodes\": [";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      o << (i || j ? ", " : "") << "[" << static_cast<double>(i) / n << ", " << static_cast<double>(j) / n
        << ", 0]";
  o << "],\n \"materials\": {\"nylon\": {\"E\": 0.207e9, \"nu\": 0.3, \"density\": 309.3}},\n"
    << " \"membrane_properties\": {\"fabric\": {\"material\": \"nylon\", \"thickness\": 3.048e-5}},\n"
    << " \"membranes\": [";
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  bool first = true;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      for (const auto& tri : {std::array<int, 3>{id(i, j), id(i + 1, j), id(i + 1, j + 1)},
                              std::array<int, 3>{id(i, j), id(i + 1, j + 1), id(i, j + 1)}}) {
        o << (first ? "" : ", ") << "{\"nodes\": [" << tri[0] << ", " << tri[1] << ", " << tri[2]
          << "], \"property\": \"fabric\"}";
        first = false;
      }
    }
  o << "],\n \"fixed\": [{\"node\": " << id(0, 0) << "}, {\"node\": " << id(n, 0)
    << "}, {\"node\": " << id(0, n) << "}, {\"node\": " << id(n, n) << "}],\n"
    << " \"gravity\": [0, 0, -9.81],\n"
    << " \"time\": {\"t_end\": 1, \"dt\": 0.01, \"output_every\": 0.1}}\n";
  return o.str();
}

TEST(Reliability, SignalInsideANewtonSolveThatNeverConvergesStopsPromptly) {
  // Tolerances no iteration can meet and 1000 iterations allowed: the first Newton solve (the
  // consistent start a0, in the integrator's init) takes far longer than the bound below, as the
  // control run shows, so the run stops promptly only if Newton asks between iterations.
  constexpr long kSolveOutlasts = 4000;  // ms the control run must run without finishing
  TempDir dir;
  std::ofstream(dir / "grid.json") << grid_scene(40);
  auto args = [&](const std::string& out) {
    return std::vector<std::string>{"--scene",         (dir / "grid.json").string(),
                                    "--residual-tol",  "1e-300",
                                    "--increment-tol", "1e-300",
                                    "--max-iters",     "1000",
                                    "--out",           out};
  };
  {
    Background control(args((dir / "control.h5").string()), dir / "control.log");
    ASSERT_TRUE(control.started()) << control.err();
    ASSERT_EQ(control.wait(std::chrono::milliseconds(kSolveOutlasts)), -1)
        << "the solve ended within " << kSolveOutlasts << " ms: no test";
  }  // killed
  // The same run, signalled 0.5 s after its start, must end before the uninterrupted solve could
  // have (a comparison with the control run above, not a speed limit).
  const fs::path out = dir / "run.h5";
  const auto start = std::chrono::steady_clock::now();
  Background p(args(out.string()), dir / "log");
  ASSERT_TRUE(p.started()) << p.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(kill(p.pid(), SIGINT), 0);
  const int code = p.wait(std::chrono::seconds(30));
  const auto lasted =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start);
  ASSERT_EQ(code, 130) << p.err();
  EXPECT_LT(lasted.count(), kSolveOutlasts) << "the Newton solve was not interrupted";
  EXPECT_TRUE(contains(p.err(), "interrupted by SIGINT")) << p.err();
  const Hdf5Reader h5(out);
  EXPECT_EQ(h5.attribute("/run", "status"), "interrupted");
  EXPECT_EQ(h5.attribute("/run", "reason"), "SIGINT");
}

}  // namespace
}  // namespace para

namespace para {
namespace {

// --- 9. snapshot times generated lazily, and bounded ---------------------------------------

/// tests/data/inline_scene.json with its "time" entry replaced.
fs::path scene_with_time(const TempDir& dir, const std::string& time) {
  std::string text = read_text(fs::path(__FILE__).parent_path() / "data" / "inline_scene.json");
  const auto at = text.find("\"time\"");
  const auto end = text.find('}', at);
  text.replace(at, end + 1 - at, "\"time\": " + time);
  const fs::path p = dir / "scene.json";
  std::ofstream(p) << text;
  return p;
}

TEST(Reliability, SnapshotPeriodIsGeneratedAsTheRunGoes) {
  TempDir dir;
  const fs::path scene =
      scene_with_time(dir, R"({"t_end": 0.35, "dt": 0.01, "output_every": 0.01, "snapshot_interval": 0.1})");
  const fs::path out = dir / "run.h5";
  const Result r = run_parabench({"--scene", scene.string(), "--quiet", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<double> t = Hdf5Reader(out).read("/snapshots/t");
  const std::vector<double> expected = {0, 0.1, 0.2, 0.3, 0.35};  // k·0.1 and the last output
  ASSERT_EQ(t.size(), expected.size());
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], expected[i], 1e-12) << i;
}

TEST(Reliability, OutputsAfterEveryStepBoundTheSnapshotsByTheStep) {
  // No output_every (an output after every step) and a snapshot at every output: about
  // t_end / dt snapshots. Before, the count was taken as unbounded and every such run with --out
  // was refused ("up to 1e+300 snapshots").
  TempDir dir;
  const fs::path scene = scene_with_time(dir, R"({"t_end": 0.01, "dt": 0.001})");
  const fs::path out = dir / "run.h5";
  Result r = run_parabench({"--scene", scene.string(), "--quiet", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Hdf5Reader(out).read("/snapshots/t").size(), 11u);  // t0 and ten steps
  r = run_parabench(
      {"--scene", scene.string(), "--quiet", "--max-snapshots", "5", "--out", (dir / "b.h5").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "up to 12 snapshots")) << r.err;  // 11 outputs and the last one
}

TEST(Reliability, TooManySnapshotsIsAnErrorWithTheCountAndTheSize) {
  // A tiny snapshot interval over a long run: before, the whole list of times was built up front
  // (5e9 entries: std::bad_alloc); now it is refused with the count and the size.
  TempDir dir;
  const fs::path scene =
      scene_with_time(dir, R"({"t_end": 5, "dt": 0.001, "output_every": 0.01, "snapshot_interval": 1e-9})");
  Result r = run_parabench({"--scene", scene.string(), "--quiet", "--out", (dir / "run.h5").string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "up to 5e+09 snapshots")) << r.err;
  EXPECT_TRUE(contains(r.err, "GB")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "run.h5"));
  // By count: 1001 outputs, every one a snapshot, against a limit of 100.
  r = run_parabench({"--problem", "taut_string", "--t-end", "1", "--output-every", "0.001",
                     "--snapshot-every", "1", "--max-snapshots", "100", "--quiet", "--out",
                     (dir / "b.h5").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "more than the limit 100")) << r.err;
}

// --- 10. input that used to be accepted silently (or blocked, or echoed megabytes) -------------

/// The InputError message of parse_command_line(args), or "" if it accepts them.
std::string command_line_error(const std::vector<std::string>& args) {
  try {
    parse_command_line(args);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Reliability, AProblemParameterSpelledTwoWaysIsGivenTwice) {
  // Before, both were kept and the one that won depended on the spelling, not the order.
  const std::string e =
      command_line_error({"--problem", "cross", "--set", "mesh-size=0.2", "--set", "mesh_size=0.3"});
  EXPECT_TRUE(contains(e, "--set")) << e;
  EXPECT_TRUE(contains(e, "'mesh_size'")) << e;
  EXPECT_TRUE(contains(e, "given twice")) << e;
  EXPECT_EQ(command_line_error({"--problem", "cross", "--set", "mesh-size=0.2", "--set", "smoke=1"}), "");
}

TEST(Reliability, OptionNumbersAreDecimalWithoutSpaces) {
  for (const char* opt : {"--dt", "--t-end", "--output-every", "--min-dt", "--max-wall", "--eta"})
    for (const char* text : {"0x10", "0x1p-3", " 0.5", "\t0.5", "0.5 ", "+-0.5", "infinity", "nan", ""}) {
      const std::string e = command_line_error({opt, text});
      EXPECT_TRUE(contains(e, std::string(opt) + ": ") && contains(e, "not a finite number"))
          << opt << " '" << text << "': " << e;
    }
  for (const char* opt : {"--max-steps", "--snapshot-every", "--max-snapshots"})
    for (const char* text : {" 5", "5 ", "0x5", "+-5", "5.0"}) {
      const std::string e = command_line_error({opt, text});
      EXPECT_TRUE(contains(e, std::string(opt) + ": ") && contains(e, "not an integer"))
          << opt << " '" << text << "': " << e;
    }
  // The plain forms stay accepted.
  const CommandLine c = parse_command_line({"--dt", "1e-3", "--t-end", "+2", "--output-every", ".5",
                                            "--max-steps", "+7", "--snapshot-every", "3"});
  EXPECT_EQ(*c.dt, 1e-3);
  EXPECT_EQ(*c.t_end, 2.0);
  EXPECT_EQ(*c.output_every, 0.5);
  EXPECT_EQ(*c.max_steps, 7);
  EXPECT_EQ(*c.snapshot_every, 3);
}

TEST(Reliability, ParameterValuesAreTakenAsTyped) {
  const std::vector<ParamSpec> specs = {
      ParamSpec::real("x", 1, 0, 10, "a real"), ParamSpec::integer("n", 1, 0, 10, "an integer"),
      ParamSpec::boolean("b", false, "a flag"), ParamSpec::choice("c", {"klu", "cg"}, "klu", "a choice")};
  for (const auto& [key, text] : std::vector<std::pair<std::string, std::string>>{{"x", " 2"},
                                                                                  {"x", "2 "},
                                                                                  {"x", "+-2"},
                                                                                  {"x", "0x2"},
                                                                                  {"n", " 3"},
                                                                                  {"n", "+-3"},
                                                                                  {"b", " true"},
                                                                                  {"c", "cg "}}) {
    try {
      resolve_params("component 't'", specs, {{key, text}});
      ADD_FAILURE() << key << " = '" << text << "' accepted";
    } catch (const InputError& e) {
      EXPECT_TRUE(contains(e.what(), "parameter '" + key + "'")) << e.what();
    }
  }
  const ResolvedParams r = resolve_params("component 't'", specs, {{"x", "+2.5"}, {"n", "+3"}, {"b", "yes"}});
  EXPECT_EQ(r.real("x"), 2.5);
  EXPECT_EQ(r.integer("n"), 3);
  EXPECT_TRUE(r.boolean("b"));
}

TEST(Reliability, SteadyTolerancesOnlyWithSteady) {
  for (const char* opt : {"--steady-ke-tol", "--steady-residual-tol"}) {
    const std::string e = command_line_error({"--problem", "taut_string", opt, "1e-8"});
    EXPECT_TRUE(contains(e, std::string(opt) + ": only with --steady")) << e;
    EXPECT_EQ(command_line_error({"--problem", "taut_string", "--steady", opt, "1e-8"}), "");
  }
}

TEST(Reliability, MessagesCutLongArguments) {
  // A 10 MB argument is named by its option and cut, not echoed.
  const std::string big(10'000'000, '7'), word(10'000'000, 'w');
  auto check = [](const std::string& e, const std::string& start, const std::string& part,
                  std::size_t bound = 600) {
    EXPECT_LT(e.size(), bound) << e.substr(0, 600);
    EXPECT_EQ(e.rfind(start, 0), 0u) << e.substr(0, 600);
    EXPECT_TRUE(contains(e, part)) << e.substr(0, 600);
    EXPECT_TRUE(contains(e, "10000000 bytes")) << e.substr(0, 600);
  };
  check(command_line_error({word}), "unexpected argument", "try --help");
  check(command_line_error({"--dt", big}), "--dt: ", "not a finite number");
  check(command_line_error({"--max-steps", big}), "--max-steps: ", "not an integer");
  check(command_line_error({"--set", word}), "--set: ", "NAME=VALUE");
  auto driver_error = [](const std::vector<std::string>& args) {
    const Result r = run_parabench(args);
    EXPECT_EQ(r.code, 2);
    return r.err;
  };
  check(driver_error({"--problem", "taut_string", "--" + word, "1"}), "parabench: unknown option", "--www");
  check(driver_error({"--problem", word}), "parabench: --problem www", "unknown problem");
  check(driver_error({"--problem", "cross", "--set", "mesh_size=" + big}),
        "parabench: --problem cross: ", "parameter 'mesh_size'");
  check(driver_error({"--scene", "/" + word.substr(1)}), "parabench: --scene: /www", "cannot open",
        1200);  // a path is kept to 1 KiB
}

TEST(Reliability, SceneAndMeshMustBeRegularFiles) {
  // A FIFO blocked the reader until a writer came; /dev/zero never ends.
  TempDir dir;
  const fs::path fifo = dir / "scene.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto quick = std::chrono::seconds(20);
  for (const fs::path& p : {fifo, fs::path("/dev/zero"), dir.path()}) {
    const Exit e = spawn_parabench({"--scene", p.string(), "--quiet"}, dir / "err.txt", quick);
    EXPECT_TRUE(e.exited) << p << " blocked the reader";
    EXPECT_EQ(e.code, 2) << e.err;
    EXPECT_TRUE(contains(e.err, "--scene: " + p.string() + ": expected a regular file")) << e.err;
  }
  // The mesh named by a scene.
  const fs::path scene = dir / "mesh_fifo.json";
  std::ofstream(scene) << R"({"mesh": {"file": "scene.fifo", "membranes": {"canopy": "fabric"}},
  "membrane_properties": {"fabric": {"E": 2e8, "nu": 0.3, "thickness": 3e-5, "density": 300}},
  "time": {"t_end": 1, "dt": 0.1}})";
  const Exit m = spawn_parabench({"--scene", scene.string(), "--quiet"}, dir / "err.txt", quick);
  EXPECT_TRUE(m.exited) << "a FIFO mesh blocked the reader";
  EXPECT_EQ(m.code, 2) << m.err;
  EXPECT_TRUE(contains(m.err, "mesh.file: " + fifo.string() + ": expected a regular file")) << m.err;
  // An existing --summary is read (to see whether it is a summary): a FIFO there is refused too.
  const Exit s = spawn_parabench({"--problem", "taut_string", "--summary", fifo.string(), "--quiet"},
                                 dir / "err.txt", quick);
  EXPECT_TRUE(s.exited) << "a FIFO --summary blocked the driver";
  EXPECT_EQ(s.code, 2) << s.err;
  EXPECT_TRUE(contains(s.err, "--summary " + fifo.string())) << s.err;
}

}  // namespace
}  // namespace para
