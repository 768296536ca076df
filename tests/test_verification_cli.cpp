// The verification problems run through the parabench command (the driver behind the
// executable) with their default settings, the run file read back, and the measured quantity
// compared with the problem's known answer within its stated tolerance (docs/problems.md).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "driver.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/json.hpp"
#include "problem_registry.hpp"

namespace para {
namespace {

/// A run file in a folder of this process's own: several checkouts may run the suite at once on
/// one machine, and a fixed path in /tmp would make them take each other's file lock.
std::filesystem::path own_path(const std::string& file) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("parabench_verify_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / file;
}

/// Runs `parabench --problem NAME --out FILE --force --quiet [extra]` (replacing the file of a previous run)
/// and returns the open run file.
Hdf5Reader run_cli(const std::string& name, const std::vector<std::string>& extra = {}) {
  const auto path = own_path(name + ".h5");
  std::vector<std::string> args = {"--problem", name, "--out", path.string(), "--force", "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  std::ostringstream out, err;
  const int code = app::run_command(args, app::Io{out, err, false});
  EXPECT_EQ(code, 0) << err.str();
  Hdf5Reader r(path);
  EXPECT_EQ(r.attribute("/run", "status"), "ok");
  return r;
}

/// Mean period from upward zero crossings of column `c` of an (k × 3) probe series.
double mean_period(const std::vector<double>& t, const MatX& x, int c) {
  std::vector<double> up;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double a = x(k - 1, c), b = x(k, c);
    if (a < 0 && b >= 0) up.push_back(t[k - 1] + (t[k] - t[k - 1]) * (-a) / (b - a));
  }
  return up.size() < 2 ? NAN : (up.back() - up.front()) / static_cast<double>(up.size() - 1);
}

Reference reference(const std::string& name, int k = 0) {
  return problems().make(name, {})->references()[k];
}

TEST(VerificationCli, TerminalVelocity) {
  const Hdf5Reader r = run_cli("terminal_velocity");
  const MatX v = r.matrix("/probes/payload/v");
  const Reference ref = reference("terminal_velocity");
  EXPECT_NEAR(v(v.rows() - 1, 2), ref.value, ref.tolerance * std::abs(ref.value));
}

TEST(VerificationCli, TautStringFrequency) {
  const Hdf5Reader r = run_cli("taut_string");
  const Reference ref = reference("taut_string");
  const double f = 1.0 / mean_period(r.read("/probes/midspan/t"), r.matrix("/probes/midspan/x"), 1);
  EXPECT_NEAR(f, ref.value, ref.tolerance * ref.value);
}

TEST(VerificationCli, PendulumPeriod) {
  const Hdf5Reader r = run_cli("pendulum");
  const Reference ref = reference("pendulum");
  EXPECT_NEAR(mean_period(r.read("/probes/bob/t"), r.matrix("/probes/bob/x"), 0), ref.value,
              ref.tolerance * ref.value);
}

TEST(VerificationCli, CatenarySag) {
  const Hdf5Reader r = run_cli("catenary");
  const Reference ref = reference("catenary");
  const MatX x = r.matrix("/probes/midspan/x");
  EXPECT_NEAR(-x(x.rows() - 1, 2), ref.value, ref.tolerance * ref.value);
}

TEST(VerificationCli, HenckyCentreDeflection) {
  // Default mesh (16 rings), q a/(E h) = 2.4e-4: w0/a ≈ 0.04, where follower pressure and the
  // Green strain differ from Föppl's theory by far less than the 2 % tolerance.
  const Hdf5Reader r = run_cli("hencky");
  const Reference ref = reference("hencky");
  const MatX x = r.matrix("/probes/centre/x");
  EXPECT_NEAR(x(x.rows() - 1, 2), ref.value, ref.tolerance * ref.value) << ref.source;
}

TEST(VerificationCli, SteadyStateModeConvergesToTheCatenary) {
  // Dynamic relaxation with generalized-α (ρ∞ = 0.8): stops when KE and the static residual are
  // small, before the problem's t_end, at Irvine's sag.
  const auto path = own_path("steady_catenary.h5");
  std::ostringstream out, err;
  const std::string summary = own_path("steady_catenary.json").string();
  const int code = app::run_command({"--problem", "catenary", "--integrator", "generalized_alpha", "--steady",
                                     "--out", path.string(), "--force", "--summary", summary, "--quiet"},
                                    app::Io{out, err, false});
  ASSERT_EQ(code, 0) << err.str();
  EXPECT_NE(out.str().find("steady state: converged"), std::string::npos) << out.str();
  // The verdict and the ratios that met the tolerances, in the summary and in /run.
  const json::Value s = json::parse_file(summary);
  EXPECT_EQ(s.find("status")->as_string(), "ok");
  const json::Value& v = *s.find("steady");
  EXPECT_EQ(v.find("verdict")->as_string(), "converged");
  EXPECT_LE(v.find("ke_ratio")->as_number(), v.find("ke_tol")->as_number());
  EXPECT_LE(v.find("residual_ratio")->as_number(), v.find("residual_tol")->as_number());
  EXPECT_EQ(v.find("ke_tol")->as_number(), 1e-10);  // the documented defaults
  EXPECT_EQ(v.find("residual_tol")->as_number(), 1e-6);
  const Hdf5Reader r(path);
  EXPECT_EQ(r.attribute("/run", "steady.verdict"), "converged");
  EXPECT_LE(std::stod(r.attribute("/run", "steady.residual_ratio")), 1e-6);
  const std::vector<double> t = r.read("/probes/midspan/t");
  EXPECT_LT(t.back(), problems().make("catenary", {})->time_span().t_end);
  const MatX x = r.matrix("/probes/midspan/x");
  const Reference ref = reference("catenary");
  EXPECT_NEAR(-x(x.rows() - 1, 2), ref.value, ref.tolerance * ref.value);
}

TEST(VerificationCli, SteadyStateNotReachedIsReportedAndNonZero) {
  std::ostringstream out, err;
  const auto path = own_path("unsteady_catenary.h5");
  const std::string summary = own_path("unsteady_catenary.json").string();
  const int code = app::run_command({"--problem", "catenary", "--steady", "--t-end", "2", "--out",
                                     path.string(), "--force", "--summary", summary, "--quiet"},
                                    app::Io{out, err, false});
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.str().find("steady state: NOT reached"), std::string::npos) << out.str();
  EXPECT_NE(err.str().find("steady state not reached"), std::string::npos) << err.str();
  // The last lines name both files of the run, as a converged run's do.
  EXPECT_NE(out.str().find("run file: " + path.string() + " (and "), std::string::npos) << out.str();
  EXPECT_NE(out.str().find(".xdmf)"), std::string::npos) << out.str();
  // Not "ok": the summary's status says the steady state was not reached, and so does /run.
  const json::Value s = json::parse_file(summary);
  EXPECT_EQ(s.find("status")->as_string(), "not_converged");
  const json::Value& v = *s.find("steady");
  EXPECT_EQ(v.find("verdict")->as_string(), "not_converged");
  EXPECT_TRUE(v.find("ke_ratio")->as_number() > v.find("ke_tol")->as_number() ||
              v.find("residual_ratio")->as_number() > v.find("residual_tol")->as_number());
  EXPECT_EQ(Hdf5Reader(path).attribute("/run", "steady.verdict"), "not_converged");
}

}  // namespace
}  // namespace para
