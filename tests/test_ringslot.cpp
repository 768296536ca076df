// Problem 'ringslot' (docs/problems.md C): the folded bundle is strain-free and has the cone geometry
// of the fold, the cut pattern has the stated dimensions and masses, the pressure follows its
// reference flight, and the smoke run opens the canopy, loads the lines (upper ones first) and
// keeps the energy ledger balanced. Expected values are computed here from the dimensions of
// docs/problems.md, not taken from the generator.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "para/fe/structural_model.hpp"
#include "para/run.hpp"
#include "problem_registry.hpp"
#include "register.hpp"  // integrators()

namespace para {
namespace {

using std::numbers::pi;

// docs/problems.md C and the common material.
constexpr double kR = 1.5, kVentRadius = 0.15, kLine = 3.0, kRiser = 1.0, kPayload = 20.0, kSpeed = 30.0;
constexpr int kGores = 28, kRings = 7;
constexpr double kEA = 0.207e9 * 9.29e-6, kRhoA = 309.3 * 9.29e-6, kRhoH = 309.3 * 3.048e-5;

struct Case {
  explicit Case(const ParamSet& params = {}) : problem(problems().make("ringslot", params)) {
    auto m = problem->make_model();
    model.reset(dynamic_cast<StructuralModel*>(m.release()));
    s0 = problem->initial_state(*model);
    model->positions(s0.t, s0.u, x0);
    for (const Probe& p : problem->probes()) probe[p.name] = p.node;
    const Scene& sc = model->scene();
    for (const auto& e : sc.membranes) canopy.insert(e.nodes.begin(), e.nodes.end());
    // Suspension lines: chains of "line" cables from a canopy node to the confluence.
    std::map<int, std::vector<int>> at;  // node → line cables
    for (int k = 0; k < static_cast<int>(sc.cables.size()); ++k)
      if (name(k) == "line")
        for (int n : sc.cables[k].nodes) at[n].push_back(k);
    for (const auto& [n, ks] : at) {
      if (!canopy.count(n)) continue;
      for (int k : ks) {
        std::vector<int> chain{k};
        int cur = other(k, n), c = k;
        while (at[cur].size() == 2) {
          c = at[cur][0] == c ? at[cur][1] : at[cur][0];
          chain.push_back(c);
          cur = other(c, cur);
        }
        lines.push_back({n, cur, chain});
      }
    }
    // The flat centre: the mean of the skirt seams' cut-pattern positions; flat radii from it.
    Yc = Vec3::Zero();
    for (const auto& l : lines) Yc += sc.nodes[l.skirt] / static_cast<double>(lines.size());
    // The apex O of the fold: seam 0's generator (vent node → skirt node) extended to radius 0.
    const int S = lines.front().skirt;
    for (int n : canopy)
      if (std::abs(flat_radius(n) - kVentRadius) < 1e-9 &&
          (sc.nodes[n] - Yc).normalized().dot((sc.nodes[S] - Yc).normalized()) > 1 - 1e-12)
        apex = x0.col(S) + (x0.col(n) - x0.col(S)) * kR / (kR - kVentRadius);
    axis = (apex - x0.col(lines.front().confluence)).normalized();
  }
  double flat_radius(int n) const { return (model->scene().nodes[n] - Yc).norm(); }
  /// Distance of x from the bundle axis (confluence → apex) at t = 0.
  double off_axis(const Vec3& x) const {
    const Vec3 d = x - apex;
    return (d - d.dot(axis) * axis).norm();
  }
  std::string name(int cable) const {
    const Scene& sc = model->scene();
    return sc.cable_properties[sc.cables[cable].property].name;
  }
  int other(int cable, int node) const {
    const auto& c = model->scene().cables[cable];
    return c.nodes[0] == node ? c.nodes[1] : c.nodes[0];
  }
  struct Line {
    int skirt, confluence;
    std::vector<int> cables;
  };
  std::unique_ptr<Problem> problem;
  std::unique_ptr<StructuralModel> model;
  State s0;
  Eigen::Matrix3Xd x0;
  std::map<std::string, int> probe;
  std::set<int> canopy;
  std::vector<Line> lines;
  Vec3 Yc, apex = Vec3::Constant(NAN), axis;
};

/// True cable tension from positions: T = EA ε l/L0, ε = (l² − L0²)/(2 L0²), if l > L0.
double tension(const Eigen::Matrix3Xd& x, const CableElement& c, double EA) {
  const double l = (x.col(c.nodes[1]) - x.col(c.nodes[0])).norm(), L0 = c.cut_length;
  return l > L0 ? EA * (l * l - L0 * L0) / (2 * L0 * L0) * l / L0 : 0.0;
}

/// Projected diameter: twice the largest distance of a canopy node from the line through the
/// confluence and the centroid of the canopy nodes.
double projected_diameter(const Case& s, const Eigen::Matrix3Xd& x) {
  Vec3 g = Vec3::Zero();
  for (int n : s.canopy) g += x.col(n) / static_cast<double>(s.canopy.size());
  const Vec3 c = x.col(s.lines.front().confluence), e = (g - c).normalized();
  double r = 0;
  for (int n : s.canopy) {
    const Vec3 d = x.col(n) - c;
    r = std::max(r, (d - d.dot(e) * e).norm());
  }
  return 2 * r;
}

/// Area of a regular N-gon annulus between radii a and b.
double polygon_annulus(int N, double a, double b) {
  return 0.5 * N * std::sin(2 * pi / N) * (b * b - a * a);
}

class RingSlotMesh : public ::testing::TestWithParam<bool> {};

TEST_P(RingSlotMesh, FoldedBundleIsStrainFree) {
  const Case s(ParamSet{{"smoke", GetParam() ? "true" : "false"}});
  EXPECT_LT(s.model->max_green_strain(s.s0.t, s.s0.u), 1e-3);
  // Stronger and independent of the strain measure: the fold keeps every distance between the
  // nodes of each membrane element (it is a rigid motion of each half gore), every canopy tape
  // and vent line is at its cut length, and so is every line and riser element (straight).
  const Scene& sc = s.model->scene();
  double worst = 0;
  for (const auto& e : sc.membranes)
    for (std::size_t i = 0; i < e.nodes.size(); ++i)
      for (std::size_t j = 0; j < i; ++j) {
        const double l = (s.x0.col(e.nodes[i]) - s.x0.col(e.nodes[j])).norm();
        const double L = (sc.nodes[e.nodes[i]] - sc.nodes[e.nodes[j]]).norm();
        worst = std::max(worst, std::abs(l - L));
      }
  EXPECT_LT(worst, 1e-12);
  for (const auto& c : sc.cables)
    EXPECT_NEAR((s.x0.col(c.nodes[1]) - s.x0.col(c.nodes[0])).norm(), c.cut_length, 1e-12);
  // Slender: the whole bundle lies within 0.3 m of its axis (the flat canopy spans 1.5 m).
  for (int n : s.canopy) EXPECT_LT(s.off_axis(s.x0.col(n)), 0.3);
}

TEST_P(RingSlotMesh, FoldGeometryIsTheTwoCones) {
  const Case s(ParamSet{{"smoke", GetParam() ? "true" : "false"}});
  const Scene& sc = s.model->scene();
  ASSERT_EQ(s.lines.size(), std::size_t{kGores});
  ASSERT_TRUE(s.apex.allFinite());
  // Every canopy node lies on a generator through the apex, at its flat radius.
  for (int n : s.canopy) EXPECT_NEAR((s.x0.col(n) - s.apex).norm(), s.flat_radius(n), 1e-12);
  // Flat polar angle about the pattern's normal.
  const Vec3 e1 = (sc.nodes[s.lines[0].skirt] - s.Yc).normalized();
  const Vec3 e2 = e1.cross((sc.nodes[s.lines[1].skirt] - s.Yc).normalized()).normalized().cross(e1);
  auto angle = [&](int n) {
    const Vec3 d = sc.nodes[n] - s.Yc;
    return std::atan2(d.dot(e2), d.dot(e1));
  };
  const double seam_radius = s.off_axis(s.x0.col(s.lines[0].skirt));
  double centre_radius = -1;
  int seams = 0, centrelines = 0;
  for (int n : s.canopy) {
    if (std::abs(s.flat_radius(n) - kR) > 1e-9) continue;  // the skirt row
    const double k = angle(n) / (pi / kGores);             // in half-gore angles
    if (std::abs(k - std::round(k)) > 1e-9) continue;
    // The neighbouring generator (flat angle + π/28), seen from the apex: the half-gore angle.
    for (int q : s.canopy) {
      if (std::abs(s.flat_radius(q) - kR) > 1e-9) continue;
      if (std::abs(std::remainder(angle(q) - angle(n) - pi / kGores, 2 * pi)) > 1e-9) continue;
      const double a =
          std::acos((s.x0.col(n) - s.apex).normalized().dot((s.x0.col(q) - s.apex).normalized()));
      EXPECT_NEAR(a, pi / kGores, 1e-9);
    }
    if (std::lround(k) % 2 == 0) {
      ++seams;
      EXPECT_NEAR(s.off_axis(s.x0.col(n)), seam_radius, 1e-12);
    } else {
      ++centrelines;
      if (centre_radius < 0) centre_radius = s.off_axis(s.x0.col(n));
      EXPECT_NEAR(s.off_axis(s.x0.col(n)), centre_radius, 1e-12);
    }
  }
  EXPECT_EQ(seams, kGores);
  EXPECT_EQ(centrelines, kGores);
  EXPECT_GT(centre_radius, 0.0);
  EXPECT_LT(centre_radius, 0.5 * seam_radius);  // the centrelines on the narrower cone
  // The bundle along the flight path behind the confluence, the lines straight at line stretch,
  // the payload a riser length below the confluence.
  const Vec3 c = s.x0.col(s.lines[0].confluence), P = s.x0.col(s.probe.at("payload"));
  EXPECT_NEAR(
      (s.apex - c).norm(),
      std::sqrt(kR * kR - seam_radius * seam_radius) + std::sqrt(kLine * kLine - seam_radius * seam_radius),
      1e-12);
  EXPECT_NEAR(s.axis.x(), 1.0, 1e-15);
  EXPECT_NEAR((c - P).norm(), kRiser, 1e-12);
  EXPECT_NEAR((c - P).normalized().z(), 1.0, 1e-15);
  // Node A: the vent band node on the top seam (the seam whose skirt end is highest).
  const int A = s.probe.at("node_A");
  EXPECT_NEAR(s.flat_radius(A), kVentRadius, 1e-12);
  int top = s.lines[0].skirt;
  for (const auto& l : s.lines)
    if (s.x0(2, l.skirt) > s.x0(2, top)) top = l.skirt;
  EXPECT_NEAR((sc.nodes[A] - s.Yc).normalized().dot((sc.nodes[top] - s.Yc).normalized()), 1.0, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(DefaultAndSmoke, RingSlotMesh, ::testing::Values(false, true));

TEST(RingSlot, CutPatternDimensionsAndMasses) {
  const Case s;
  const Scene& sc = s.model->scene();
  const int N = kGores * 4;                                             // 4 elements around each gore
  const double w = (kR - kVentRadius) / (kRings + (kRings - 1) / 4.0);  // ring = 4 slots
  EXPECT_EQ(sc.membranes.size(), std::size_t(kRings * 2 * N));          // 2 across each ring
  // Fabric area: 7 polygonal annuli.
  double area = 0, expected_area = 0, hoops = 0;
  for (const auto& e : sc.membranes) {
    const Vec3 &a = sc.nodes[e.nodes[0]], &b = sc.nodes[e.nodes[1]], &c = sc.nodes[e.nodes[2]],
               &d = sc.nodes[e.nodes[3]];
    area += 0.5 * (c - a).cross(d - b).norm();
  }
  for (int j = 0; j < kRings; ++j) {
    const double a = kVentRadius + j * 1.25 * w, b = a + w;
    expected_area += polygon_annulus(N, a, b);
    hoops += N * 2 * (a + b) * std::sin(pi / N);  // tapes along both ring edges
  }
  EXPECT_NEAR(area, expected_area, 1e-9);
  // … and the circle of D0 = 3 m less the vent and the six slots, within the polygons' deficit.
  double slots = 0;
  for (int j = 1; j < kRings; ++j) {
    const double outer = kVentRadius + j * 1.25 * w, inner = outer - 0.25 * w;
    slots += pi * (outer * outer - inner * inner);
  }
  EXPECT_NEAR(area, pi * (kR * kR - kVentRadius * kVentRadius) - slots, 0.005);
  // Lines: 28 of 3.0 m from the skirt seams to one confluence, the riser of 28 lines' stiffness.
  ASSERT_EQ(s.lines.size(), std::size_t{kGores});
  for (const auto& l : s.lines) {
    double L = 0;
    for (int k : l.cables) L += sc.cables[k].cut_length;
    EXPECT_NEAR(L, kLine, 1e-12);
    EXPECT_GE(l.cables.size(), 3u);  // several elements per line
    EXPECT_EQ(l.confluence, s.lines.front().confluence);
    EXPECT_NEAR(sc.cable_properties[sc.cables[l.cables[0]].property].axial_stiffness, kEA, 1e-9);
  }
  double riser = 0;
  for (int k = 0; k < static_cast<int>(sc.cables.size()); ++k)
    if (s.name(k) == "riser") {
      riser += sc.cables[k].cut_length;
      EXPECT_NEAR(sc.cable_properties[sc.cables[k].property].axial_stiffness, kGores * kEA, 1e-6);
    }
  EXPECT_NEAR(riser, kRiser, 1e-12);
  // Mass: fabric, radials (vent to skirt, across the slots), 14 hoops, lines, riser (28 A),
  // payload.
  const double cable_length = kGores * (kR - kVentRadius) + hoops + kGores * kLine;
  const double mass = kPayload + kRhoH * expected_area + kRhoA * (cable_length + kGores * kRiser);
  EXPECT_NEAR(s.model->total_mass(), mass, 1e-9 * mass);
  ASSERT_EQ(sc.point_masses.size(), 1u);
  EXPECT_EQ(sc.point_masses[0].node, s.probe.at("payload"));
  EXPECT_DOUBLE_EQ(sc.point_masses[0].mass, kPayload);
  // The cut pattern's normals (the pressure direction) point away from the payload, and every
  // node starts at 30 m/s along −x.
  for (const auto& e : sc.membranes) {
    const Vec3 n =
        (sc.nodes[e.nodes[1]] - sc.nodes[e.nodes[0]]).cross(sc.nodes[e.nodes[3]] - sc.nodes[e.nodes[0]]);
    EXPECT_GT(n.x(), 0.0);
  }
  Eigen::Matrix3Xd v;
  s.model->dofs().scatter(s.s0.v, v);
  EXPECT_NEAR((v.colwise() - Vec3(-kSpeed, 0, 0)).cwiseAbs().maxCoeff(), 0.0, 1e-15);
}

TEST(RingSlot, PressureFollowsTheReferenceFlight) {
  const Case s;
  ASSERT_EQ(s.model->scene().pressure_groups.size(), 1u);
  const PressureGroup& g = s.model->scene().pressure_groups[0];
  EXPECT_EQ(g.membranes.size(), s.model->scene().membranes.size());  // all membrane elements
  auto p = [&](double t) { return g.pressure * g.factor(t); };
  const ParamSet d = s.problem->describe();
  const double cp = std::stod(d.at("pressure_coefficient")), CD = std::stod(d.at("drag_coefficient"));
  const double S0 = pi * kR * kR, rho = 1.222;
  EXPECT_EQ(p(0.0), 0.0);
  EXPECT_LE(p(0.3), cp * 0.5 * rho * kSpeed * kSpeed);
  // By t_end the reference has reached its terminal speed: c_p q = c_p m g/(C_D0 S0).
  EXPECT_NEAR(p(s.problem->time_span().t_end), cp * s.model->total_mass() * 9.81 / (CD * S0), 1e-3 * p(8.0));
}

/// Records what the smoke run asserts: finiteness, the projected diameter, each line's tension
/// while the lines take up the load (up to the first output at which their total reaches the
/// payload's weight), the energy error.
class SmokeRecorder final : public RunObserver {
 public:
  explicit SmokeRecorder(const Case& s) : s_(s), impulse_(s.lines.size(), 0.0) {}
  void output(const State& st, const StepResult&, const StepStats&, const EnergyLedger& e) override {
    finite = finite && st.u.allFinite() && st.v.allFinite();
    Eigen::Matrix3Xd x;
    s_.model->positions(st.t, st.u, x);
    diameter.push_back(projected_diameter(s_, x));
    const Scene& sc = s_.model->scene();
    std::vector<double> T(s_.lines.size(), 0.0);
    double total = 0;
    for (std::size_t i = 0; i < s_.lines.size(); ++i) {
      for (int k : s_.lines[i].cables) T[i] = std::max(T[i], tension(x, sc.cables[k], kEA));
      total += T[i];
    }
    // ∫ T_i dt (rectangle rule at the outputs) until the lines carry the payload's weight.
    if (loaded_at < 0) {
      for (std::size_t i = 0; i < T.size(); ++i) impulse_[i] += T[i] * (st.t - t_prev_);
      if (total >= kPayload * 9.81) loaded_at = st.t;
    }
    t_prev_ = st.t;
    max_total_tension = std::max(max_total_tension, total);
    energy_error = std::max(energy_error, e.energy_error());
  }
  const std::vector<double>& impulse() const { return impulse_; }
  bool finite = true;
  std::vector<double> diameter;
  double max_total_tension = 0, energy_error = 0, loaded_at = -1;

 private:
  const Case& s_;
  std::vector<double> impulse_;
  double t_prev_ = 0;
};

TEST(RingSlot, SmokeRunOpensTheCanopyAndLoadsTheLinesUpperFirst) {
  const Case s(ParamSet{{"smoke", "true"}});
  const IntegratorChoice ic = s.problem->default_integrator();
  auto integ = integrators().make(ic.name, ic.params);
  State st = s.s0;
  ASSERT_EQ(integ->init(*s.model, st), Status::Ok);
  const TimeSpan span = s.problem->time_span();
  RunControl c;
  c.t_end = span.t_end;
  c.dt = span.dt;
  c.output_every = 0.002;  // to time the first loading of each line
  SmokeRecorder rec(s);
  const RunSummary sum = run(*s.model, *integ, st, c, &rec);
  ASSERT_EQ(sum.status, Status::Ok) << sum.reason;
  EXPECT_NEAR(sum.t_final, span.t_end, 1e-12);
  EXPECT_TRUE(rec.finite);
  // Opening: the projected diameter at least doubles from the bundle's.
  EXPECT_GT(rec.diameter.back(), 2 * rec.diameter.front());
  // The lines take up the payload's weight during the run.
  ASSERT_GT(rec.loaded_at, 0.0);
  EXPECT_GT(rec.max_total_tension, kPayload * 9.81);
  // The upper lines (skirt end above the bundle axis at t = 0) load first: until the lines carry
  // the payload's weight, the upper ones carry more, on average, than the lower ones (measured:
  // 1.28 times; 1.29 with the payload's drag off, so not the payload's drag: the only drag that
  // breaks the bundle's symmetry is the riser's, across the flow below the confluence).
  double upper = 0, lower = 0;
  int nu = 0, nl = 0;
  const double z_axis = s.apex.z();
  for (std::size_t i = 0; i < s.lines.size(); ++i) {
    const double z = s.x0(2, s.lines[i].skirt) - z_axis;
    if (z > 1e-9) upper += rec.impulse()[i], ++nu;
    if (z < -1e-9) lower += rec.impulse()[i], ++nl;
  }
  ASSERT_GT(nu, 0);
  ASSERT_GT(nl, 0);
  EXPECT_GT(upper / nu, 1.1 * (lower / nl))
      << "upper " << upper / nu << " N s, lower " << lower / nl << " N s by " << rec.loaded_at << " s";
  // The energy ledger balances: Newmark γ = 0.6 dissipates numerically (balance < 0); within 2 %
  // of the largest energy term.
  EXPECT_LT(rec.energy_error, 0.02);
  EXPECT_LT(sum.max_energy_error, 0.02);
}

TEST(RingSlot, ParametersAreCheckedNotClamped) {
  for (const ParamSet& bad :
       std::vector<ParamSet>{{{"mesh_size", "0.005"}},
                             {{"mesh_size", "0.6"}},
                             {{"payload_mass", "0"}},
                             {{"speed", "-1"}},
                             {{"fold_ratio", "1"}},
                             {{"eta", "-0.1"}},
                             {{"eta_hold", "-1"}},
                             {{"eta_ramp", "0"}},
                             {{"line_length", "0.1"}},  // shorter than the bundle radius
                             {{"line_segments", "0"}},
                             {{"smoke", "maybe"}},
                             {{"no_such_parameter", "1"}}})
    EXPECT_THROW(problems().make("ringslot", bad), InputError) << bad.begin()->first;
  // Smoke: mesh 1 × 2, a quarter second; a given mesh size wins.
  const auto smoke = problems().make("ringslot", {{"smoke", "true"}})->describe();
  EXPECT_EQ(smoke.at("elements_across_ring"), "1");
  EXPECT_EQ(smoke.at("elements_around_gore"), "2");
  EXPECT_EQ(smoke.at("t_end"), "0.25");
  const auto fine = problems().make("ringslot", {{"smoke", "true"}, {"mesh_size", "0.04"}})->describe();
  EXPECT_EQ(fine.at("elements_across_ring"), "4");
  EXPECT_EQ(fine.at("elements_around_gore"), "8");
  const auto d = problems().make("ringslot", {})->describe();
  for (const char* k :
       {"mesh_size", "smoke", "eta", "eta_hold", "eta_ramp", "lambda", "payload_mass", "payload_drag_area",
        "speed", "pressure_coefficient", "fill_time", "line_length", "riser_length", "vent_diameter"})
    EXPECT_TRUE(d.count(k)) << k;
}

TEST(RingSlot, MassDampingIsHeldThenRampedToZero) {
  // Default: 0.05 1/s held to 3 s, linearly to 0 at 4 s (docs/problems.md).
  const Case standard(ParamSet{{"smoke", "true"}});
  const auto& eta = standard.model->scene().damping.eta;
  EXPECT_DOUBLE_EQ(eta(0.0), 0.05);
  EXPECT_DOUBLE_EQ(eta(3.0), 0.05);
  EXPECT_NEAR(eta(3.25), 0.0375, 1e-15);
  EXPECT_DOUBLE_EQ(eta(4.0), 0.0);
  EXPECT_DOUBLE_EQ(eta(10.0), 0.0);
  // Given: 2 1/s held 0.01 s, ramped over 0.02 s; without a hold the ramp starts at t = 0.
  const Case given(ParamSet{{"smoke", "true"}, {"eta", "2"}, {"eta_hold", "0.01"}, {"eta_ramp", "0.02"}});
  EXPECT_DOUBLE_EQ(given.model->scene().damping.eta(0.01), 2.0);
  EXPECT_NEAR(given.model->scene().damping.eta(0.02), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(given.model->scene().damping.eta(0.03), 0.0);
  const Case no_hold(ParamSet{{"smoke", "true"}, {"eta_hold", "0"}, {"eta_ramp", "0.5"}});
  EXPECT_NEAR(no_hold.model->scene().damping.eta(0.25), 0.025, 1e-15);
  EXPECT_DOUBLE_EQ(no_hold.model->scene().damping.eta(0.5), 0.0);
}

}  // namespace
}  // namespace para
