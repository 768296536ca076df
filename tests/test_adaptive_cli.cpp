// Adaptive steps through the command line (docs/adaptive-steps.md): `--adaptive --rtol --atol
// --error-per`, what the run file and the summary record (the step history /steps, the
// rejections, the resolved control), the configuration round trip, a restart that takes the same
// steps, and the errors for what cannot work.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// The pendulum (EA = 1e6 N) on a binary output grid, so that a half-length run ends on an output
// of the whole one.
std::vector<std::string> pendulum(const std::string& t_end, const fs::path& out) {
  return {
      "--problem", "pendulum",       "--integrator", "generalized_alpha", "--rho-inf", "0.5",        "--dt",
      "0.0078125", "--output-every", "0.015625",     "--t-end",           t_end,       "--adaptive", "--rtol",
      "1e-4",      "--atol",         "1e-4",         "--quiet",           "--out",     out.string()};
}

TEST(AdaptiveCli, RunFileRecordsTheStepHistoryTheRejectionsAndTheControl) {
  const fs::path d = fresh_dir("adaptive-cli-record");
  const Result r = run_parabench(pendulum("0.5", d / "a.h5"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "adaptive steps:")) << r.out;

  const Hdf5Reader f(d / "a.h5");
  const std::vector<double> t = f.read("/steps/t"), dt = f.read("/steps/dt"), e = f.read("/steps/error"),
                            outcome = f.read("/steps/outcome");
  ASSERT_EQ(dt.size(), t.size());
  ASSERT_EQ(outcome.size(), t.size());
  long accepted = 0, rejected = 0;
  double t_next = 0, h_max = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_LE(dt[i], 0.0078125 * (1 + 1e-12)) << "attempt " << i << ": above --dt";
    if (outcome[i] == 1) {
      ++accepted;
      EXPECT_LE(e[i], 1.0) << "attempt " << i;
      EXPECT_NEAR(t[i], t_next, 1e-12) << "accepted steps join up (attempt " << i << ")";
      t_next = t[i] + dt[i];
      h_max = std::max(h_max, dt[i]);
    } else {
      EXPECT_EQ(outcome[i], 0) << "attempt " << i << ": no Newton failure expected";
      EXPECT_GT(e[i], 1.0) << "attempt " << i;
      ++rejected;
    }
  }
  EXPECT_NEAR(t_next, 0.5, 1e-12);
  EXPECT_EQ(std::to_string(accepted), f.attribute("/run", "steps"));
  EXPECT_EQ(std::to_string(rejected), f.attribute("/run", "total.error_test_fails"));
  EXPECT_GT(rejected, 0);
  EXPECT_GT(h_max, 2 * f.attribute_real("/run", "min_dt"));  // the step varies
  // The resolved control.
  EXPECT_EQ(f.attribute("/run", "run.adaptive"), "true");
  EXPECT_EQ(f.attribute("/run", "run.adaptive.rtol"), "0.0001");
  EXPECT_EQ(f.attribute("/run", "run.adaptive.atol"), "0.0001");
  EXPECT_EQ(f.attribute("/run", "run.adaptive.error_per"), "unit_step");
  // The summary has the same counts.
  const json::Value s = json::parse_file((d / "a.summary.json").string());
  EXPECT_EQ(at(at(s, "counters"), "error_test_fails").as_number(), static_cast<double>(rejected));
  EXPECT_EQ(at(at(s, "counters"), "steps").as_number(), static_cast<double>(accepted));
  EXPECT_EQ(at(at(s, "parameters"), "run.adaptive").as_string(), "true");

  // A fixed-step run has no step history.
  const Result fixed =
      run_parabench({"--problem", "pendulum", "--t-end", "0.1", "--quiet", "--out", (d / "f.h5").string()});
  ASSERT_EQ(fixed.code, 0) << fixed.err;
  EXPECT_FALSE(Hdf5Reader(d / "f.h5").exists("/steps"));
  EXPECT_EQ(Hdf5Reader(d / "f.h5").attribute("/run", "run.adaptive"), "false");
}

TEST(AdaptiveCli, ConfigurationRoundTripRepeatsTheRun) {
  const fs::path d = fresh_dir("adaptive-cli-config");
  std::vector<std::string> args = pendulum("0.25", d / "a.h5");
  args.insert(args.end(), {"--error-per", "step"});
  const Result first = run_parabench(args);
  ASSERT_EQ(first.code, 0) << first.err;
  const Result written = run_parabench({"--write-config", (d / "a.h5").string()});
  ASSERT_EQ(written.code, 0) << written.err;
  const json::Value cfg = json::parse(written.out, "written configuration");
  const json::Value& run = at(cfg, "run");
  EXPECT_TRUE(at(run, "adaptive").as_bool());
  EXPECT_EQ(at(run, "rtol").as_number(), 1e-4);
  EXPECT_EQ(at(run, "atol").as_number(), 1e-4);
  EXPECT_EQ(at(run, "error_per").as_string(), "step");
  std::ofstream(d / "run.json") << written.out;
  const Result again =
      run_parabench({"--config", (d / "run.json").string(), "--quiet", "--out", (d / "b.h5").string()});
  ASSERT_EQ(again.code, 0) << again.err;
  const Hdf5Reader a(d / "a.h5"), b(d / "b.h5");
  EXPECT_EQ(a.read("/steps/dt"), b.read("/steps/dt"));
  EXPECT_EQ(a.read("/steps/error"), b.read("/steps/error"));
  EXPECT_EQ(a.attribute("/run", "run.adaptive.error_per"), "step");
  EXPECT_EQ(b.attribute("/run", "run.adaptive.error_per"), "step");
}

TEST(AdaptiveCli, RestartTakesTheSameSteps) {
  const fs::path d = fresh_dir("adaptive-cli-restart");
  const Result whole = run_parabench(pendulum("0.5", d / "whole.h5"));
  ASSERT_EQ(whole.code, 0) << whole.err;
  const Result half = run_parabench(pendulum("0.25", d / "half.h5"));
  ASSERT_EQ(half.code, 0) << half.err;
  const Result rest = run_parabench({"--restart", (d / "half.h5").string(), "--t-end", "0.5", "--out",
                                     (d / "rest.h5").string(), "--quiet"});
  ASSERT_EQ(rest.code, 0) << rest.err;
  const Hdf5Reader w(d / "whole.h5"), h(d / "half.h5"), r(d / "rest.h5");
  // The step history of the two halves is the whole run's, attempt for attempt.
  std::vector<double> joined = h.read("/steps/dt");
  const std::vector<double> second = r.read("/steps/dt");
  joined.insert(joined.end(), second.begin(), second.end());
  EXPECT_EQ(joined, w.read("/steps/dt"));
  const std::size_t nw = w.shape("/snapshots/u")[0], nr = r.shape("/snapshots/u")[0];
  EXPECT_EQ(w.slice("/snapshots/u", nw - 1), r.slice("/snapshots/u", nr - 1));
  EXPECT_EQ(w.attribute("/run", "steps"), r.attribute("/run", "steps"));
  EXPECT_EQ(w.attribute("/run", "total.error_test_fails"), r.attribute("/run", "total.error_test_fails"));
}

TEST(AdaptiveCli, WhatCannotWorkIsRefusedNamingIt) {
  const fs::path d = fresh_dir("adaptive-cli-bad");
  auto refused = [](std::vector<std::string> args, const std::string& part) {
    const Result r = run_parabench(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, part)) << r.err;
  };
  refused({"--problem", "pendulum", "--error-per", "step"}, "--error-per: only with --adaptive");
  refused({"--problem", "pendulum", "--adaptive", "--error-per", "both"},
          "'both' is not one of step, unit_step");
  refused({"--problem", "pendulum", "--adaptive", "--rtol", "2"}, "--rtol: 2 is out of range");
  refused({"--problem", "pendulum", "--adaptive", "--atol", "-1"}, "--atol");
  refused({"--problem", "pendulum", "--integrator", "ida", "--adaptive"},
          "integrator 'ida' has no local error estimate");
  refused({"--problem", "pendulum", "--integrator", "central_difference", "--adaptive"},
          "integrator 'central_difference' has no local error estimate");
  // In a configuration, the run's rtol belongs to the adaptive steps.
  std::ofstream(d / "run.json") << R"({"problem": "pendulum", "run": {"t_end": 0.1, "rtol": 1e-5}})";
  refused({"--config", (d / "run.json").string()}, "run.json:1:55: run.rtol: only with run.adaptive = true");
  // Without --adaptive, --rtol on the command line is IDA's own (an integrator parameter).
  const Result ida = run_parabench({"--problem", "pendulum", "--integrator", "ida", "--rtol", "1e-5",
                                    "--t-end", "0.05", "--quiet", "--summary", (d / "ida.json").string()});
  ASSERT_EQ(ida.code, 0) << ida.err;
  const json::Value s = json::parse_file((d / "ida.json").string());
  EXPECT_EQ(at(at(s, "parameters"), "integrator.rtol").as_string(), "1e-05");
  EXPECT_EQ(at(at(s, "parameters"), "run.adaptive").as_string(), "false");
}

}  // namespace
}  // namespace para
