// Quantities of interest (para/qoi.hpp, problems/*): the measuring helpers against closed forms,
// the verification problems' QoIs against their known answers through the driver, the run summary
// (--summary) read back with the project's JSON reader, and the energy ledger's scale.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>

#include "driver.hpp"
#include "para/fe/scene_measures.hpp"
#include "para/fe/structural_model.hpp"
#include "para/io/json.hpp"
#include "para/qoi.hpp"
#include "para/run.hpp"
#include "problem_registry.hpp"
#include "register.hpp"
#include "run_parabench.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;

TEST(Qoi, FirstReachTimeInterpolatesBetweenSamples) {
  SampledSignal s;
  for (int k = 0; k <= 10; ++k) s.add(0.1 * k, std::min(0.1 * k, 0.5) * 2);  // ramp to 1 at t = 0.5
  EXPECT_NEAR(first_reach_time(s, 0.9), 0.45, 1e-12);
  EXPECT_NEAR(first_reach_time(s, 0.3), 0.15, 1e-12);
  SampledSignal none;
  EXPECT_TRUE(std::isnan(first_reach_time(none, 0.9)));
  SampledSignal negative;
  negative.add(0, -1), negative.add(1, -2);
  EXPECT_TRUE(std::isnan(first_reach_time(negative, 0.9)));
}

TEST(Qoi, HermiteZeroCrossingsOfASine) {
  // y = sin(2πt/T) at 20 samples a period from t = −0.3h: the crossings kT (upward) and
  // (k + ½)T (downward), k = 0 … 4.
  const double T = 1.7, h = T / 20;
  std::vector<double> t, y, dy;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(k * h - 0.3 * h);  // no sample on a root
    y.push_back(std::sin(2 * std::numbers::pi * t.back() / T));
    dy.push_back(2 * std::numbers::pi / T * std::cos(2 * std::numbers::pi * t.back() / T));
  }
  const auto up = zero_crossings(t, y, dy, true), down = zero_crossings(t, y, dy, false);
  ASSERT_EQ(up.size(), 5u);
  ASSERT_EQ(down.size(), 5u);
  for (std::size_t k = 0; k < up.size(); ++k) {
    // Cubic Hermite error ≤ h⁴/384 max|y''''| = h⁴ (2π/T)⁴/384, divided by the slope 2π/T.
    const double bound = std::pow(h, 4) * std::pow(2 * std::numbers::pi / T, 3) / 384;
    EXPECT_NEAR(up[k], k * T, bound) << k;
    EXPECT_NEAR(down[k], (k + 0.5) * T, bound) << k;
  }
  EXPECT_NEAR(mean_period(up), T, 1e-6);
  EXPECT_TRUE(std::isnan(mean_period({1.0})));
}

/// A unit square in the plane z = 0 (normal +z) and its model.
StructuralModel unit_square(double tilt) {
  Scene s;
  const double c = std::cos(tilt), sn = std::sin(tilt);
  s.nodes = {Vec3(0, 0, 0), Vec3(c, 0, sn), Vec3(c, 1, sn), Vec3(0, 1, 0)};
  s.membrane_properties.push_back({"f", 1e6, 0.3, 1e-3, 100, nullptr});
  s.membranes.push_back({{0, 1, 2, 3}, 0});
  s.fixed.assign(4, {true, true, true});
  return StructuralModel(s);
}

TEST(Qoi, ProjectedAreaOfATiltedSquare) {
  for (double tilt : {0.0, std::numbers::pi / 3}) {
    const StructuralModel m = unit_square(tilt);
    Eigen::Matrix3Xd x;
    m.positions(0.0, Vec::Zero(m.n_dofs()), x);
    EXPECT_NEAR(projected_area(m, x, {0}, Vec3::UnitZ()), std::cos(tilt), 1e-14);
    EXPECT_NEAR(projected_area(m, x, {0}, -Vec3::UnitZ()), -std::cos(tilt), 1e-14);
  }
}

TEST(Qoi, VolumeWithSymmetryPlaneOfAHalfBox) {
  // Box [0, a] × [0, b] × [0, c] without its face on y = 0, outward normals: volume a b c.
  const double a = 2, b = 0.5, c = 1.5;
  Scene s;
  for (int k = 0; k < 8; ++k) s.nodes.emplace_back(a * (k & 1), b * ((k >> 1) & 1), c * ((k >> 2) & 1));
  s.membrane_properties.push_back({"f", 1e6, 0.3, 1e-3, 100, nullptr});
  // Faces x = 0, x = a, y = b, z = 0, z = c, counter-clockwise seen from outside.
  const std::vector<std::vector<int>> faces = {
      {0, 4, 6, 2}, {1, 3, 7, 5}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) s.membranes.push_back({f, 0});
  // The same faces as triangles.
  Scene tri = s;
  tri.membranes.clear();
  for (const auto& f : faces) {
    tri.membranes.push_back({{f[0], f[1], f[2]}, 0});
    tri.membranes.push_back({{f[0], f[2], f[3]}, 0});
  }
  for (const Scene& sc : {s, tri}) {
    Scene fixed = sc;
    fixed.fixed.assign(8, {true, true, true});
    const StructuralModel m(fixed);
    Eigen::Matrix3Xd x;
    m.positions(0.0, Vec::Zero(m.n_dofs()), x);
    std::vector<int> all(m.scene().membranes.size());
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
    EXPECT_NEAR(volume_with_symmetry_plane(m, x, all), a * b * c, 1e-13);
  }
}

TEST(Qoi, WidthAcrossAnAxis) {
  Eigen::Matrix3Xd x(3, 10);
  const Vec3 base(1, 2, 3), axis = Vec3(1, 1, 0).normalized(), e1 = Vec3(0, 0, 1), e2 = axis.cross(e1);
  x.col(0) = base;
  x.col(1) = base + 4 * axis;  // apex
  for (int k = 2; k < 10; ++k) {
    const double phi = 2 * std::numbers::pi * k / 8, r = k == 5 ? 0.7 : 0.5;
    x.col(k) = base + (1 + 0.2 * k) * axis + r * (std::cos(phi) * e1 + std::sin(phi) * e2);
  }
  EXPECT_NEAR(width_across_axis(x, {2, 3, 4, 5, 6, 7, 8, 9}, 1, 0), 1.4, 1e-14);
  EXPECT_NEAR(width_across_axis(x, {2, 3, 4}, 1, 0), 1.0, 1e-14);
}

using test_support::Result;
using test_support::run_parabench;

/// Read access to a parsed summary: s["qoi"]["period"]["value"].num().
struct J {
  const json::Value* v;
  J operator[](std::string_view k) const {
    const json::Value* p = v->find(k);
    if (!p) throw std::runtime_error("summary: no key '" + std::string(k) + "'");
    return {p};
  }
  double num() const { return v->as_number(); }
  const std::string& str() const { return v->as_string(); }
  std::size_t size() const { return v->size(); }
};

double qoi(J s, const std::string& name, const char* field = "value") {
  return s["qoi"][name][field].num();
}

TEST(Qoi, SdofPeriodAndFinalDisplacementMeetTheirKnownAnswers) {
  const fs::path dir = fs::temp_directory_path() / ("para_test_qoi_sdof_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path summary = dir / "s.json";
  // Undamped: period 1 s, u(t) = u0 cos(2πt). At 10.125 periods both phase and amplitude errors show.
  const Result r = run_parabench({"--problem", "sdof", "--set", "periods=10.125", "--dt", "0.0025", "--quiet",
                                  "--summary", summary.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Value s_json = json::parse_file(summary.string());
  const J s{&s_json};
  EXPECT_EQ(s["status"].str(), "ok");
  EXPECT_NEAR(qoi(s, "period", "known"), 1.0, 1e-12);
  EXPECT_NEAR(qoi(s, "u_end", "known"), 0.01 * std::cos(2 * std::numbers::pi * 10.125), 1e-15);
  // Trapezoidal rule: period error (ωΔt)²/12 relative, here 2e-5; the phase error it accumulates
  // over 10 periods moves u(t_end) by u0 · 2π · 10.125 · 2e-5.
  const double h = 2 * std::numbers::pi * 0.0025;
  EXPECT_NEAR(qoi(s, "period"), 1.0, 1.2 * h * h / 12);
  EXPECT_NEAR(qoi(s, "u_end"), qoi(s, "u_end", "known"),
              1.2 * 0.01 * 2 * std::numbers::pi * 10.125 * h * h / 12);
  // The counters and the resolved parameters are there.
  EXPECT_EQ(s["counters"]["steps"].num(), 4050);
  EXPECT_EQ(s["parameters"]["integrator"].str(), "newmark");
  EXPECT_GT(s["timing"]["cpu"].num(), 0.0);
  EXPECT_EQ(s["machine"]["load_start"].size(), 3u);
  EXPECT_NE(r.out.find("quantities of interest (sdof)"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(Qoi, PendulumPeriodMeetsTheEllipticIntegral) {
  const fs::path dir = fs::temp_directory_path() / ("para_test_qoi_pendulum_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const Result r = run_parabench({"--problem", "pendulum", "--set", "axial_stiffness=1e8", "--quiet",
                                  "--summary", (dir / "s.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Value s_json = json::parse_file((dir / "s.json").string());
  const J s{&s_json};
  // 4 √(L/g) K(sin 30°), K(0.5) = 1.685750354812596 (Abramowitz & Stegun 17.3).
  const double T = 4 * std::sqrt(1.0 / 9.81) * 1.685750354812596;
  EXPECT_NEAR(qoi(s, "period", "known"), T, 1e-9 * T);
  EXPECT_NEAR(qoi(s, "period"), T, 1e-4 * T);
  // The ledger's scale is the largest energy seen, so the trapezoidal rule's error is small: divided
  // by the instantaneous energies it read 0.83 at the turning points.
  EXPECT_LT(s["energy"]["max_error"].num(), 1e-3);
  EXPECT_GT(s["energy"]["scale"].num(), 0.5 * 9.81 * (1 - std::cos(std::numbers::pi / 3)));
  fs::remove_all(dir);
}

TEST(Qoi, SummaryBesideTheRunFileAndOnFailure) {
  const fs::path dir = fs::temp_directory_path() / ("para_test_qoi_beside_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path h5 = dir / "run.h5";
  const Result r = run_parabench({"--problem", "terminal_velocity", "--quiet", "--out", h5.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Value s_json = json::parse_file((dir / "run.summary.json").string());
  const J s{&s_json};
  EXPECT_EQ(s["status"].str(), "ok");
  EXPECT_NEAR(qoi(s, "descent_speed"), qoi(s, "descent_speed", "known"),
              1e-3 * qoi(s, "descent_speed", "known"));
  // A run that stops early still leaves its summary, with the reason: central difference far above
  // its critical step on the stiff pendulum goes non-finite and runs out of cut-backs.
  const Result bad =
      run_parabench({"--problem", "pendulum", "--integrator", "central_difference", "--dt-policy", "free",
                     "--dt", "0.05", "--quiet", "--summary", (dir / "bad.json").string()});
  EXPECT_EQ(bad.code, 1) << bad.out;
  const json::Value b_json = json::parse_file((dir / "bad.json").string());
  const J b{&b_json};
  EXPECT_NE(b["status"].str(), "ok");
  EXPECT_FALSE(b["reason"].str().empty());
  EXPECT_EQ(b["exit_code"].num(), 1);
  // The summary may replace neither the run file, its sidecar, the scene nor a file that is not a
  // summary.
  for (const char* name : {"x.h5", "x.xdmf"})
    EXPECT_EQ(run_parabench({"--problem", "pendulum", "--out", (dir / "x.h5").string(), "--summary",
                             (dir / name).string(), "--quiet"})
                  .code,
              2)
        << name;
  { std::ofstream(dir / "notes.json") << "{\"mine\": 1}\n"; }
  const Result refused =
      run_parabench({"--problem", "sdof", "--summary", (dir / "notes.json").string(), "--quiet"});
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("not a parabench run summary"), std::string::npos) << refused.err;
  std::ifstream kept(dir / "notes.json");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(kept), {}), "{\"mine\": 1}\n");
  // An older summary is replaced.
  EXPECT_EQ(run_parabench({"--problem", "sdof", "--summary", (dir / "bad.json").string(), "--quiet"}).code,
            0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace para
