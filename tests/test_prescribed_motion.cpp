// Prescribed non-zero displacements of fixed components (scene "fixed" entries with
// "displacement" and "schedule"): a mass on a bar whose support moves at constant speed against
// the closed form of base excitation, with the support's work closing the energy balance; a bar
// stretched by its moving end in a --static run against the closed-form tension and reaction;
// the consistent-mass coupling η M_fp v_p against its closed form; the Jacobian against finite
// differences at a moved configuration; bad input named by where it is.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "para/fe/jacobian_check.hpp"
#include "para/fe/structural_model.hpp"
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

TEST(PrescribedMotion, AMassOnABarFollowsItsMovingSupportAsBaseExcitationPredicts) {
  // Support (node 0) moved along x at V from t = 0; the mass m at node 1 on a bar of stiffness
  // k = EA/L, at rest at first. Relative motion z = u1 − u0: z'' + ω² z = −u0'' = 0, z(0) = 0,
  // z'(0) = −V, so u1(t) = V t − (V/ω) sin ωt (linear in the strain, which stays 1e-4: the
  // bar's Green-strain nonlinearity is 1.5e-4 of the amplitude). The support's work ∫ N V dt
  // enters W_act, and the trapezoidal rule's balance closes with it.
  const double EA = 1e4, L = 1, m = 1, V = 0.01, omega = std::sqrt(EA / L / m);
  const fs::path dir = fresh_dir("para_test_prescribed_base");
  std::ofstream(dir / "base.json") << R"({
  "nodes": [[0, 0, 0], [1, 0, 0]],
  "cable_properties": {"bar": {"EA": 1e4, "linear_density": 0, "tension_only": false}},
  "cables": [{"nodes": [0, 1], "property": "bar", "cut_length": "distance"}],
  "point_masses": [{"node": 1, "mass": 1}],
  "schedules": {"pull": {"times": [0, 10], "values": [0, 0.1]}},
  "fixed": [{"node": 0, "displacement": [1, 0, 0], "schedule": "pull"}, {"node": 1, "components": "yz"}],
  "probes": {"support": 0, "mass": 1},
  "time": {"t_end": 0.1, "dt": 0.0002, "output_every": 0.002}
})";
  const Result r = run_parabench({"--scene", (dir / "base.json").string(), "--integrator", "newmark",
                                  "--gamma", "0.5", "--quiet", "--out", (dir / "base.h5").string(),
                                  "--summary", (dir / "base.summary.json").string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const Hdf5Reader h5(dir / "base.h5");
  const std::vector<double> t = h5.read("/probes/mass/t");
  const std::vector<double> x1 = h5.read("/probes/mass/x"), x0 = h5.read("/probes/support/x");
  const std::vector<double> v0 = h5.read("/probes/support/v");
  ASSERT_GT(t.size(), 40u);
  double worst = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_NEAR(x0[3 * k], V * t[k], 1e-14) << "the support's position at t = " << t[k];
    if (k > 0) {
      EXPECT_NEAR(v0[3 * k], V, 1e-14) << "the support's velocity at t = " << t[k];
    }
    const double exact = L + V * t[k] - V / omega * std::sin(omega * t[k]);
    worst = std::max(worst, std::abs(x1[3 * k] - exact));
  }
  // Newmark γ = 0.5 at ω h = 0.02: phase error (ω h)²/12 per radian, ~1e-4 of V/ω here.
  EXPECT_LT(worst, 5e-3 * V / omega) << "worst deviation from V t - (V/w) sin wt";
  const json::Value s = json::parse_file((dir / "base.summary.json").string());
  const json::Value& e = at(s, "energy");
  const double w_act = at(e, "W_act").as_number();
  // The bar pushes back on the support with ∂Π/∂u0 = −N, N = k z = −k (V/ω) sin ωt (the bar is
  // compressed): W_act = ∫ −N V dt = m V² (1 − cos ωt) at t_end.
  const double w_exact = V * V * m * (1 - std::cos(omega * 0.1));
  EXPECT_NEAR(w_act, w_exact, 2e-2 * std::abs(w_exact));
  EXPECT_LT(at(e, "max_error").as_number(), 1e-3);
}

TEST(PrescribedMotion, AStaticRunStretchesTwoBarsByTheirMovingEnd) {
  // Node 2 moved by δ along x (by schedule over the run), node 1 free in x between two equal
  // bars: at equilibrium both stretch to λ = (2L + δ)/(2L), tension N = EA ε λ with ε = (λ² − 1)/2;
  // the support at node 2 pulls with +N, the one at node 0 with −N, and the middle node sits
  // at L λ.
  const double EA = 2000, L = 1, delta = 0.1;
  const fs::path dir = fresh_dir("para_test_prescribed_static");
  std::ofstream(dir / "pull.json") << R"({
  "nodes": [[0, 0, 0], [1, 0, 0], [2, 0, 0]],
  "cable_properties": {"bar": {"EA": 2000, "linear_density": 0.2}},
  "cables": [{"nodes": [0, 1], "property": "bar", "cut_length": "distance"},
             {"nodes": [1, 2], "property": "bar", "cut_length": "distance"}],
  "fixed": [{"node": 0}, {"node": 1, "components": "yz"},
            {"node": 2, "displacement": [0.1, 0, 0], "schedule": {"times": [0, 1], "values": [0, 1]}}],
  "probes": {"middle": 1, "end": 2},
  "time": {"t_end": 1, "dt": 0.1}
})";
  const Result r = run_parabench(
      {"--scene", (dir / "pull.json").string(), "--static", "--quiet", "--out", (dir / "pull.h5").string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const double lambda = (2 * L + delta) / (2 * L), N = EA * 0.5 * (lambda * lambda - 1) * lambda;
  const Hdf5Reader h5(dir / "pull.h5");
  const std::vector<double> xm = h5.read("/probes/middle/x"), xe = h5.read("/probes/end/x");
  EXPECT_NEAR(xm[xm.size() - 3], L * lambda, 1e-10);
  EXPECT_NEAR(xe[xe.size() - 3], 2 * L + delta, 1e-14);
  const std::vector<double> tension = h5.read("/snapshots/cable_tension");
  ASSERT_GE(tension.size(), 2u);
  EXPECT_NEAR(tension[tension.size() - 1], N, 1e-8 * N);
  EXPECT_NEAR(tension[tension.size() - 2], N, 1e-8 * N);
  const std::vector<long long> nodes = h5.read_int("/reactions/nodes");
  const std::vector<double> force = h5.read("/reactions/force");
  const std::size_t rows = nodes.size(), last = force.size() / (3 * rows) - 1;
  int seen = 0;
  for (std::size_t j = 0; j < rows; ++j) {
    const double fx = force[3 * (last * rows + j)];
    if (nodes[j] == 0) {
      EXPECT_NEAR(fx, -N, 1e-8 * N);
      ++seen;
    } else if (nodes[j] == 2) {
      EXPECT_NEAR(fx, N, 1e-8 * N);
      ++seen;
    }
  }
  EXPECT_EQ(seen, 2) << "both supports in /reactions/nodes";
}

/// A triangle with a moving corner (node 0 along x: u = V t about t = 0) and a cable from it to
/// a free node, with mass damping η, stiffness damping λ and drag.
Scene moving_corner_scene() {
  Scene s;
  s.nodes = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.2, 0.1, -1.0)};
  MembraneProperties mp;
  mp.name = "fabric";
  mp.youngs_modulus = 5e5, mp.poisson_ratio = 0.3, mp.density = 800, mp.thickness = 1e-4;
  s.membrane_properties.push_back(mp);
  s.membranes.push_back({{0, 1, 2}, 0});
  s.cable_properties.push_back({"line", 3000, 0.05, 2e-3, 1.2, true});
  s.cables.push_back({{0, 3}, 0, 0.97 * (s.nodes[3] - s.nodes[0]).norm(), -1});
  s.point_masses.push_back({3, 0.5, 0.1});
  s.air.density = 1.2;
  s.damping.eta = TimeFunction(7.0);
  s.damping.lambda = 2e-3;
  s.schedules.push_back(TimeFunction({-1.0, 1.0}, {-1.0, 1.0}));
  s.fixed.assign(4, {false, false, false});
  s.fixed[0] = {true, true, true};
  s.fixed[1][2] = true;
  s.prescribed.push_back({0, 0, 0.05, 0});  // u0x = 0.05 ψ(t), ψ = t on [-1, 1]
  s.prescribed.push_back({0, 2, -0.02, 0});
  return s;
}

TEST(PrescribedMotion, TheJacobianMatchesFiniteDifferencesAtAMovedConfiguration) {
  const StructuralModel m(moving_corner_scene());
  const int n = m.n_dofs();
  const Vec u = 0.01 * Vec::LinSpaced(n, -1, 1), v = 0.3 * Vec::LinSpaced(n, 1, -0.5),
            a = Vec::Constant(n, 2.0);
  for (const double t : {0.4, -0.7}) {
    for (verify::Wrt w : {verify::Wrt::U, verify::Wrt::V, verify::Wrt::A}) {
      const auto rep = verify::check_jacobian(m, t, u, v, a, w, w == verify::Wrt::A ? 0.1 : 1e-6, 1e-9, true);
      EXPECT_LE(rep.rel_error, 1e-6) << "t = " << t << " worst " << rep.worst;
      EXPECT_EQ(rep.missing_slots, 0);
    }
  }
  // The support moved: the positions carry the prescribed displacement at t.
  Eigen::Matrix3Xd x;
  m.positions(0.4, Vec::Zero(n), x);
  EXPECT_DOUBLE_EQ(x(0, 0), 0.05 * 0.4);
  EXPECT_DOUBLE_EQ(x(2, 0), -0.02 * 0.4);
  Eigen::Matrix3Xd U, Vn;
  m.nodal_motion(0.4, Vec::Zero(n), Vec::Zero(n), &U, &Vn);
  EXPECT_DOUBLE_EQ(Vn(0, 0), 0.05);
  EXPECT_DOUBLE_EQ(Vn(2, 0), -0.02);
}

TEST(PrescribedMotion, MassDampingCouplesTheFreeNodesToTheSupportsVelocity) {
  // At t = 0 the moving corner is at its reference position with velocity (0.05, 0, −0.02) and
  // everything else at rest: the only force on the free nodes of the triangle is η M_fp v_p, with
  // the consistent triangle mass m_NM = ρ h A / 12 (N ≠ M); the cable's mass is lumped (none).
  Scene s = moving_corner_scene();
  s.damping.lambda = 0;
  s.air.density = 0;
  s.cables[0].cut_length = (s.nodes[3] - s.nodes[0]).norm();  // unstretched
  const StructuralModel m(std::move(s));
  const int n = m.n_dofs();
  const Vec z = Vec::Zero(n);
  Vec r(n);
  ASSERT_EQ(m.residual(0.0, z, z, z, r), Status::Ok);
  const double m_off = 800 * 1e-4 * 0.5 / 12;
  for (int N : {1, 2})
    for (int i = 0; i < 3; ++i) {
      const int d = m.dofs().dof(N, i);
      if (d < 0) continue;
      const double expected = i == 0 ? 7.0 * m_off * 0.05 : (i == 2 ? 7.0 * m_off * -0.02 : 0.0);
      EXPECT_NEAR(r[d], expected, 1e-15) << "node " << N << " "
                                         << "xyz"[i];
    }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(r[m.dofs().dof(3, i)], 0.0);
  // The energy parts report the support's displacement and the elements' force on it.
  EnergyParts e;
  m.energy_parts(0.5, z, z, e);
  ASSERT_EQ(e.support_displacement.size(), 2);
  EXPECT_DOUBLE_EQ(e.support_displacement[0], 0.025);
  EXPECT_DOUBLE_EQ(e.support_displacement[1], -0.01);
  EXPECT_TRUE(e.support_force.allFinite());
  EXPECT_GT(e.support_force.norm(), 0.0);  // the moved corner strains the triangle
}

TEST(PrescribedMotion, TheStaticResidualHasTheSupportsAtRest) {
  // r(t, u, 0, 0) of a static solve: a moving support's velocity must not add drag or damping
  // forces. The same scene with the support held at the same displacement (a constant schedule)
  // gives the same static residual and Jacobian.
  Scene moving = moving_corner_scene();
  Scene held = moving_corner_scene();
  const double t = 0.4;
  held.schedules.push_back(TimeFunction(t));  // ψ = 0.4 for all t: the same u_p, no velocity
  for (auto& p : held.prescribed) p.schedule = 1;
  const StructuralModel a(std::move(moving)), b(std::move(held));
  const int n = a.n_dofs();
  const Vec u = 0.01 * Vec::LinSpaced(n, -1, 1);
  Vec ga(n), gb(n);
  PatternMatrix Ja(a.pattern()), Jb(b.pattern());
  JacobianCoeffs c;
  c.c_a = 3.0;
  ASSERT_EQ(a.static_residual(t, 0.7, u, c, ga, &Ja), Status::Ok);
  ASSERT_EQ(b.static_residual(t, 0.7, u, c, gb, &Jb), Status::Ok);
  EXPECT_LE((ga - gb).cwiseAbs().maxCoeff(), 1e-12 * (1 + gb.cwiseAbs().maxCoeff()));
  EXPECT_LE((Ja.to_dense() - Jb.to_dense()).cwiseAbs().maxCoeff(),
            1e-9 * (1 + Jb.to_dense().cwiseAbs().maxCoeff()));
  // ... while the dynamic residual does feel the support's velocity (drag, η M_fp v_p).
  const Vec z = Vec::Zero(n);
  Vec ra(n), rb(n);
  ASSERT_EQ(a.residual(t, u, z, z, ra), Status::Ok);
  ASSERT_EQ(b.residual(t, u, z, z, rb), Status::Ok);
  EXPECT_GT((ra - rb).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(PrescribedMotion, BadInputNamesWhereItIs) {
  const fs::path dir = fresh_dir("para_test_prescribed_bad");
  auto run = [&](const std::string& fixed) {
    std::ofstream(dir / "s.json") << R"({"nodes": [[0, 0, 0], [1, 0, 0]],
  "cable_properties": {"c": {"EA": 100, "linear_density": 0.1}},
  "cables": [{"nodes": [0, 1], "property": "c", "cut_length": "distance"}],
  "fixed": )" << fixed << R"(, "time": {"t_end": 1, "dt": 0.1}})";
    return run_parabench({"--scene", (dir / "s.json").string(), "--quiet"});
  };
  const Result off = run(R"([{"node": 0, "components": "yz", "displacement": [0.1, 0, 0]}])");
  EXPECT_EQ(off.code, 2);
  EXPECT_TRUE(contains(off.err, "fixed[0].displacement")) << off.err;
  EXPECT_TRUE(contains(off.err, "component x")) << off.err;
  const Result lone = run(R"([{"node": 0, "schedule": "ramp"}])");
  EXPECT_EQ(lone.code, 2);
  EXPECT_TRUE(contains(lone.err, "fixed[0].schedule")) << lone.err;
  const Result twice = run(R"([{"node": 0, "displacement": [0.1, 0, 0]}, {"node": 0, "components": "x"}])");
  EXPECT_EQ(twice.code, 2);
  EXPECT_TRUE(contains(twice.err, "fixed[1]")) << twice.err;
  EXPECT_TRUE(contains(twice.err, "node 0 x")) << twice.err;
  const Result late = run(R"([{"node": 0}, {"node": 0, "components": "x", "displacement": [0.1, 0, 0]}])");
  EXPECT_EQ(late.code, 2);
  EXPECT_TRUE(contains(late.err, "fixed[1]")) << late.err;
  const Result nan = run(R"([{"node": 0, "displacement": [0.1, "a", 0]}])");
  EXPECT_EQ(nan.code, 2);
  EXPECT_TRUE(contains(nan.err, "fixed[0].displacement")) << nan.err;
  // Built in code: a prescribed motion of a free component is refused by the model.
  Scene s = moving_corner_scene();
  s.prescribed.push_back({3, 1, 0.1, -1});
  try {
    StructuralModel bad(std::move(s));
    ADD_FAILURE() << "accepted a prescribed motion of a free component";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "node 3 y is free")) << e.what();
  }
}

}  // namespace
}  // namespace para
