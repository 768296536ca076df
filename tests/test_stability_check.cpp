// Blow-up detection of the run loop (src/para/run.hpp): a run that has gone unstable ends with
// status "unstable" and exit 1; physical runs never come near the rule. docs/reliability.md.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "para/io/hdf5_reader.hpp"
#include "para/io/json.hpp"
#include "run_parabench.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;
using test_support::run_parabench;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

const json::Value& at(const json::Value& v, std::string_view key) {
  const json::Value* p = v.find(key);
  if (!p) throw std::runtime_error("summary: no key '" + std::string(key) + "'");
  return *p;
}

// The trapezoidal rule (Newmark γ = ½, the default integrator) on the pendulum with a stiff cable
// (EA = 1e9 N) at Δt = 0.02 s: the slack/taut snaps of the stiff cable pump energy in until the
// bob flies off. Physically the bob's speed never exceeds √(2gL(1 − cos 60°)) = √(gL).
TEST(StabilityCheck, TrapezoidalStiffPendulumBlowUpEndsUnstable) {
  const fs::path dir = fresh_dir("para_test_stability_pendulum");
  const std::vector<std::string> base = {"--problem",    "pendulum", "--set",  "axial_stiffness=1e9",
                                         "--integrator", "newmark",  "--dt",   "0.02",
                                         "--t-end",      "2",        "--quiet"};
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--out", (dir / "run.h5").string()});
  const auto r = run_parabench(args);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("(unstable): unstable at t = "), std::string::npos) << r.err;
  const json::Value s = json::parse_file((dir / "run.summary.json").string());
  EXPECT_EQ(at(s, "status").as_string(), "unstable");
  EXPECT_EQ(at(s, "exit_code").as_number(), 1);
  EXPECT_NE(at(s, "reason").as_string().find("times the energy supplied"), std::string::npos);
  const json::Value& e = at(s, "energy");
  EXPECT_GT(at(e, "peak_energy_ratio").as_number(), 10.0);
  EXPECT_FALSE(at(e, "within_tolerance").as_bool());
  EXPECT_LT(at(s, "t_final").as_number(), 2.0);
  // The energy the run reports is far beyond what gravity can give the bob (m g L (1 − cos θ0)
  // at most): KE + SE above 10 times the supplied energy.
  const double KE_SE = at(e, "KE").as_number() + at(e, "SE").as_number();
  EXPECT_GT(KE_SE, 10 * std::abs(at(e, "W_ext").as_number()));
  // The run file says the same.
  EXPECT_EQ(Hdf5Reader(dir / "run.h5").attribute("/run", "status"), "unstable");

  // Without the check the same run goes on to t_end and exits 0: the check is what stopped it.
  // It does not pass silently: the blow-up is flagged in the log (its energy error at the end is
  // small, relative to the blown-up energy the ledger has seen), and the summary has the ratio.
  args = base;
  args.insert(args.end(), {"--no-stability-check", "--summary", (dir / "unchecked.json").string()});
  const auto unchecked = run_parabench(args);
  EXPECT_EQ(unchecked.code, 0) << unchecked.err;
  EXPECT_NE(unchecked.err.find("warning: KE + SE reached"), std::string::npos) << unchecked.err;
  EXPECT_NE(unchecked.err.find("times the energy supplied"), std::string::npos) << unchecked.err;
  const json::Value su = json::parse_file((dir / "unchecked.json").string());
  EXPECT_GT(at(at(su, "energy"), "peak_energy_ratio").as_number(), 10.0);
  // A larger factor lets it run further before it trips.
  args = base;
  args.insert(args.end(), {"--unstable-energy-factor", "1e6"});
  const auto lenient = run_parabench(args);
  EXPECT_NE(lenient.code, 2) << lenient.err;
}

TEST(StabilityCheck, BadFactorIsAnInputError) {
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--unstable-energy-factor", "1"},
                                                {"--unstable-energy-factor", "-3"},
                                                {"--unstable-energy-factor", "5", "--no-stability-check"},
                                                {"--energy-tol", "0"}}) {
    std::vector<std::string> args = {"--problem", "sdof", "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_parabench(args);
    EXPECT_EQ(r.code, 2) << extra[0];
    EXPECT_NE(r.err.find(extra[0] == "--energy-tol" ? "--energy-tol" : "--unstable-energy-factor"),
              std::string::npos)
        << r.err;
  }
}

// Physical runs stay below the bound KE + SE ≤ (KE + SE)_0 + |W_ext| + |W_act| (drag and damping
// only remove energy), to the ledger's quadrature error, far from the factor 10 of the rule: the
// verification problems at their defaults and the parachute problems' smoke variants (their
// full defaults are the studies' dt1 level, checked by studies/check_results.py).
TEST(StabilityCheck, PhysicalRunsStayBelowTheSuppliedEnergy) {
  const fs::path dir = fresh_dir("para_test_stability_physical");
  const std::vector<std::vector<std::string>> runs = {{"--problem", "sdof"},
                                                      {"--problem", "pendulum"},
                                                      {"--problem", "catenary"},
                                                      {"--problem", "taut_string"},
                                                      {"--problem", "terminal_velocity"},
                                                      {"--problem", "cross", "--smoke"},
                                                      {"--problem", "parafoil", "--smoke"}};
  for (const auto& run : runs) {
    std::vector<std::string> args = run;
    const std::string summary = (dir / (run[1] + ".json")).string();
    args.insert(args.end(), {"--quiet", "--summary", summary});
    const auto r = run_parabench(args);
    EXPECT_EQ(r.code, 0) << run[1] << ": " << r.err;
    const json::Value s = json::parse_file(summary);
    EXPECT_EQ(at(s, "status").as_string(), "ok") << run[1];
    const double ratio = at(at(s, "energy"), "peak_energy_ratio").as_number();
    EXPECT_GT(ratio, 0.1) << run[1];  // the motion did happen
    EXPECT_LE(ratio, 1.01) << run[1];
  }
}

// Central difference at its default step on the taut string (ω_max = 2.5e5 rad/s): with the
// problem's output interval 0.2 ms (28.1 steps of 0.9 Δt_crit) and with 2⁻¹² s, a run to 0.05 s
// stays stable. Stepping at 0.9 Δt_crit and shortening the last step before each output went
// unstable at t = 0.025 s and 0.014 s (KE + SE above 10 times the energy supplied).
TEST(StabilityCheck, CentralDifferenceDefaultStepIsStableBetweenOutputs) {
  for (const char* every : {"0.0002", "0.000244140625"}) {
    const auto r = run_parabench({"--problem", "taut_string", "--integrator", "central", "--t-end", "0.05",
                                  "--output-every", every, "--quiet"});
    EXPECT_EQ(r.code, 0) << every << ": " << r.err;
    EXPECT_EQ(r.err.find("unstable"), std::string::npos) << every << ": " << r.err;
  }
  // dt_policy cap (the studies' levels): each requested 0.2 ms in 29 equal sub-steps (0.2 ms over
  // 0.9 Δt_crit = 28.1), so the smallest step is 0.2 ms / 29, not a short remainder.
  const fs::path dir = fresh_dir("para_test_stability_cd_cap");
  const std::string summary = (dir / "cap.json").string();
  const auto r = run_parabench({"--problem", "taut_string", "--integrator", "central", "--dt-policy", "cap",
                                "--dt", "0.0002", "--t-end", "0.05", "--quiet", "--summary", summary});
  EXPECT_EQ(r.code, 0) << r.err;
  const json::Value s = json::parse_file(summary);
  const double dt_crit = std::stod(at(at(s, "parameters"), "integrator.dt_crit").as_string());
  const double n = std::ceil(0.0002 / (0.9 * dt_crit));
  EXPECT_EQ(n, 29.0);
  EXPECT_NEAR(at(s, "min_dt").as_number(), 0.0002 / n, 1e-9 * 0.0002 / n);
  EXPECT_EQ(at(at(s, "counters"), "steps").as_number(), 250 * n);
}

// Central difference: the default step is safety · Δt_crit (reported), a requested step above it
// is refused (exit 2) unless dt_policy says otherwise.
TEST(StabilityCheck, CentralDifferenceStepLimit) {
  const fs::path dir = fresh_dir("para_test_stability_cd");
  // Pendulum, EA = 1e6 N, m = 1 kg, L = 1 m: ω_max ≈ √(EA/(L m)) = 1000 rad/s, Δt_crit ≈ 2 ms.
  const auto by_default = run_parabench({"--problem", "pendulum", "--integrator", "central", "--t-end", "0.2",
                                         "--quiet", "--out", (dir / "cd.h5").string()});
  ASSERT_EQ(by_default.code, 0) << by_default.err;
  EXPECT_NE(by_default.out.find("at most the stable step"), std::string::npos) << by_default.out;
  const json::Value s = json::parse_file((dir / "cd.summary.json").string());
  const json::Value& p = at(s, "parameters");
  const double dt_crit = std::stod(at(p, "integrator.dt_crit").as_string());
  const double dt = std::stod(at(p, "run.dt").as_string());
  EXPECT_NEAR(dt_crit, 2.0 / 1000.0, 0.2 * 2.0 / 1000.0);
  // The largest step ≤ 0.9 Δt_crit that divides the output interval: uniform steps.
  const double every = std::stod(at(p, "run.output_every").as_string());
  EXPECT_NEAR(dt, every / std::ceil(every / (0.9 * dt_crit)), 1e-12 * dt);
  EXPECT_LE(dt, 0.9 * dt_crit * (1 + 1e-12));
  EXPECT_GT(dt, 0.9 * dt_crit * (every / (every + 0.9 * dt_crit)));  // not one step less than it could
  const Hdf5Reader file(dir / "cd.h5");
  EXPECT_EQ(file.attribute("/run", "integrator.dt_crit"), at(p, "integrator.dt_crit").as_string());
  EXPECT_EQ(file.attribute("/run", "run.dt"), at(p, "run.dt").as_string());

  const std::string above = std::to_string(3 * dt_crit);
  const auto refused = run_parabench({"--problem", "pendulum", "--integrator", "central", "--dt", above,
                                      "--t-end", "0.2", "--quiet", "--out", (dir / "refused.h5").string()});
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("above the stable step"), std::string::npos) << refused.err;
  // Known only after init, when the run file exists: it says the run was refused and why (before,
  // "interrupted"), as the summary does.
  const Hdf5Reader refused_file(dir / "refused.h5");
  EXPECT_EQ(refused_file.attribute("/run", "status"), "bad_input");
  EXPECT_NE(refused_file.attribute("/run", "reason").find("above the stable step"), std::string::npos);
  EXPECT_EQ(at(json::parse_file((dir / "refused.summary.json").string()), "status").as_string(), "bad_input");
  // dt_policy free runs it, warns above Δt_crit, and the blow-up ends the run as unstable.
  const auto forced = run_parabench({"--problem", "pendulum", "--integrator", "central", "--dt-policy",
                                     "free", "--dt", above, "--t-end", "1", "--quiet"});
  EXPECT_EQ(forced.code, 1) << forced.err;
  EXPECT_NE(forced.err.find("exceeds the critical step estimate"), std::string::npos) << forced.err;
  EXPECT_NE(forced.err.find("(unstable)"), std::string::npos) << forced.err;
}

}  // namespace
}  // namespace para
