// The parabench driver (src/app/driver.hpp) called in-process: help, parameter echo, the exit
// codes of bad input, a run file written and read back, and a scene file run.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "driver.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/hdf5_writer.hpp"
#include "para/version.hpp"
#include "problem_registry.hpp"
#include "register.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out, err;
};

Result run_parabench(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = para::app::run_command(args, para::app::Io{out, err, false});
  return {code, out.str(), err.str()};
}

std::string data_path(const std::string& name) {
  return (fs::path(__FILE__).parent_path() / "data" / name).string();
}

}  // namespace

TEST(Parabench, HelpListsEveryProblemAndIntegrator) {
  const Result r = run_parabench({"--help"});
  EXPECT_EQ(r.code, 0) << r.err;
  for (const std::string& n : para::problems().names()) EXPECT_NE(r.out.find(n), std::string::npos) << n;
  for (const std::string& n : para::integrators().names()) EXPECT_NE(r.out.find(n), std::string::npos) << n;
  EXPECT_NE(r.out.find("rho_inf"), std::string::npos);
}

TEST(Parabench, HelpIntegrator) {
  const Result r = run_parabench({"--help-integrator", "hht"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("rho_inf"), std::string::npos);
  EXPECT_EQ(run_parabench({"--help-integrator", "nope"}).code, 2);
}

TEST(Parabench, HelpProblemListsItsParametersAndANearMissIsSuggested) {
  const Result r = run_parabench({"--help-problem", "cross"});
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* p : {"mesh_size", "membrane_law", "control_start", "eta_ramp"})
    EXPECT_NE(r.out.find(p), std::string::npos) << p << "\n" << r.out;
  // Written as they are given (--set NAME=VALUE), and given so they work.
  EXPECT_NE(r.out.find("--set eta_ramp=VALUE"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("  --eta_ramp "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--mesh-size"), std::string::npos) << "the shorthands are named\n" << r.out;
  EXPECT_EQ(r.out.find("parafoil"), std::string::npos) << "one problem only";
  const Result bad = run_parabench({"--help-problem", "cros"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--help-problem"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("cross"), std::string::npos) << "did you mean\n" << bad.err;
}

TEST(Parabench, VersionNamesTheReleaseAndTheRevision) {
  const Result r = run_parabench({"--version"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, std::string("parabench ") + para::kVersion + " (" + para::kGitRevision + ")\n");
  EXPECT_NE(r.out.find('.'), std::string::npos);      // "0.1.0"
  EXPECT_EQ(run_parabench({"--version=1"}).code, 2);  // a flag takes no value
}

TEST(Parabench, WithoutATerminalProgressIsALogLineAtIntervalsAndQuietSilencesIt) {
  const std::vector<std::string> args = {"--problem", "pendulum", "--t-end", "2", "--dt", "0.001"};
  std::ostringstream out, err;
  ASSERT_EQ(para::app::run_command(args, para::app::Io{out, err, false, 1e-9}), 0) << err.str();
  const std::string log = err.str();
  EXPECT_EQ(log.find('\r'), std::string::npos) << "no terminal redraws in a log";
  std::size_t lines = 0;
  for (std::size_t at = log.find("parabench: t = "); at != std::string::npos;
       at = log.find("parabench: t = ", at + 1)) {
    ++lines;
    const std::string line = log.substr(at, log.find('\n', at) - at);
    EXPECT_NE(line.find(" of 2 s ("), std::string::npos) << line;
    EXPECT_NE(line.find("steps/s, ETA "), std::string::npos) << line;
    EXPECT_NE(line.find("s elapsed"), std::string::npos) << line;
  }
  EXPECT_GT(lines, 10u) << log;
  std::vector<std::string> quiet = args;
  quiet.push_back("--quiet");
  std::ostringstream out2, err2;
  ASSERT_EQ(para::app::run_command(quiet, para::app::Io{out2, err2, false, 1e-9}), 0);
  EXPECT_EQ(err2.str().find("parabench: t = "), std::string::npos) << err2.str();
  std::ostringstream out3, err3;  // the default of an Io: no log lines
  ASSERT_EQ(para::app::run_command(args, para::app::Io{out3, err3, false}), 0);
  EXPECT_EQ(err3.str().find("parabench: t = "), std::string::npos) << err3.str();
}

TEST(Parabench, IdasOwnStepsAndFailuresAreInTheSummaryRow) {
  const fs::path summary =
      fs::temp_directory_path() / ("parabench_ida_row_" + std::to_string(::getpid()) + ".json");
  const Result r = run_parabench({"--problem", "pendulum", "--integrator", "ida", "--t-end", "2", "--quiet",
                                  "--summary", summary.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::size_t at = r.out.find("own step control: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  long steps = -1, fails = -1, nonlinear = -1;
  ASSERT_EQ(
      std::sscanf(r.out.c_str() + at, "own step control: %ld internal steps, %ld error-test failures, %ld",
                  &steps, &fails, &nonlinear),
      3)
      << r.out.substr(at, 120);
  std::ifstream in(summary);
  std::stringstream text;
  text << in.rdbuf();
  const std::string js = text.str();
  EXPECT_NE(js.find("\"internal_steps\": " + std::to_string(steps)), std::string::npos) << js;
  EXPECT_NE(js.find("\"error_test_fails\": " + std::to_string(fails)), std::string::npos) << js;
  EXPECT_GT(steps, 300) << "IDA takes many more steps than the 200 output intervals";
  fs::remove(summary);
  // A fixed-step scheme has no such line.
  EXPECT_EQ(
      run_parabench({"--problem", "pendulum", "--t-end", "0.2", "--quiet"}).out.find("own step control"),
      std::string::npos);
}

TEST(Parabench, TheParameterEchoShowsTheValuesASmokeRunUses) {
  // --smoke changes defaults (the cross's mesh 0.3 m, the parafoil's and the ring-slot's window):
  // the echo names the value used, not the full run's.
  const Result cross = run_parabench({"--problem", "cross", "--smoke", "--max-steps", "1"});
  EXPECT_NE(cross.out.find("mesh_size = 0.3 ("), std::string::npos) << cross.out.substr(0, 300);
  const Result given =
      run_parabench({"--problem", "cross", "--smoke", "--set", "mesh_size=0.2", "--max-steps", "1"});
  EXPECT_NE(given.out.find("mesh_size = 0.2 (given)"), std::string::npos) << given.out.substr(0, 300);
  const Result full = run_parabench({"--problem", "cross", "--max-steps", "1"});
  EXPECT_NE(full.out.find("mesh_size = 0.1 ("), std::string::npos) << full.out.substr(0, 300);
  const Result foil = run_parabench({"--problem", "parafoil", "--smoke", "--max-steps", "1"});
  EXPECT_NE(foil.out.find("t_end = 1 ("), std::string::npos) << foil.out.substr(0, 600);
  const Result ring = run_parabench({"--problem", "ringslot", "--smoke", "--max-steps", "1"});
  EXPECT_NE(ring.out.find("mesh_size = 0.16 ("), std::string::npos) << ring.out.substr(0, 600);
}

TEST(Parabench, EveryVerificationProblemsKnownAnswerIsComparedByTheRun) {
  // Each reference line ends with its measured value and whether it is within its tolerance (the
  // Hencky membrane by --static: its dynamic run takes half a minute).
  for (const auto& args : std::vector<std::vector<std::string>>{{"--problem", "sdof"},
                                                                {"--problem", "terminal_velocity"},
                                                                {"--problem", "taut_string"},
                                                                {"--problem", "pendulum"},
                                                                {"--problem", "catenary"},
                                                                {"--problem", "hencky", "--static"}}) {
    std::vector<std::string> a = args;
    a.push_back("--quiet");
    const Result r = run_parabench(a);
    ASSERT_EQ(r.code, 0) << args[1] << "\n" << r.err;
    const std::size_t refs = r.out.find("\nreferences (");
    ASSERT_NE(refs, std::string::npos) << args[1] << "\n" << r.out;
    std::istringstream lines(r.out.substr(refs + 1));
    std::string line;
    std::getline(lines, line);  // the heading
    int compared = 0;
    while (std::getline(lines, line) && line.rfind("  ", 0) == 0) {
      EXPECT_NE(line.find("; measured "), std::string::npos) << args[1] << ": " << line;
      EXPECT_EQ(line.find("OUTSIDE"), std::string::npos) << args[1] << ": " << line;
      ++compared;
    }
    EXPECT_GE(compared, 1) << args[1];
  }
}

TEST(Parabench, AlphaIsGammaAndBetaFollows) {
  const Result r = run_parabench(
      {"--integrator", "newmark", "--alpha", "0.6", "--problem", "sdof", "--t-end", "0.2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gamma = 0.6 (given as alpha)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("beta = 0.3025"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("problem sdof:"), std::string::npos);
  EXPECT_NE(r.out.find("steps"), std::string::npos);  // the summary table
  EXPECT_TRUE(r.err.empty()) << r.err;                // no progress line off a terminal
}

TEST(Parabench, BadInputExitsTwoNamingTheOption) {
  const std::vector<std::vector<std::string>> cases = {
      {"--alpha", "0.6", "--gamma", "0.7"},
      {"--no-such-option", "1"},
      {"--dt", "-1"},
      {"--dt", "abc"},
      {"--dt"},
      {"--problem", "nope"},
      {"--integrator", "nope"},
      {"--alpha", "2"},
      {"--problem", "sdof", "--scene", "x.json"},
      {"--set", "length"},
      {"--set", "length=-1"},
      {"--t-end", "0.1", "--t-end", "0.2"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = c;
    args.insert(args.end(), {"--t-end", "0.01", "--quiet"});
    if (c.size() >= 2 && c[0] == "--t-end") args = c;
    const Result r = run_parabench(args);
    EXPECT_EQ(r.code, 2) << c[0];
    EXPECT_EQ(r.err.rfind("parabench: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_NE(run_parabench({"--no-such-option", "1"}).err.find("--no-such-option"), std::string::npos);
  EXPECT_NE(run_parabench({"--dt", "abc"}).err.find("--dt"), std::string::npos);
  EXPECT_NE(run_parabench({"--alpha", "0.6", "--gamma", "0.7"}).err.find("alpha"), std::string::npos);
}

TEST(Parabench, RunFileIsReadable) {
  const fs::path path =
      fs::temp_directory_path() / ("parabench_test_run_" + std::to_string(::getpid()) + ".h5");
  fs::remove(path);
  const Result r = run_parabench({"--problem", "terminal_velocity", "--alpha", "0.6", "--t-end", "0.5",
                                  "--quiet", "--snapshot-every", "2", "--out", path.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const para::Hdf5Reader file(path);
  EXPECT_EQ(file.attribute("/run", "status"), "ok");
  EXPECT_EQ(file.attribute("/run", "problem"), "terminal_velocity");
  EXPECT_DOUBLE_EQ(file.attribute_real("/run", "integrator.gamma"), 0.6);
  EXPECT_TRUE(file.is_dataset("/probes/payload/v"));
  EXPECT_GT(file.attribute_real("/run", "steps"), 0);
  fs::remove(path);
  fs::remove(para::xdmf_path_for(path));
}

TEST(Parabench, OutNeedsStructuralModel) {
  const fs::path path =
      fs::temp_directory_path() / ("parabench_test_sdof_" + std::to_string(::getpid()) + ".h5");
  EXPECT_EQ(run_parabench({"--problem", "sdof", "--t-end", "0.1", "--quiet", "--out", path.string()}).code,
            2);
}

TEST(Parabench, TerminalVelocityReference) {
  const Result r = run_parabench({"--problem", "terminal_velocity", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("measured -17.9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(within"), std::string::npos) << r.out;
}

TEST(Parabench, SceneFileRuns) {
  const fs::path path =
      fs::temp_directory_path() / ("parabench_test_scene_" + std::to_string(::getpid()) + ".h5");
  const Result r = run_parabench({"--scene", data_path("inline_scene.json"), "--t-end", "0.02", "--dt",
                                  "0.001", "--quiet", "--out", path.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("scene "), std::string::npos);
  const para::Hdf5Reader file(path);
  EXPECT_EQ(file.attribute("/run", "status"), "ok");
  EXPECT_EQ(file.attribute("/run", "problem"), "scene");
  fs::remove(path);
  fs::remove(para::xdmf_path_for(path));
  EXPECT_EQ(run_parabench({"--scene", data_path("no_such_scene.json"), "--quiet"}).code, 2);
}
