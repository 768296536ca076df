// The quasi-static continuation (integrators/static_equilibrium.hpp, `--static`): the load-scaled
// static residual and its Jacobian against finite differences; the catenary and the Hencky
// membrane against their known answers and against --steady (dynamic relaxation), at a fraction
// of its work (counted in factorizations, not timed); the load ramp; a mechanism reported by the
// DOFs of its mode; a ramp that does not end by t_end; bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "demo_scene.hpp"
#include "para/fe/jacobian_check.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/json.hpp"
#include "run_parabench.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;
using test_support::Result;
using test_support::run_parabench;

using test_support::at;
using test_support::contains;
using test_support::fresh_dir;

/// A QoI of a run summary: (value, known).
std::pair<double, double> qoi(const json::Value& summary, const std::string& name) {
  const json::Value& q = at(at(summary, "qoi"), name);
  return {at(q, "value").as_number(), q.find("known") ? at(q, "known").as_number() : NAN};
}

double counter(const json::Value& summary, const std::string& name) {
  return at(at(summary, "counters"), name).as_number();
}

TEST(StaticResidual, LoadScaledResidualAndJacobianMatchFiniteDifferences) {
  // The demo canopy (pressure, gravity, payload, slack and taut lines) with a nodal load, at a
  // random large-rotation state: g(u; λ) = r(t, u, 0, 0) with the loads times λ, and
  // J = ∂g/∂u + μ M, checked column by column, pattern included, at several λ.
  Scene scene = demo_scene({.cells = 3});
  scene.nodal_loads.push_back({2, Vec3(3.0, -2.0, 5.0), -1});
  const StructuralModel m(std::move(scene));
  std::mt19937 gen(7);
  std::normal_distribution<double> nd;
  const Mat3 Q = verify::random_rotation(gen, 0.8);
  Eigen::Matrix3Xd x(3, m.n_nodes());
  for (int N = 0; N < m.n_nodes(); ++N)
    x.col(N) = Q * (1.02 * m.scene().nodes[N]) + 0.01 * Vec3(nd(gen), nd(gen), nd(gen));
  const Vec u = verify::displacement_for(m, x);
  const int n = m.n_dofs();
  const Vec zero = Vec::Zero(n);
  for (const double lf : {0.0, 0.37, 1.0}) {
    const double mu = 25.0;
    JacobianCoeffs c;
    c.c_a = mu;
    PatternMatrix J(m.pattern());
    Vec g(n);
    ASSERT_EQ(m.static_residual(0.3, lf, u, c, g, &J), Status::Ok);
    // λ = 1 is the dynamic residual at rest.
    if (lf == 1.0) {
      Vec r(n);
      m.residual(0.3, u, zero, zero, r);
      EXPECT_LE((r - g).cwiseAbs().maxCoeff(), 1e-12 * r.cwiseAbs().maxCoeff());
    }
    // The loads enter linearly: g(λ) = g(0) + λ (g(1) − g(0)).
    Vec g0(n), g1(n);
    m.static_residual(0.3, 0.0, u, JacobianCoeffs{}, g0, nullptr);
    m.static_residual(0.3, 1.0, u, JacobianCoeffs{}, g1, nullptr);
    EXPECT_LE((g - (g0 + lf * (g1 - g0))).cwiseAbs().maxCoeff(), 1e-9 * g1.cwiseAbs().maxCoeff());
    MatX Jf(n, n);
    Vec up = u, gp(n), gm(n);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6 * (1 + std::abs(u[j]));
      up[j] = u[j] + h;
      m.static_residual(0.3, lf, up, JacobianCoeffs{}, gp, nullptr);
      up[j] = u[j] - h;
      m.static_residual(0.3, lf, up, JacobianCoeffs{}, gm, nullptr);
      up[j] = u[j];
      Jf.col(j) = (gp - gm) / (2 * h);
    }
    PatternMatrix M(m.pattern());
    m.mass(M);
    const MatX expected = Jf + mu * M.to_dense();
    const double scale = expected.cwiseAbs().maxCoeff();
    EXPECT_LE((J.to_dense() - expected).cwiseAbs().maxCoeff(), 1e-6 * scale) << "load factor " << lf;
    int missing = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (std::abs(expected(i, j)) > 1e-9 * scale && m.pattern().slot(i, j) < 0) ++missing;
    EXPECT_EQ(missing, 0) << "load factor " << lf;
  }
}

TEST(Static, CatenaryMatchesIrvineAndTheDynamicRelaxation) {
  // The cable starts on a circular arc at zero tension: K is singular there (a chain of
  // unstressed links), so Newton alone cannot start; the regularised iteration does.
  const fs::path dir = fresh_dir("para_test_static_catenary");
  const Result st = run_parabench({"--problem", "catenary", "--static", "--quiet", "--summary",
                                   (dir / "static.json").string(), "--out", (dir / "static.h5").string()});
  ASSERT_EQ(st.code, 0) << st.out << st.err;
  EXPECT_TRUE(contains(st.out, "static equilibrium: converged")) << st.out;
  const json::Value s = json::parse_file((dir / "static.json").string());
  const auto [sag, known] = qoi(s, "sag");
  EXPECT_NEAR(sag, known, 5e-3 * known);  // the problem's stated tolerance (discretisation)
  EXPECT_EQ(Hdf5Reader(dir / "static.h5").attribute("/run", "static.verdict"), "converged");
  EXPECT_LT(std::stod(Hdf5Reader(dir / "static.h5").attribute("/run", "static.residual_ratio")), 1e-6);

  const Result dr = run_parabench({"--problem", "catenary", "--integrator", "generalized_alpha", "--steady",
                                   "--quiet", "--summary", (dir / "steady.json").string()});
  ASSERT_EQ(dr.code, 0) << dr.err;
  const json::Value d = json::parse_file((dir / "steady.json").string());
  const double sag_steady = qoi(d, "sag").first;
  // Both are the same discrete equilibrium: they agree far better than either meets Irvine.
  EXPECT_NEAR(sag, sag_steady, 1e-5 * known);
  // At a fraction of the work: factorizations counted, not timed.
  EXPECT_LT(counter(s, "factorizations") * 5, counter(d, "factorizations"))
      << "static " << counter(s, "factorizations") << ", steady " << counter(d, "factorizations");
}

TEST(Static, HenckyMembraneMatchesTheSeriesAndTheDynamicRelaxation) {
  // A flat, unstressed membrane under pressure: no transverse stiffness at the start.
  const fs::path dir = fresh_dir("para_test_static_hencky");
  const Result st = run_parabench(
      {"--problem", "hencky", "--static", "--quiet", "--summary", (dir / "static.json").string()});
  ASSERT_EQ(st.code, 0) << st.out << st.err;
  const json::Value s = json::parse_file((dir / "static.json").string());
  const auto [w, known] = qoi(s, "centre_deflection");
  EXPECT_NEAR(w, known, 2e-2 * std::abs(known));  // the problem's stated tolerance (mesh)
  // Against the dynamic relaxation on the 8-ring mesh (it settles by 0.32 s; 0.4 s given).
  const Result st8 = run_parabench({"--problem", "hencky", "--set", "rings=8", "--static", "--quiet",
                                    "--summary", (dir / "static8.json").string()});
  ASSERT_EQ(st8.code, 0) << st8.err;
  const Result dr =
      run_parabench({"--problem", "hencky", "--set", "rings=8", "--integrator", "generalized_alpha",
                     "--steady", "--t-end", "0.4", "--quiet", "--summary", (dir / "steady8.json").string()});
  ASSERT_EQ(dr.code, 0) << dr.err;
  const json::Value s8 = json::parse_file((dir / "static8.json").string());
  const json::Value d = json::parse_file((dir / "steady8.json").string());
  EXPECT_NEAR(qoi(s8, "centre_deflection").first, qoi(d, "centre_deflection").first, 1e-4 * std::abs(known));
  EXPECT_LT(counter(s8, "factorizations") * 5, counter(d, "factorizations"))
      << "static " << counter(s8, "factorizations") << ", steady " << counter(d, "factorizations");
}

TEST(Static, TheLoadRampIsTheContinuationAndMustEndByTEnd) {
  // Hencky's deflection grows as q^(1/3): at half the ramp the state is the equilibrium at half
  // the pressure, 2^(-1/3) of the full deflection; Föppl's theory neglects terms of order
  // (w/a)² ≈ 2e-3 here, the tolerance.
  const fs::path dir = fresh_dir("para_test_static_ramp");
  const Result r =
      run_parabench({"--problem", "hencky", "--static", "--t-end", "2", "--load-ramp", "2", "--dt", "0.25",
                     "--output-every", "0.25", "--quiet", "--out", (dir / "r.h5").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const Hdf5Reader h5(dir / "r.h5");
  const std::vector<double> t = h5.read("/probes/centre/t");
  const std::vector<double> x = h5.read("/probes/centre/x");  // 3 per output
  ASSERT_EQ(t.size(), 9u);
  EXPECT_EQ(t[4], 1.0);
  const double w_half = x[3 * 4 + 2], w_full = x[3 * 8 + 2];
  EXPECT_NEAR(w_half / w_full, std::cbrt(0.5), 2e-3);
  EXPECT_EQ(x[2], 0.0);  // t0: flat, load factor 0
  // A ramp longer than the run leaves it at part load: an error, not a success.
  const Result part =
      run_parabench({"--problem", "hencky", "--set", "rings=4", "--static", "--t-end", "1", "--load-ramp",
                     "2", "--quiet", "--summary", (dir / "part.json").string()});
  EXPECT_EQ(part.code, 1) << part.err;
  EXPECT_TRUE(contains(part.err, "did not end by t_end")) << part.err;
  EXPECT_EQ(at(json::parse_file((dir / "part.json").string()), "status").as_string(), "not_converged");
}

TEST(Static, TwoStagesOwnWeightThenAShortenedLineInOneRun) {
  // A 2 kg mass on a 4 m line of four links (EA = 1000 N, nearly massless), hanging from a fixed
  // point: its weight rises over [0, 1] (--load-ramp 1), then the schedule shortens the line by
  // 10 % over [1, 2]. Each link carries W = m g; its true force EA ε l/L0 with the Green strain
  // ε = (λ² − 1)/2, λ = l/L0, gives EA (λ³ − λ)/2 = W, so the mass hangs at 4 L0 λ below the
  // support: L0 = 1 m at t = 1, 0.9 m at t = 2.
  const fs::path dir = fresh_dir("para_test_static_stages");
  std::ofstream(dir / "line.json") << R"({
  "nodes": [[0, 0, 0], [0, 0, -1], [0, 0, -2], [0, 0, -3], [0, 0, -4]],
  "cable_properties": {"line": {"EA": 1000, "linear_density": 1e-9}},
  "cables": [{"nodes": [0, 1], "property": "line", "cut_length": "distance", "schedule": "reel"},
             {"nodes": [1, 2], "property": "line", "cut_length": "distance", "schedule": "reel"},
             {"nodes": [2, 3], "property": "line", "cut_length": "distance", "schedule": "reel"},
             {"nodes": [3, 4], "property": "line", "cut_length": "distance", "schedule": "reel"}],
  "schedules": {"reel": {"times": [0, 1, 2], "values": [1, 1, 0.9]}},
  "point_masses": [{"node": 4, "mass": 2}],
  "gravity": [0, 0, -9.81],
  "fixed": [{"node": 0}],
  "probes": {"mass": 4},
  "time": {"t_end": 2, "dt": 0.1}
})";
  const fs::path out = dir / "line.h5";
  const Result r = run_parabench({"--scene", (dir / "line.json").string(), "--static", "--load-ramp", "1",
                                  "--dt", "0.1", "--output-every", "0.5", "--quiet", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "static equilibrium: converged")) << r.out;
  const double EA = 1000, W = 2 * 9.81 + 4 * 1e-9 * 9.81;  // the links' own weight: negligible
  double lambda = 1;
  for (int k = 0; k < 50; ++k)
    lambda -= (0.5 * EA * (lambda * lambda * lambda - lambda) - W) / (0.5 * EA * (3 * lambda * lambda - 1));
  const Hdf5Reader h5(out);
  const std::vector<double> t = h5.read("/probes/mass/t"), x = h5.read("/probes/mass/x");
  ASSERT_EQ(t.size(), 5u);  // 0, 0.5, 1, 1.5, 2
  EXPECT_EQ(t[2], 1.0);
  EXPECT_NEAR(x[3 * 2 + 2], -4 * 1.0 * lambda, 1e-6);  // own weight, line at full length
  EXPECT_NEAR(x[3 * 4 + 2], -4 * 0.9 * lambda, 1e-6);  // then shortened by 10 %
  EXPECT_NEAR(x[3 * 4 + 0], 0.0, 1e-12);               // straight below the support
}

TEST(Static, ABarInCompressionMatchesItsClosedFormAndACableCannot) {
  // A bar (tension_only: false) from a fixed node along x, its free end held in y and z and
  // pushed back by P = 50 N: N = EA ε λ = −P with ε = (λ² − 1)/2, λ = l/L0 < 1. A cable cannot
  // push back: its only equilibrium is on the other side of the anchor, pulled taut by the load
  // (N = +P at x = −2 λ_t).
  const fs::path dir = fresh_dir("para_test_static_bar");
  auto scene = [&](const char* tension_only) {
    const fs::path p = dir / (std::string("bar_") + tension_only + ".json");
    std::ofstream(p) << R"({
  "nodes": [[0, 0, 0], [2, 0, 0]],
  "cable_properties": {"strut": {"EA": 1000, "linear_density": 0.5, "tension_only": )"
                     << tension_only << R"(}},
  "cables": [{"nodes": [0, 1], "property": "strut", "cut_length": "distance"}],
  "fixed": [{"node": 0}, {"node": 1, "components": "yz"}],
  "nodal_loads": [{"node": 1, "force": [-50, 0, 0]}],
  "probes": {"end": 1},
  "time": {"t_end": 1, "dt": 0.1}
})";
    return p.string();
  };
  const Result bar =
      run_parabench({"--scene", scene("false"), "--static", "--quiet", "--out", (dir / "bar.h5").string()});
  ASSERT_EQ(bar.code, 0) << bar.out << bar.err;
  double lambda = 1;
  for (int k = 0; k < 50; ++k)
    lambda -=
        (0.5 * 1000 * (lambda * lambda * lambda - lambda) + 50) / (0.5 * 1000 * (3 * lambda * lambda - 1));
  const Hdf5Reader h5(dir / "bar.h5");
  const std::vector<double> x = h5.read("/probes/end/x");
  EXPECT_NEAR(x[x.size() - 3], 2 * lambda, 1e-9);
  EXPECT_LT(lambda, 1.0);
  const Result cable =
      run_parabench({"--scene", scene("true"), "--static", "--quiet", "--out", (dir / "cable.h5").string()});
  ASSERT_EQ(cable.code, 0) << cable.err;
  double lambda_t = 1;
  for (int k = 0; k < 50; ++k)
    lambda_t -= (0.5 * 1000 * (lambda_t * lambda_t * lambda_t - lambda_t) - 50) /
                (0.5 * 1000 * (3 * lambda_t * lambda_t - 1));
  const std::vector<double> xc = Hdf5Reader(dir / "cable.h5").read("/probes/end/x");
  EXPECT_NEAR(xc[xc.size() - 3], -2 * lambda_t, 1e-9);
  // A value that is not a boolean names the key.
  std::ofstream(dir / "bad.json") << R"({"nodes": [[0, 0, 0], [1, 0, 0]],
  "cable_properties": {"strut": {"EA": 1000, "linear_density": 0.5, "tension_only": "no"}},
  "cables": [{"nodes": [0, 1], "property": "strut", "cut_length": "distance"}], "fixed": [{"node": 0}],
  "time": {"t_end": 1, "dt": 0.1}})";
  const Result bad = run_parabench({"--scene", (dir / "bad.json").string(), "--quiet"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(contains(bad.err, "cable_properties.strut.tension_only")) << bad.err;
}

TEST(StaticResidual, ABarInTheAssembledModelHasAnExactJacobian) {
  // A compressed, rotated bar among cables: the model's J against finite differences, pattern
  // included (the bar's geometric stiffness is negative).
  Scene s;
  s.nodes = {Vec3(0, 0, 0), Vec3(1.0, 0.2, 0.1), Vec3(0.3, 1.1, -0.2)};
  s.cable_properties.push_back({"bar", 2000, 0.3, 0, 0, false});
  s.cable_properties.push_back({"cable", 1500, 0.2, 0, 0, true});
  s.cables.push_back({{0, 1}, 0, 1.1 * (s.nodes[1] - s.nodes[0]).norm(), -1});   // compressed bar
  s.cables.push_back({{1, 2}, 1, 0.95 * (s.nodes[2] - s.nodes[1]).norm(), -1});  // taut cable
  s.cables.push_back({{0, 2}, 0, 0.97 * (s.nodes[2] - s.nodes[0]).norm(), -1});  // bar in tension
  s.fixed.assign(3, {false, false, false});
  s.fixed[0] = {true, true, true};
  const StructuralModel m(std::move(s));
  const Vec u = 0.01 * Vec::LinSpaced(m.n_dofs(), -1, 1);
  const Vec z = Vec::Zero(m.n_dofs());
  const auto rep = verify::check_jacobian(m, 0, u, z, z, verify::Wrt::U);
  EXPECT_LE(rep.rel_error, 1e-6) << rep.worst;
  EXPECT_EQ(rep.missing_slots, 0);
}

TEST(Static, AMechanismIsReportedByTheDOFsOfItsMode) {
  // Two links at their cut length in a straight line between fixed ends: in equilibrium, but at
  // zero tension the middle node has no stiffness (a tension-only link at ε = 0 is slack): no
  // increment can fix that.
  const fs::path dir = fresh_dir("para_test_static_mechanism");
  std::ofstream(dir / "chain.json") << R"({
  "nodes": [[0, 0, 0], [1, 0, 0], [2, 0, 0]],
  "cable_properties": {"link": {"EA": 1000, "linear_density": 0.1}},
  "cables": [{"nodes": [0, 1], "property": "link", "cut_length": "distance"},
             {"nodes": [1, 2], "property": "link", "cut_length": "distance"}],
  "fixed": [{"node": 0}, {"node": 2}],
  "time": {"t_end": 1, "dt": 0.5}
})";
  const Result r = run_parabench({"--scene", (dir / "chain.json").string(), "--static", "--quiet"});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "mechanism")) << r.err;
  EXPECT_TRUE(contains(r.err, "node 1 y")) << r.err;
  EXPECT_TRUE(contains(r.err, "node 1 z")) << r.err;
  EXPECT_FALSE(contains(r.err, "node 0")) << r.err;  // the fixed ends are not unknowns
  EXPECT_TRUE(contains(r.err, "--steady")) << r.err;
}

TEST(Static, BadInputIsRefused) {
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--steady"},
                                                {"--integrator", "newmark"},
                                                {"--load-ramp", "-1"},
                                                {"--regularization", "0"}}) {
    std::vector<std::string> args = {"--problem", "catenary", "--static", "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Result r = run_parabench(args);
    EXPECT_EQ(r.code, 2) << extra[0] << ": " << r.err;
  }
  // --integrator static is --static.
  EXPECT_EQ(run_parabench({"--problem", "catenary", "--integrator", "static", "--quiet"}).code, 0);
}

}  // namespace
}  // namespace para
