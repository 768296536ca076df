// Restart from a run file's checkpoint (docs/run-file.md, /checkpoint): a run stopped at T/2 (its
// t_end, or a signal) and continued with `parabench --restart` gives the same probes, energy
// ledger and final state as one run to T: bit for bit for the one-step schemes, within a stated
// tolerance for IDA (which restarts at order 1). Bad restarts exit 2 naming what is wrong.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "background_process.hpp"
#include "para/io/hdf5_reader.hpp"
#include "run_parabench.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;
using test_support::Result;
using test_support::run_parabench;

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("parabench-restart-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(counter++) + "-" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The taut string (117 DOFs) on an output grid of 2^-12 s and, for the implicit schemes, a step of
// 2^-14 s: every output time and every sum of steps is exact in binary, so that a run whose t_end
// is T/2 lands on the same times as one to T.
const std::vector<std::string> kProblem = {"--problem", "taut_string", "--output-every", "0.000244140625",
                                           "--quiet"};
constexpr double kT = 0.01953125, kHalf = 0.009765625;  // 80 and 40 outputs

struct Scheme {
  std::string name;
  std::vector<std::string> options;
};

std::vector<std::string> args_for(const Scheme& s, double t_end, const std::string& out) {
  std::vector<std::string> a = kProblem;
  a.insert(a.end(), {"--integrator", s.name});
  a.insert(a.end(), s.options.begin(), s.options.end());
  std::ostringstream t;
  t.precision(17);
  t << t_end;
  a.insert(a.end(), {"--t-end", t.str(), "--out", out});
  return a;
}

/// Every row of the per-output series a continuation must reproduce.
struct Rows {
  std::vector<double> t;
  std::vector<std::vector<double>> rows;  // per output: probe x and v, energy columns
};

Rows read_rows(const std::string& file, const std::string& p1 = "midspan",
               const std::string& p2 = "quarter") {
  const Hdf5Reader r(file);
  Rows out;
  out.t = r.read("/probes/" + p1 + "/t");
  const std::vector<std::vector<double>> columns = {
      r.read("/probes/" + p1 + "/x"), r.read("/probes/" + p1 + "/v"), r.read("/probes/" + p2 + "/x"),
      r.read("/probes/" + p2 + "/v"), r.read("/energy/KE"),           r.read("/energy/SE"),
      r.read("/energy/W_ext"),        r.read("/energy/W_drag"),       r.read("/energy/W_damp"),
      r.read("/energy/W_act"),        r.read("/energy/balance")};
  for (std::size_t k = 0; k < out.t.size(); ++k) {
    std::vector<double> row;
    for (const auto& c : columns) {
      const std::size_t w = c.size() / out.t.size();
      row.insert(row.end(), c.begin() + static_cast<long>(k * w), c.begin() + static_cast<long>((k + 1) * w));
    }
    out.rows.push_back(row);
  }
  return out;
}

/// The row of `r` at time `t` (exactly), or -1.
long row_at(const Rows& r, double t) {
  for (std::size_t k = 0; k < r.t.size(); ++k)
    if (r.t[k] == t) return static_cast<long>(k);
  return -1;
}

/// `part`'s rows from `first` on are `whole`'s rows at the same times, bit for bit (`whole`
/// has a row at every one of them).
void expect_same_rows(const Rows& whole, const Rows& part, std::size_t first, const std::string& what) {
  ASSERT_LT(first, part.t.size()) << what;
  const long k0 = row_at(whole, part.t[first]);
  ASSERT_GE(k0, 0) << what << ": t = " << part.t[first] << " is not an output of the uninterrupted run";
  ASSERT_LE(part.t.size() - first, whole.t.size() - static_cast<std::size_t>(k0)) << what;
  for (std::size_t k = first; k < part.t.size(); ++k) {
    const std::size_t kw = static_cast<std::size_t>(k0) + (k - first);
    ASSERT_EQ(part.t[k], whole.t[kw]) << what << " row " << k;
    ASSERT_EQ(part.rows[k], whole.rows[kw]) << what << " row " << k << " (t = " << part.t[k] << ")";
  }
}

class OneStep : public testing::TestWithParam<Scheme> {};

TEST_P(OneStep, RunStoppedAtHalfTimeAndRestartedIsBitIdentical) {
  const Scheme& s = GetParam();
  TempDir dir;
  const Result whole = run_parabench(args_for(s, kT, dir / "whole.h5"));
  ASSERT_EQ(whole.code, 0) << whole.err;
  const Result half = run_parabench(args_for(s, kHalf, dir / "half.h5"));
  ASSERT_EQ(half.code, 0) << half.err;
  const Result rest = run_parabench(
      {"--restart", dir / "half.h5", "--t-end", "0.01953125", "--out", dir / "rest.h5", "--quiet"});
  ASSERT_EQ(rest.code, 0) << rest.err;
  EXPECT_TRUE(contains(rest.out, "restart: from")) << rest.out;

  const Rows w = read_rows(dir / "whole.h5"), h = read_rows(dir / "half.h5"), r = read_rows(dir / "rest.h5");
  ASSERT_EQ(w.t.size(), 81u);
  expect_same_rows(w, h, 0, "the first half");
  ASSERT_EQ(r.t.front(), kHalf);
  expect_same_rows(w, r, 0, "the restarted half");
  EXPECT_EQ(r.t.back(), kT);

  // The final state and the run's counters (of the whole run, across the restart).
  const Hdf5Reader rw(dir / "whole.h5"), rr(dir / "rest.h5");
  const std::size_t n_w = rw.shape("/snapshots/u")[0], n_r = rr.shape("/snapshots/u")[0];
  EXPECT_EQ(rw.slice("/snapshots/u", n_w - 1), rr.slice("/snapshots/u", n_r - 1));
  EXPECT_EQ(rw.slice("/snapshots/v", n_w - 1), rr.slice("/snapshots/v", n_r - 1));
  EXPECT_EQ(rw.attribute("/run", "steps"), rr.attribute("/run", "steps"));
  EXPECT_EQ(rw.attribute("/run", "rejected"), rr.attribute("/run", "rejected"));
  EXPECT_EQ(rw.attribute("/run", "total.newton_iters"), rr.attribute("/run", "total.newton_iters"));
  EXPECT_EQ(rw.attribute("/run", "total.factorizations"), rr.attribute("/run", "total.factorizations"));
  EXPECT_EQ(rw.attribute_real("/run", "max_energy_error"), rr.attribute_real("/run", "max_energy_error"));
  EXPECT_EQ(rr.attribute("/run", "restart.t"), "0.009765625");
}

INSTANTIATE_TEST_SUITE_P(
    Restart, OneStep,
    testing::Values(
        Scheme{"newmark", {"--dt", "0.00006103515625"}},
        Scheme{"newmark", {"--dt", "0.00006103515625", "--gamma", "0.6"}},
        // factors kept across steps: the checkpoint carries the factored J
        Scheme{"newmark", {"--dt", "0.00006103515625", "--jacobian_lag", "20"}},
        // the kept factors as GMRES's preconditioner: carried the same way
        Scheme{"newmark", {"--dt", "0.00006103515625", "--jacobian_lag", "20", "--lag_gmres", "true"}},
        // MUMPS (deterministic, as a restart needs) refactoring the carried J
        Scheme{"newmark", {"--dt", "0.00006103515625", "--jacobian_lag", "20", "--linear-solver", "mumps"}},
        Scheme{"generalized_alpha", {"--dt", "0.00006103515625", "--rho-inf", "0.5"}},
        Scheme{"hht", {"--dt", "0.00006103515625", "--rho-inf", "0.8"}},
        Scheme{"central_difference", {"--safety", "0.5"}}),
    [](const testing::TestParamInfo<Scheme>& i) { return i.param.name + std::to_string(i.index); });

TEST(Restart, ARunInTheMiddleOfACutBackContinuesBitForBit) {
  // Newton limited to 2 iterations (with the plain increment test) at one step per output: a
  // quarter of the steps fail and are cut to half. At T/2 the run is on a halved step, so the
  // continuation must take the saved step size and cut-back counters (not the nominal step) to
  // repeat the uninterrupted run.
  const Scheme s{"newmark", {"--dt", "0.000244140625", "--max-iters", "2", "--rate-test", "false"}};
  TempDir dir;
  ASSERT_EQ(run_parabench(args_for(s, kT, dir / "whole.h5")).code, 0);
  ASSERT_EQ(run_parabench(args_for(s, kHalf, dir / "half.h5")).code, 0);
  const Result rest = run_parabench(
      {"--restart", dir / "half.h5", "--t-end", "0.01953125", "--out", dir / "rest.h5", "--quiet"});
  ASSERT_EQ(rest.code, 0) << rest.err;
  const Hdf5Reader half(dir / "half.h5"), whole(dir / "whole.h5"), rr(dir / "rest.h5");
  double h_at_half = 0;
  for (const char* slot : {"/checkpoint/slot0", "/checkpoint/slot1"})
    if (half.attribute_real(slot, "t") == kHalf) h_at_half = half.attribute_real(slot, "h");
  EXPECT_EQ(h_at_half, 0.000244140625 / 2) << "the case must stop on a cut step";
  EXPECT_GT(std::stol(whole.attribute("/run", "rejected")), 10L);
  const Rows w = read_rows(dir / "whole.h5"), r = read_rows(dir / "rest.h5");
  expect_same_rows(w, r, 0, "the restarted half");
  EXPECT_EQ(r.t.back(), kT);
  EXPECT_EQ(whole.attribute("/run", "steps"), rr.attribute("/run", "steps"));
  EXPECT_EQ(whole.attribute("/run", "rejected"), rr.attribute("/run", "rejected"));
}

TEST(Restart, ARunInTheMiddleOfABoundedHoldContinuesBitForBit) {
  // As above, and every step of 2 iterations counts as hard (grow_max_iters 1), so a cut step is
  // held until grow_hold_max = 6 accepted steps at its size double it. At T/2 the run is part-way
  // through such a hold: the continuation must take the saved count (steps_at_h) to double at the
  // same step as the uninterrupted run (one that starts the count at 0 differs from row 6 on).
  const Scheme s{"newmark",
                 {"--dt", "0.000244140625", "--max-iters", "2", "--rate-test", "false", "--grow-max-iters",
                  "1", "--grow-hold-max", "6"}};
  TempDir dir;
  ASSERT_EQ(run_parabench(args_for(s, kT, dir / "whole.h5")).code, 0);
  ASSERT_EQ(run_parabench(args_for(s, kHalf, dir / "half.h5")).code, 0);
  const Result rest = run_parabench(
      {"--restart", dir / "half.h5", "--t-end", "0.01953125", "--out", dir / "rest.h5", "--quiet"});
  ASSERT_EQ(rest.code, 0) << rest.err;
  const Hdf5Reader half(dir / "half.h5"), whole(dir / "whole.h5"), rr(dir / "rest.h5");
  double steps_at_h = 0, h_at_half = 0;
  for (const char* slot : {"/checkpoint/slot0", "/checkpoint/slot1"})
    if (half.attribute_real(slot, "t") == kHalf) {
      steps_at_h = half.attribute_real(slot, "steps_at_h");
      h_at_half = half.attribute_real(slot, "h");
    }
  EXPECT_LT(h_at_half, 0.000244140625) << "the case must stop on a cut step";
  EXPECT_GT(steps_at_h, 0) << "the case must stop part-way through a hold";
  EXPECT_EQ(rr.attribute("/run", "run.grow_hold_max"), "6");
  const Rows w = read_rows(dir / "whole.h5"), r = read_rows(dir / "rest.h5");
  expect_same_rows(w, r, 0, "the restarted half");
  EXPECT_EQ(whole.attribute("/run", "steps"), rr.attribute("/run", "steps"));
  EXPECT_EQ(whole.attribute("/run", "rejected"), rr.attribute("/run", "rejected"));
}

TEST(Restart, ARestartedRunCanItselfBeRestarted) {
  // T/4 → T/2 → T in two restarts: the same rows as one run to T (the counters carry over twice).
  const Scheme s{"newmark", {"--dt", "0.00006103515625", "--gamma", "0.6"}};
  TempDir dir;
  ASSERT_EQ(run_parabench(args_for(s, kT, dir / "whole.h5")).code, 0);
  ASSERT_EQ(run_parabench(args_for(s, kHalf / 2, dir / "quarter.h5")).code, 0);
  Result r = run_parabench(
      {"--restart", dir / "quarter.h5", "--t-end", "0.009765625", "--out", dir / "half.h5", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_parabench(
      {"--restart", dir / "half.h5", "--t-end", "0.01953125", "--out", dir / "rest.h5", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const Rows w = read_rows(dir / "whole.h5");
  expect_same_rows(w, read_rows(dir / "half.h5"), 0, "the second quarter");
  expect_same_rows(w, read_rows(dir / "rest.h5"), 0, "the second half");
  const Hdf5Reader rw(dir / "whole.h5"), rr(dir / "rest.h5");
  EXPECT_EQ(rw.attribute("/run", "steps"), rr.attribute("/run", "steps"));
  EXPECT_EQ(rr.attribute("/run", "restart.t"), "0.009765625");
  const std::size_t n_w = rw.shape("/snapshots/u")[0], n_r = rr.shape("/snapshots/u")[0];
  EXPECT_EQ(rw.slice("/snapshots/u", n_w - 1), rr.slice("/snapshots/u", n_r - 1));
}

TEST(Restart, SceneWithEveryLoadContinuesBitForBit) {
  // tests/data/square_scene.json (Gmsh mesh, follower pressure and a nodal load on schedules,
  // a cut-length schedule, drag with wind, a damping ramp). (Its Newton force scale f_ref is the
  // payload's weight at t0 and at the checkpoint alike, so this scene does not exercise the
  // restore of f_ref.)
  TempDir dir;
  const fs::path data = fs::path(__FILE__).parent_path() / "data";
  fs::copy_file(data / "square_scene.json", dir / "scene.json");
  fs::copy_file(data / "square.msh", dir / "square.msh");
  for (const std::string scheme : {"newmark", "hht"}) {
    SCOPED_TRACE(scheme);
    auto args = [&](const std::string& t_end, const std::string& out) {
      return std::vector<std::string>{"--scene", dir / "scene.json", "--integrator", scheme, "--t-end", t_end,
                                      "--out",   dir / out,          "--quiet"};
    };
    ASSERT_EQ(run_parabench(args("1", scheme + "_whole.h5")).code, 0);
    const Result half = run_parabench(args("0.5", scheme + "_half.h5"));
    ASSERT_EQ(half.code, 0) << half.err;
    const Result rest = run_parabench(
        {"--restart", dir / (scheme + "_half.h5"), "--t-end", "1", "--out", dir / (scheme + "_rest.h5")});
    ASSERT_EQ(rest.code, 0) << rest.err;
    const Rows w = read_rows(dir / (scheme + "_whole.h5"), "apex", "payload");
    const Rows r = read_rows(dir / (scheme + "_rest.h5"), "apex", "payload");
    ASSERT_EQ(r.t.front(), 0.5);
    ASSERT_EQ(r.t.back(), 1.0);
    expect_same_rows(w, r, 0, scheme + ": the restarted half");
  }
}

TEST(Restart, IdaRestartsAtOrderOneWithinItsTolerance) {
  // IDA's multistep history is not saved: a restart starts it afresh at order 1 from the
  // checkpoint's (u, v). The continuation then differs from the uninterrupted run by about the
  // integration error: with rtol = 1e-8 the probe positions agree to 1e-7 m (1e-4 of the
  // amplitude, 1e-3 m) and the velocities to 1e-4 m/s (3e-4 of the transverse velocity amplitude
  // 2 pi f A = 0.31 m/s; the largest difference is in the stiff axial components).
  TempDir dir;
  const Scheme ida{"ida", {"--rtol", "1e-8", "--dt", "0.00006103515625"}};
  ASSERT_EQ(run_parabench(args_for(ida, kT, dir / "whole.h5")).code, 0);
  ASSERT_EQ(run_parabench(args_for(ida, kHalf, dir / "half.h5")).code, 0);
  const Result rest =
      run_parabench({"--restart", dir / "half.h5", "--t-end", "0.01953125", "--out", dir / "rest.h5"});
  ASSERT_EQ(rest.code, 0) << rest.err;
  const Rows w = read_rows(dir / "whole.h5"), r = read_rows(dir / "rest.h5");
  ASSERT_EQ(r.t.back(), kT);
  ASSERT_EQ(w.t.back(), kT);
  const std::vector<double>&a = w.rows.back(), &b = r.rows.back();
  for (std::size_t i = 0; i < 12; ++i) {
    const bool velocity = (i / 3) % 2 == 1;  // x, v of midspan, then of quarter
    EXPECT_NEAR(a[i], b[i], velocity ? 1e-4 : 1e-7) << "probe column " << i;
  }
  // Not a copy of the uninterrupted run: the order-1 restart leaves a trace.
  EXPECT_NE(a, b);
}

using test_support::Background;

TEST(Restart, RunInterruptedBySigtermContinuesBitForBit) {
  // A long run stopped by SIGTERM between outputs: its checkpoint is the last accepted state,
  // wherever the signal fell. Restarted up to an output time T2 after it, the outputs from the
  // first scheduled one on are those of an uninterrupted run to T2.
  TempDir dir;
  const Scheme nm{"newmark", {"--dt", "0.00006103515625", "--snapshot-every", "0"}};
  Background p(args_for(nm, 1e3, dir / "sig.h5"), dir / "log");
  ASSERT_GT(p.pid(), 0);
  ASSERT_TRUE(p.started());
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  ASSERT_EQ(kill(p.pid(), SIGTERM), 0);
  ASSERT_EQ(p.wait(std::chrono::seconds(20)), 143);
  const Hdf5Reader sig(dir / "sig.h5");
  ASSERT_EQ(sig.attribute("/run", "status"), "interrupted");
  const double t_sig = sig.attribute_real("/checkpoint", "t");
  ASSERT_GT(t_sig, 0.0);
  ASSERT_EQ(t_sig, sig.attribute_real("/run", "t_final"));
  // T2: 20 output intervals after the signal, on the grid.
  const double grid = 0.000244140625;
  const double t2 = (std::floor(t_sig / grid) + 20) * grid;
  std::ostringstream t2s;
  t2s.precision(17);
  t2s << t2;
  const Result rest =
      run_parabench({"--restart", dir / "sig.h5", "--t-end", t2s.str(), "--out", dir / "rest.h5", "--quiet"});
  ASSERT_EQ(rest.code, 0) << rest.err;
  ASSERT_EQ(run_parabench(args_for(nm, t2, dir / "whole.h5")).code, 0);
  const Rows w = read_rows(dir / "whole.h5"), r = read_rows(dir / "rest.h5");
  ASSERT_EQ(r.t.front(), t_sig);
  ASSERT_GE(r.t.size(), 21u);
  // The first row is the interrupted state itself (not on the grid unless the signal fell there).
  expect_same_rows(w, r, row_at(w, r.t[0]) >= 0 ? 0 : 1, "after the signal");
}

TEST(Restart, AnIncompleteLatestCheckpointFallsBackToThePreviousOne) {
  // A kill while a checkpoint slot is being rewritten leaves it marked incomplete (sequence -1):
  // the restart uses the other slot, an output earlier, and still continues bit for bit.
  TempDir dir;
  const Scheme nm{"newmark", {"--dt", "0.00006103515625"}};
  ASSERT_EQ(run_parabench(args_for(nm, kT, dir / "whole.h5")).code, 0);
  ASSERT_EQ(run_parabench(args_for(nm, kHalf, dir / "half.h5")).code, 0);
  double t_latest = 0;
  {
    const Hdf5Reader h(dir / "half.h5");
    const double count = h.attribute_real("/checkpoint", "count");
    ASSERT_GE(count, 2);
    t_latest = h.attribute_real("/checkpoint", "t");
    EXPECT_EQ(t_latest, kHalf);
  }
  {
    const std::string file = dir / "half.h5";
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    // The slot holding the latest sequence: mark it as being written.
    for (const char* slot : {"/checkpoint/slot0", "/checkpoint/slot1"}) {
      const hid_t g = H5Gopen2(f, slot, H5P_DEFAULT);
      ASSERT_GE(g, 0);
      const hid_t a = H5Aopen(g, "sequence", H5P_DEFAULT);
      long long seq = 0;
      H5Aread(a, H5T_NATIVE_LLONG, &seq);
      double t = 0;
      const hid_t at = H5Aopen(g, "t", H5P_DEFAULT);
      H5Aread(at, H5T_NATIVE_DOUBLE, &t);
      H5Aclose(at);
      if (t == t_latest) {
        const long long incomplete = -1;
        H5Awrite(a, H5T_NATIVE_LLONG, &incomplete);
      }
      H5Aclose(a);
      H5Gclose(g);
    }
    H5Fclose(f);
  }
  const Result rest =
      run_parabench({"--restart", dir / "half.h5", "--t-end", "0.01953125", "--out", dir / "rest.h5"});
  ASSERT_EQ(rest.code, 0) << rest.err;
  const Rows w = read_rows(dir / "whole.h5"), r = read_rows(dir / "rest.h5");
  ASSERT_LT(r.t.front(), kHalf);  // the previous checkpoint: one output earlier
  expect_same_rows(w, r, 0, "from the previous checkpoint");
}

TEST(Restart, CheckpointEveryThinsTheCheckpoints) {
  TempDir dir;
  std::vector<std::string> a = args_for({"newmark", {"--dt", "0.00006103515625"}}, kT, dir / "c.h5");
  a.insert(a.end(), {"--checkpoint-every", "0.005"});
  ASSERT_EQ(run_parabench(a).code, 0);
  const Hdf5Reader h(dir / "c.h5");
  // t0, the first outputs at or after 0.005, 0.01, 0.015 (from the previous checkpoint), and t_end.
  EXPECT_EQ(h.attribute_real("/checkpoint", "count"), 5);
  EXPECT_EQ(h.attribute_real("/checkpoint", "t"), kT);
}

TEST(Restart, BadRestartsExitTwoNamingWhat) {
  TempDir dir;
  const Scheme nm{"newmark", {"--dt", "0.00006103515625"}};
  ASSERT_EQ(run_parabench(args_for(nm, kHalf, dir / "half.h5")).code, 0);
  auto expect_refused = [](const std::vector<std::string>& args, const std::string& part) {
    const Result r = run_parabench(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, part)) << r.err;
  };
  // Options that would change the configuration.
  expect_refused({"--restart", dir / "half.h5", "--dt", "1e-5"},
                 "--dt would change the recorded configuration");
  expect_refused({"--restart", dir / "half.h5", "--gamma", "0.6"}, "--gamma would change");
  expect_refused({"--restart", dir / "half.h5", "--set", "segments=10"}, "--set would change");
  expect_refused({"--restart", dir / "half.h5", "--integrator", "hht"}, "--integrator would change");
  expect_refused({"--restart", dir / "half.h5", "--output-every", "0.001"}, "--output-every would change");
  // Nothing left to run, and the file itself as --out.
  expect_refused({"--restart", dir / "half.h5"}, "give a later --t-end");
  expect_refused({"--restart", dir / "half.h5", "--t-end", "0.02", "--out", dir / "half.h5", "--force"},
                 "the run file restarted from");
  // Not a run file, no file, no checkpoint.
  { std::ofstream(dir / "text.h5") << "not HDF5\n"; }
  expect_refused({"--restart", dir / "text.h5"}, "--restart " + dir / "text.h5");
  expect_refused({"--restart", dir / "missing.h5"}, "no such file");
  {
    const std::string file = dir / "plain.h5";
    const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5Fclose(f);
  }
  expect_refused({"--restart", dir / "plain.h5"}, "not a parabench run file");
  {
    // A run file whose checkpoint group is gone (as in a run file of a run killed before its first
    // output, or written without checkpoints).
    fs::copy_file(dir / "half.h5", dir / "nockpt.h5");
    const std::string file = dir / "nockpt.h5";
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, "/checkpoint", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  expect_refused({"--restart", dir / "nockpt.h5", "--t-end", "0.02"}, "has no checkpoint");
}

TEST(Restart, AChangedSceneFileIsRefused) {
  TempDir dir;
  const std::string scene = dir / "scene.json";
  {
    std::ifstream in(fs::path(__FILE__).parent_path() / "data" / "inline_scene.json");
    std::stringstream text;
    text << in.rdbuf();
    std::string t = text.str();
    const auto at = t.find("\"time\"");
    t.replace(at, t.find('}', at) + 1 - at,
              R"("time": {"t_end": 0.01, "dt": 0.0025, "output_every": 0.005})");
    std::ofstream(scene) << t;
  }
  const Result first = run_parabench({"--scene", scene, "--out", dir / "a.h5", "--quiet"});
  ASSERT_EQ(first.code, 0) << first.err;
  // Unchanged: the restart runs on.
  const Result again = run_parabench({"--restart", dir / "a.h5", "--t-end", "0.02", "--out", dir / "b.h5"});
  EXPECT_EQ(again.code, 0) << again.err;
  { std::ofstream(scene, std::ios::app) << "\n"; }
  const Result changed = run_parabench({"--restart", dir / "a.h5", "--t-end", "0.02", "--out", dir / "c.h5"});
  EXPECT_EQ(changed.code, 2);
  EXPECT_TRUE(contains(changed.err, "has changed since the run")) << changed.err;
  EXPECT_TRUE(contains(changed.err, "scene.json")) << changed.err;
}

}  // namespace
}  // namespace para
