// Problem 'parafoil' (docs/problems.md B): the cut pattern is strain-free, its dimensions are those of
// docs/problems.md, and the smoke variant inflates, loads its lines and keeps its energy ledger.
#include <gtest/gtest.h>

#include <cmath>

#include "para/fe/structural_model.hpp"
#include "para/run.hpp"
#include "problem_registry.hpp"
#include "register.hpp"  // integrators()

namespace para {
namespace {

struct Built {
  std::unique_ptr<Problem> problem;
  std::unique_ptr<Model> model;
  const StructuralModel& sm() const { return dynamic_cast<const StructuralModel&>(*model); }
};

Built make(const ParamSet& p) {
  Built b;
  b.problem = problems().make("parafoil", p);
  b.model = b.problem->make_model();
  return b;
}

int probe(const Problem& p, const std::string& name) {
  for (const auto& q : p.probes())
    if (q.name == name) return q.node;
  ADD_FAILURE() << "no probe " << name;
  return -1;
}

/// Upper-surface arc length of NACA 2415 (vertical thickness offset, closed trailing edge) for a 2 m
/// chord, integrated here independently of the generator.
double naca2415_upper_arc() {
  auto z = [](double x) {
    const double m = 0.02, p = 0.4, t = 0.15;
    const double yc =
        x < p ? m / (p * p) * (2 * p * x - x * x) : m / ((1 - p) * (1 - p)) * (1 - 2 * p + 2 * p * x - x * x);
    const double yt =
        5 * t *
        (0.2969 * std::sqrt(x) - 0.126 * x - 0.3516 * x * x + 0.2843 * x * x * x - 0.1036 * std::pow(x, 4));
    return 2.0 * (yc + yt);
  };
  double s = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    // x = ξ² spacing resolves the √ξ nose.
    const double a = std::pow(double(k) / n, 2), b = std::pow(double(k + 1) / n, 2);
    s += std::hypot(2.0 * (b - a), z(b) - z(a));
  }
  return s;
}

double tension(const StructuralModel& m, const Eigen::Matrix3Xd& x, const Vec& L0, int k) {
  const auto& c = m.scene().cables[k];
  const double l = (x.col(c.nodes[1]) - x.col(c.nodes[0])).norm(), L = L0[k];
  if (l <= L) return 0;
  const double EA = m.scene().cable_properties[c.property].axial_stiffness;
  return EA * (l * l - L * L) / (2 * L * L) * l / L;  // T = EA ε l/L0
}

TEST(Parafoil, CutPatternIsStrainFreeAndLinesSlack) {
  for (const ParamSet& p : {ParamSet{}, ParamSet{{"smoke", "true"}}, ParamSet{{"mesh_size", "0.1"}}}) {
    const Built b = make(p);
    const State s = b.problem->initial_state(*b.model);
    EXPECT_LT(b.sm().max_green_strain(s.t, s.u), 1e-3) << (p.empty() ? "default" : p.begin()->first);
    EXPECT_EQ(s.u.norm(), 0.0);
    // No cable is stretched at the start; every suspension and brake line is strictly slack.
    Eigen::Matrix3Xd x;
    b.sm().positions(s.t, s.u, x);
    Vec L0;
    b.sm().cut_lengths(0.0, L0);
    const int payload = probe(*b.problem, "payload");
    int conf = -1;
    for (const auto& c : b.sm().scene().cables)
      if (c.nodes[1] == payload) conf = c.nodes[0];
    ASSERT_GE(conf, 0);
    for (Eigen::Index k = 0; k < L0.size(); ++k) {
      const auto& c = b.sm().scene().cables[static_cast<std::size_t>(k)];
      const double l = (x.col(c.nodes[1]) - x.col(c.nodes[0])).norm();
      EXPECT_LE(l, L0[k] * (1 + 1e-12)) << "cable " << k;
      if (c.nodes[1] == conf) {
        EXPECT_LT(l, L0[k]) << "line element at the confluence " << k;
      }
    }
  }
}

TEST(Parafoil, GeometryMatchesTheDimensions) {
  const Built b = make({{"mesh_size", "0.1"}});  // the 0.1 m mesh first planned (docs/problems.md B)
  const auto& sc = b.sm().scene();
  // Top skin: upper-surface arc × half span (the polygon of the stations is a little shorter).
  double top = 0, wing_z_min = 1e9, wing_x_max = -1e9, span = 0;
  for (const auto& g : sc.pressure_groups) {
    if (g.name.rfind("top_", 0) != 0) continue;
    for (int e : g.membranes) {
      const auto& n = sc.membranes[e].nodes;
      const Vec3 a = sc.nodes[n[0]], bb = sc.nodes[n[1]], c = sc.nodes[n[2]], d = sc.nodes[n[3]];
      top += 0.5 * (c - a).cross(d - bb).norm();
      for (int i : n) {
        wing_x_max = std::max(wing_x_max, sc.nodes[i].x());
        wing_z_min = std::min(wing_z_min, sc.nodes[i].z());
        span = std::max(span, sc.nodes[i].y());
      }
    }
  }
  EXPECT_NEAR(span, 3.6, 1e-12);
  EXPECT_NEAR(top, naca2415_upper_arc() * 3.6, 0.01 * top);
  // Node A: the leading edge on the symmetry plane, the most forward wing point, u_y fixed.
  const int a = probe(*b.problem, "node_A");
  EXPECT_NEAR(sc.nodes[a].norm(), 0.0, 1e-12);
  EXPECT_NEAR(wing_x_max, 0.0, 1e-12);
  EXPECT_EQ(b.sm().dofs().dof(a, 1), -1);
  for (std::size_t n = 0; n < sc.nodes.size(); ++n)
    if (sc.nodes[n].y() == 0.0) {
      EXPECT_EQ(b.sm().dofs().dof(static_cast<int>(n), 1), -1) << n;
    }
  // Lines: 4 rows × 7 ribs + 6 brakes meet at the confluence, plus the riser to the payload.
  const int payload = probe(*b.problem, "payload");
  int conf = -1;
  for (const auto& c : sc.cables)
    if (c.nodes[1] == payload) conf = c.nodes[0];
  int at_conf = 0;
  for (const auto& c : sc.cables) at_conf += c.nodes[1] == conf;
  EXPECT_EQ(at_conf, 34);
  EXPECT_NEAR(sc.nodes[payload].y(), 0.0, 0.0);
  EXPECT_LT(sc.nodes[payload].z(), sc.nodes[conf].z());
  // Masses: 40 kg payload; fabric ≈ 16 m² × ρh = 0.15 kg, lines ≈ 34 × 5 m × ρA ≈ 0.5 kg.
  double payload_mass = 0;
  for (const auto& pm : sc.point_masses) payload_mass += pm.node == payload ? pm.mass : 0;
  EXPECT_EQ(payload_mass, 40.0);
  EXPECT_GT(b.sm().total_mass(), 40.4);
  EXPECT_LT(b.sm().total_mass(), 41.5);
  // Confluence below the flat wing: the tip rib's lines (3.6 m out) are about the tightest, so it
  // starts roughly √(5² − 3.6²) ≈ 3.5 m down, less the start rigging's offsets (measured 2.97 m with
  // start_arm 0.3 m, 3.0–3.5 m with 0).
  EXPECT_GT(-sc.nodes[conf].z(), 2.5);
  EXPECT_LT(-sc.nodes[conf].z(), 5.0);
  EXPECT_LT(wing_z_min, 0.0);
}

/// Records what the smoke test checks at every output.
class Watch final : public RunObserver {
 public:
  Watch(const StructuralModel& m, int tip_le, int centre_le) : m_(m), tip_(tip_le), centre_(centre_le) {}
  void output(const State& s, const StepResult&, const StepStats&, const EnergyLedger& e) override {
    finite = finite && s.u.allFinite() && s.v.allFinite();
    Eigen::Matrix3Xd x;
    m_.positions(s.t, s.u, x);
    if (first) arc0 = x(2, centre_) - x(2, tip_), first = false;
    arc = x(2, centre_) - x(2, tip_);
    Vec L0;
    m_.cut_lengths(s.t, L0);
    taut = 0, max_tension = 0;
    for (Eigen::Index k = 0; k < L0.size(); ++k) {
      const auto& c = m_.scene().cables[static_cast<std::size_t>(k)];
      if (m_.scene().cable_properties[c.property].name.find("line") == std::string::npos) continue;
      const double T = tension(m_, x, L0, static_cast<int>(k));
      taut += T > 0;
      max_tension = std::max(max_tension, T);
    }
    energy_error = e.energy_error();
    // Signed balance relative to the ledger's scale (the largest term): > 0 is energy the
    // integrator created, < 0 energy it removed (Newmark γ > ½ dissipates by design).
    if (energy_error > 0) {
      relative_balance = e.balance() / (std::abs(e.balance()) / energy_error);
      max_gain = std::max(max_gain, relative_balance);
    }
    t = s.t;
  }
  bool finite = true, first = true;
  double arc0 = 0, arc = 0, max_tension = 0, energy_error = 0, relative_balance = 0, max_gain = 0, t = 0;
  int taut = 0;

 private:
  const StructuralModel& m_;
  int tip_, centre_;
};

TEST(Parafoil, SmokeRunInflatesAndLoadsTheLines) {
  const Built b = make({{"smoke", "true"}});
  const auto& sc = b.sm().scene();
  const int centre = probe(*b.problem, "node_A");
  int tip = -1;
  for (std::size_t n = 0; n < sc.nodes.size(); ++n)
    if (sc.nodes[n].x() == 0.0 && std::abs(sc.nodes[n].y() - 3.6) < 1e-12 && sc.nodes[n].z() == 0.0)
      tip = static_cast<int>(n);
  ASSERT_GE(tip, 0);
  State s = b.problem->initial_state(*b.model);
  const IntegratorChoice ic = b.problem->default_integrator();
  auto integ = integrators().make(ic.name, ic.params);
  ASSERT_EQ(integ->init(*b.model, s), Status::Ok);
  const TimeSpan span = b.problem->time_span();
  RunControl c;
  c.t_end = span.t_end;
  c.dt = span.dt;
  c.output_every = span.output_every;
  Watch w(b.sm(), tip, centre);
  const RunSummary r = run(*b.model, *integ, s, c, &w);
  ASSERT_EQ(r.status, Status::Ok) << r.reason;
  EXPECT_NEAR(w.t, span.t_end, 1e-9);
  EXPECT_TRUE(w.finite);
  // The wing arcs: the centre leading edge rises above the tip by at least 0.5 m (the lines hold
  // the tips, whose lines start nearly taut, while the pressure lifts the centre: full arc ≈ 1.3 m).
  EXPECT_NEAR(w.arc0, 0.0, 1e-12);
  EXPECT_GT(w.arc, 0.5);
  // The lines take load: most line elements are taut, with tensions of the order of W / 28.
  EXPECT_GT(w.taut, 20);
  EXPECT_GT(w.max_tension, 5.0);
  EXPECT_LT(w.max_tension, 1000.0);
  // The §9 ledger: measured energy error 0.013 of the largest term and no output gaining energy
  // (max_gain 0) at the default Δt = 0.005 s. At Δt = 0.01 s it was 0.45 with gains up to 0.66:
  // while η Δt ≫ 1 (η up to 500 1/s) the mass damping relaxes the light wing's velocity within a
  // step, where the ledger's trapezoidal ½((Cv)_n + (Cv)_n+1)·Δu is a poor quadrature of its work
  // (with Δt the error falls: parafoil.cpp). Bounds: error below 0.05, no output gaining more than
  // 0.05; a run that goes unstable (energy growing with the snaps of the lines) exceeds both.
  EXPECT_LT(w.energy_error, 0.05);
  EXPECT_LT(w.max_gain, 0.05);
}

TEST(Parafoil, ParametersAreCheckedNotClamped) {
  EXPECT_THROW(problems().make("parafoil", {{"mesh_size", "0.01"}}), InputError);
  EXPECT_THROW(problems().make("parafoil", {{"eta", "0"}}), InputError);
  EXPECT_THROW(problems().make("parafoil", {{"lambda", "-1"}}), InputError);
  EXPECT_THROW(problems().make("parafoil", {{"trim_start", "10"}, {"trim_end", "5"}}), InputError);
  EXPECT_THROW(problems().make("parafoil", {{"brake_pull", "2.99"}, {"smoke", "1"}, {"line_length", "1"}}),
               InputError);
  EXPECT_THROW(problems().make("parafoil", {{"payload", "40"}}), InputError);
  const auto p = problems().make("parafoil", {{"smoke", "true"}, {"payload_mass", "35"}});
  const ParamSet d = p->describe();
  EXPECT_EQ(d.at("payload_mass"), "35");
  EXPECT_EQ(d.at("mesh_size"), "0.3");
  EXPECT_EQ(d.at("t_end"), "1");
  EXPECT_TRUE(d.count("design.rigging_angle"));
  EXPECT_EQ(p->probes().size(), 2u);
}

}  // namespace
}  // namespace para
