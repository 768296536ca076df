// Problem 'cross' (docs/problems.md A): the folded initial state, the geometry against the dimensions of
// docs/problems.md, the box-pattern schedules, a smoke run (opening, line loads, energy balance) and
// parameter checking. Expected values come from docs/problems.md and docs/formulation.md; the line topology
// is recovered from the scene's cables, not from the generator.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "para/fe/structural_model.hpp"
#include "para/run.hpp"
#include "problem_registry.hpp"
#include "register.hpp"  // integrators()

namespace para {
namespace {

// docs/problems.md, common material and problem A.
constexpr double kE = 0.207e9, kThickness = 3.048e-5, kDensity = 309.3, kCableArea = 9.29e-6;
constexpr double kSide = 1.2, kCanopyArea = 7.2, kPayloadMass = 10.0;
constexpr double kSuspension = 3.6, kControl = 0.6, kExtension = 0.3;
constexpr double kControlStart = 20.0, kControlRamp = 10.0;

struct Made {
  std::unique_ptr<Problem> problem;
  std::unique_ptr<Model> model;
  const StructuralModel& sm() const { return dynamic_cast<const StructuralModel&>(*model); }
};

Made make(const ParamSet& p = {}) {
  Made m;
  m.problem = problems().make("cross", p);
  m.model = m.problem->make_model();
  return m;
}

int probe_node(const Problem& p, const std::string& name) {
  for (const Probe& q : p.probes())
    if (q.name == name) return q.node;
  ADD_FAILURE() << "no probe " << name;
  return -1;
}

/// Lines and tapes found from the cable graph: tapes join two canopy (membrane) nodes; a line is
/// a chain of cables through nodes joined by exactly two cables.
struct Topology {
  struct Chain {
    int from = -1, to = -1;
    std::vector<int> cables;
    double cut = 0;  ///< Σ L0 at t = 0
  };
  std::set<int> canopy;
  std::vector<int> tapes;
  std::vector<Chain> suspension, control;  ///< canopy corner → confluence; confluence → payload
  int payload = -1;
};

Topology topology(const Scene& s) {
  Topology T;
  for (const auto& m : s.membranes) T.canopy.insert(m.nodes.begin(), m.nodes.end());
  std::map<int, std::vector<int>> at;  // node → line cables
  for (int k = 0; k < static_cast<int>(s.cables.size()); ++k) {
    const auto& c = s.cables[k];
    if (T.canopy.count(c.nodes[0]) && T.canopy.count(c.nodes[1])) {
      T.tapes.push_back(k);
    } else {
      at[c.nodes[0]].push_back(k);
      at[c.nodes[1]].push_back(k);
    }
  }
  auto walk = [&](int start, int cable) {
    Topology::Chain ch;
    ch.from = start;
    int node = start;
    while (true) {
      ch.cables.push_back(cable);
      ch.cut += s.cables[cable].cut_length;
      const auto& c = s.cables[cable];
      node = c.nodes[0] == node ? c.nodes[1] : c.nodes[0];
      const auto& here = at[node];
      if (here.size() != 2 || T.canopy.count(node)) break;
      cable = here[0] == cable ? here[1] : here[0];
    }
    ch.to = node;
    return ch;
  };
  std::set<int> used;
  for (int n : T.canopy)
    if (at.count(n))
      for (int k : at[n]) {
        T.suspension.push_back(walk(n, k));
        used.insert(T.suspension.back().cables.back());
      }
  std::set<int> confluences;
  for (const auto& ch : T.suspension) confluences.insert(ch.to);
  for (int c : confluences)
    for (int k : at[c])
      if (!used.count(k)) T.control.push_back(walk(c, k));
  if (!s.point_masses.empty()) T.payload = s.point_masses[0].node;
  return T;
}

/// z component of the vector area ½ Σ (x₂ − x₀) × (x₃ − x₁) of the quadrilaterals (m²): the
/// projected area that the pressure pushes along +z (docs/formulation.md §3: F = p ∫ g₁ × g₂ dξ).
double projected_area(const Scene& s, const Eigen::Matrix3Xd& x) {
  double a = 0;
  for (const auto& m : s.membranes) {
    if (m.nodes.size() != 4) {
      ADD_FAILURE() << "expected quadrilaterals";
      continue;
    }
    const Vec3 d1 = x.col(m.nodes[2]) - x.col(m.nodes[0]), d2 = x.col(m.nodes[3]) - x.col(m.nodes[1]);
    a += 0.5 * d1.cross(d2).z();
  }
  return a;
}

/// True tension of a cable (docs/formulation.md §4): T = EA ε l/L0, ε = (l² − L0²)/(2 L0²), if l > L0.
double tension(double EA, double l, double L0) {
  return l > L0 ? EA * (l * l - L0 * L0) / (2 * L0 * L0) * l / L0 : 0.0;
}

Eigen::Matrix3Xd initial_positions(const Made& m) {
  const State s = m.problem->initial_state(*m.model);
  Eigen::Matrix3Xd x;
  m.sm().positions(s.t, s.u, x);
  return x;
}

TEST(Cross, FoldedStateIsStrainFree) {
  for (const bool smoke : {false, true}) {
    SCOPED_TRACE(smoke ? "smoke mesh" : "default mesh");
    const Made m = make({{"smoke", smoke ? "true" : "false"}});
    const Scene& s = m.sm().scene();
    const State st = m.problem->initial_state(*m.model);
    EXPECT_LT(m.sm().max_green_strain(st.t, st.u), 1e-3);
    // Stronger: each element is moved rigidly, so every distance between two of its nodes (edges
    // and diagonals) is kept, and each tape keeps its cut length.
    const Eigen::Matrix3Xd x = initial_positions(m);
    double worst = 0;
    for (const auto& e : s.membranes)
      for (std::size_t a = 0; a < e.nodes.size(); ++a)
        for (std::size_t b = a + 1; b < e.nodes.size(); ++b) {
          const double L = (s.nodes[e.nodes[a]] - s.nodes[e.nodes[b]]).norm();
          worst = std::max(worst, std::abs((x.col(e.nodes[a]) - x.col(e.nodes[b])).norm() - L) / L);
        }
    EXPECT_LT(worst, 1e-12);
    const Topology T = topology(s);
    for (int k : T.tapes) {
      const auto& c = s.cables[k];
      EXPECT_NEAR((x.col(c.nodes[1]) - x.col(c.nodes[0])).norm(), c.cut_length, 1e-12);
    }
    // Lines slack: no line element is stretched.
    for (const auto* chains : {&T.suspension, &T.control})
      for (const auto& ch : *chains)
        for (int k : ch.cables) {
          const auto& c = s.cables[k];
          EXPECT_LT((x.col(c.nodes[1]) - x.col(c.nodes[0])).norm(), c.cut_length);
        }
    // At rest.
    EXPECT_EQ(st.v.lpNorm<Eigen::Infinity>(), 0.0);
  }
}

TEST(Cross, ArmsFoldedUnderTheCentreFacingAwayFromIt) {
  const double gap = 0.02;
  const Made m = make({{"fold_gap", "0.02"}});
  const Scene& s = m.sm().scene();
  const Eigen::Matrix3Xd x = initial_positions(m);
  std::set<long> flat_depths;
  for (const auto& e : s.membranes) {
    Vec3 c = Vec3::Zero(), y = Vec3::Zero();
    double zmin = 1, zmax = -1;
    for (int n : e.nodes) {
      c += x.col(n) / 4, y += s.nodes[n] / 4;
      zmin = std::min(zmin, x(2, n)), zmax = std::max(zmax, x(2, n));
    }
    // Every folded layer lies over the centre square (within the fold bulge of radius 2 gaps)
    // and no more than four gaps below it.
    EXPECT_LE(std::max(std::abs(c.x()), std::abs(c.y())), 0.5 * kSide + 2 * gap);
    EXPECT_GE(zmin, -4 * gap - 1e-12);
    EXPECT_LE(zmax, 1e-12);
    const Vec3 n = (x.col(e.nodes[2]) - x.col(e.nodes[0])).cross(x.col(e.nodes[3]) - x.col(e.nodes[1]));
    const bool centre = std::max(std::abs(y.x()), std::abs(y.y())) < 0.5 * kSide;
    if (centre) {
      EXPECT_NEAR(zmax, 0.0, 1e-12);  // the centre square stays in place
      EXPECT_GT(n.z(), 0.0);          // its normal (the pressure direction) is +z
    } else if (zmax - zmin < 1e-12) {
      // A flat folded arm element: under the centre, its normal (turned 180°) points down,
      // away from the centre square, so the pressure swings the arm open instead of through it.
      EXPECT_LT(c.z(), -0.5 * gap);
      EXPECT_LT(n.z(), 0.0);
      EXPECT_NEAR(n.normalized().z(), -1.0, 1e-12);
      flat_depths.insert(std::lround(-c.z() / gap));
    }
  }
  EXPECT_EQ(flat_depths, (std::set<long>{1, 2, 3, 4}));  // four distinct layers, a gap apart
}

TEST(Cross, GeometryMatchesTheDimensions) {
  const Made m = make();
  const Scene& s = m.sm().scene();
  const Topology T = topology(s);

  // Canopy: the cut pattern is a flat cross of five 1.2 m squares.
  double area = 0;
  std::map<std::pair<int, int>, int> edges;  // undirected edge → number of elements using it
  for (const auto& e : s.membranes) {
    ASSERT_EQ(e.nodes.size(), 4u);
    const Vec3 d1 = s.nodes[e.nodes[2]] - s.nodes[e.nodes[0]], d2 = s.nodes[e.nodes[3]] - s.nodes[e.nodes[1]];
    area += 0.5 * d1.cross(d2).z();  // > 0 for each counter-clockwise element
    EXPECT_GT(d1.cross(d2).z(), 0.0);
    for (int a = 0; a < 4; ++a) {
      const int p = e.nodes[a], q = e.nodes[(a + 1) % 4];
      ++edges[{std::min(p, q), std::max(p, q)}];
    }
  }
  EXPECT_NEAR(area, kCanopyArea, 1e-12);
  for (int n : T.canopy) {
    const Vec3& y = s.nodes[n];
    EXPECT_EQ(y.z(), 0.0);
    const double ax = std::abs(y.x()), ay = std::abs(y.y()), a = 0.5 * kSide + 1e-12, b = 1.5 * kSide + 1e-12;
    EXPECT_TRUE((ax <= a && ay <= b) || (ax <= b && ay <= a)) << "node " << n << " outside the cross";
  }
  // Edge tapes exactly on the free edges (edges of one element): 12 edges of 1.2 m.
  std::set<std::pair<int, int>> free_edges, taped;
  for (const auto& [e, count] : edges)
    if (count == 1) free_edges.insert(e);
  double tape_length = 0;
  for (int k : T.tapes) {
    const auto& c = s.cables[k];
    taped.insert({std::min(c.nodes[0], c.nodes[1]), std::max(c.nodes[0], c.nodes[1])});
    tape_length += c.cut_length;
  }
  EXPECT_EQ(taped, free_edges);
  EXPECT_NEAR(tape_length, 12 * kSide, 1e-12);

  // Lines: 8 suspension lines of 3.6 m, one from each outer corner of each arm, meeting in pairs
  // (two corners of the same arm) at 4 confluences; 4 control lines of 0.6 m to the payload.
  ASSERT_EQ(T.suspension.size(), 8u);
  ASSERT_EQ(T.control.size(), 4u);
  std::set<std::pair<long, long>> corners;
  std::map<int, std::vector<Vec3>> at_confluence;
  for (const auto& ch : T.suspension) {
    EXPECT_NEAR(ch.cut, kSuspension, 1e-12);
    EXPECT_GE(ch.cables.size(), 2u);  // split so that it can sag
    const Vec3& y = s.nodes[ch.from];
    corners.insert({std::lround(y.x() / 0.6), std::lround(y.y() / 0.6)});
    EXPECT_NEAR(std::max(std::abs(y.x()), std::abs(y.y())), 1.5 * kSide, 1e-12);
    EXPECT_NEAR(std::min(std::abs(y.x()), std::abs(y.y())), 0.5 * kSide, 1e-12);
    at_confluence[ch.to].push_back(y);
  }
  EXPECT_EQ(corners.size(), 8u);
  ASSERT_EQ(at_confluence.size(), 4u);
  for (const auto& [node, ys] : at_confluence) {
    ASSERT_EQ(ys.size(), 2u);
    // Both corners on one outer edge: the same coordinate of magnitude 1.8 m.
    const bool along_x = std::abs(ys[0].x()) > kSide;
    EXPECT_EQ(along_x, std::abs(ys[1].x()) > kSide);
    EXPECT_NEAR(along_x ? ys[0].x() - ys[1].x() : ys[0].y() - ys[1].y(), 0.0, 1e-12);
  }
  for (const auto& ch : T.control) {
    EXPECT_NEAR(ch.cut, kControl, 1e-12);
    EXPECT_TRUE(at_confluence.count(ch.from));
    EXPECT_EQ(ch.to, T.payload);
  }

  // Payload, node A, masses, material, loads.
  EXPECT_EQ(probe_node(*m.problem, "payload"), T.payload);
  ASSERT_EQ(s.point_masses.size(), 1u);
  EXPECT_EQ(s.point_masses[0].mass, kPayloadMass);
  EXPECT_GT(s.point_masses[0].drag_area, 0.0);
  const int A = probe_node(*m.problem, "node_A");
  EXPECT_TRUE(T.canopy.count(A));
  EXPECT_LT(s.nodes[A].norm(), 1e-12);                   // the apex: centre of the centre square
  EXPECT_LT(initial_positions(m).col(A).norm(), 1e-12);  // and it stays there when folded
  const double cable_length = 12 * kSide + 8 * kSuspension + 4 * kControl;
  const double mass =
      kPayloadMass + kDensity * kThickness * kCanopyArea + kDensity * kCableArea * cable_length;
  EXPECT_NEAR(m.sm().total_mass(), mass, 1e-12 * mass);
  for (const auto& c : s.cable_properties) EXPECT_NEAR(c.axial_stiffness, kE * kCableArea, 1e-9);
  EXPECT_EQ(s.gravity, Vec3(0, 0, -9.81));
  EXPECT_EQ(s.air.density, 1.222);
  ASSERT_EQ(s.pressure_groups.size(), 1u);
  EXPECT_EQ(s.pressure_groups[0].membranes.size(), s.membranes.size());
  EXPECT_TRUE(s.pressure_groups[0].factor.is_constant());
  // Element size: the default 0.1 m gives 12 cells along each side of the centre square.
  int centre_cells = 0;
  for (const auto& e : s.membranes) {
    bool inside = true;
    for (int n : e.nodes)
      inside = inside && std::max(std::abs(s.nodes[n].x()), std::abs(s.nodes[n].y())) <= 0.5 * kSide + 1e-12;
    centre_cells += inside;
  }
  EXPECT_EQ(centre_cells, 144);
}

TEST(Cross, BoxPatternLengthensEachControlLineOnceInTurn) {
  const Made m = make();
  const Scene& s = m.sm().scene();
  const Topology T = topology(s);
  ASSERT_EQ(T.control.size(), 4u);
  // Arm direction of each control line: from the centre towards its suspension lines' corners.
  std::vector<Vec3> axis;
  for (const auto& ctl : T.control) {
    Vec3 a = Vec3::Zero();
    for (const auto& ch : T.suspension)
      if (ch.to == ctl.from) a += s.nodes[ch.from];
    axis.push_back(a.normalized());
  }
  Vec L0;
  auto length = [&](int line, double t) {
    m.sm().cut_lengths(t, L0);
    double l = 0;
    for (int k : T.control[line].cables) l += L0[k];
    return l;
  };
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(length(i, 0.0), kControl, 1e-12);
    EXPECT_NEAR(length(i, kControlStart), kControl, 1e-12);
    EXPECT_NEAR(length(i, 200.0), kControl, 1e-12);
  }
  std::vector<int> order;
  for (int op = 0; op < 4; ++op) {
    const double t0 = kControlStart + 2 * kControlRamp * op;
    int active = -1;
    for (int i = 0; i < 4; ++i) {
      if (std::abs(length(i, t0 + kControlRamp) - kControl) > 1e-12) {
        EXPECT_EQ(active, -1) << "two control lines lengthened at once in operation " << op;
        active = i;
      }
    }
    ASSERT_GE(active, 0) << "operation " << op;
    order.push_back(active);
    // Lengthened linearly by 0.3 m over 10 s, then retracted over 10 s.
    EXPECT_NEAR(length(active, t0 + 0.5 * kControlRamp), kControl + 0.5 * kExtension, 1e-12);
    EXPECT_NEAR(length(active, t0 + kControlRamp), kControl + kExtension, 1e-12);
    EXPECT_NEAR(length(active, t0 + 1.5 * kControlRamp), kControl + 0.5 * kExtension, 1e-12);
    EXPECT_NEAR(length(active, t0 + 2 * kControlRamp), kControl, 1e-12);
  }
  EXPECT_EQ(std::set<int>(order.begin(), order.end()).size(), 4u);  // each arm once
  // Consecutive operations on neighbouring (perpendicular) arms: the track turns a corner each time.
  for (int op = 1; op < 4; ++op) EXPECT_NEAR(axis[order[op]].dot(axis[order[op - 1]]), 0.0, 1e-9);

  const TimeSpan span = m.problem->time_span();
  EXPECT_EQ(span.t_end, kControlStart + 8 * kControlRamp);  // 100 s
  EXPECT_GT(span.dt, 0.0);
  EXPECT_GT(span.output_every, 0.0);
  ASSERT_FALSE(span.snapshot_times.empty());
  EXPECT_EQ(span.snapshot_times.front(), 0.0);
  int in_first_operation = 0, opening = 0;
  for (double t : span.snapshot_times) {
    in_first_operation += t > kControlStart && t <= kControlStart + 2 * kControlRamp;
    opening += t > 0 && t < kControlStart;
  }
  EXPECT_GE(in_first_operation, 1);  // Fig. 5
  EXPECT_GE(opening, 3);             // Fig. 2
}

/// Records, at every output, what the smoke test checks.
class SmokeObserver final : public RunObserver {
 public:
  SmokeObserver(const StructuralModel& m, const Topology& T) : m_(m), T_(T) {}
  void output(const State& s, const StepResult&, const StepStats&, const EnergyLedger& e) override {
    finite = finite && s.u.allFinite() && s.v.allFinite();
    Eigen::Matrix3Xd x;
    m_.positions(s.t, s.u, x);
    area.push_back(projected_area(m_.scene(), x));
    t.push_back(s.t);
    // Tension of the payload end of each control line, and its vertical part at the payload.
    Vec L0;
    m_.cut_lengths(s.t, L0);
    control_tension.clear();
    vertical_pull = 0;
    for (const auto& ch : T_.control) {
      const auto& c = m_.scene().cables[ch.cables.back()];
      const double EA = m_.scene().cable_properties[c.property].axial_stiffness;
      const int other = c.nodes[0] == T_.payload ? c.nodes[1] : c.nodes[0];
      const Vec3 d = x.col(other) - x.col(T_.payload);  // from the payload along the line
      const double T = tension(EA, d.norm(), L0[ch.cables.back()]);
      control_tension.push_back(T);
      vertical_pull += T * d.z() / d.norm();
    }
    balance = e.balance();
    error = e.energy_error();
    scale = std::max({e.kinetic(), e.strain(), std::abs(e.w_ext()), std::abs(e.w_drag()), e.w_damp()});
  }
  bool finite = true;
  std::vector<double> t, area, control_tension;
  double vertical_pull = 0, balance = 0, error = 0, scale = 0;

 private:
  const StructuralModel& m_;
  const Topology& T_;
};

TEST(Cross, SmokeRunOpensLoadsTheLinesAndBalancesEnergy) {
  const Made m = make({{"smoke", "true"}});
  const Topology T = topology(m.sm().scene());
  const IntegratorChoice choice = m.problem->default_integrator();
  auto integ = integrators().make(choice.name, choice.params);
  State s = m.problem->initial_state(*m.model);
  ASSERT_EQ(integ->init(*m.model, s), Status::Ok);
  const TimeSpan span = m.problem->time_span();
  EXPECT_LE(span.t_end, 5.0);  // short
  RunControl c;
  c.t_end = span.t_end;
  c.dt = span.dt;
  c.output_every = span.output_every;
  SmokeObserver obs(m.sm(), T);
  const RunSummary r = run(*m.model, *integ, s, c, &obs);
  ASSERT_EQ(r.status, Status::Ok) << r.reason;
  EXPECT_DOUBLE_EQ(r.t_final, span.t_end);
  EXPECT_TRUE(obs.finite);
  ASSERT_GE(obs.area.size(), 2u);

  // Folded, the four arm layers face down and outweigh the centre: the projected area is
  // negative. Open, the canopy projects more than 40 % of its 7.2 m² cut area along +z.
  EXPECT_LT(obs.area.front(), 0.0);
  EXPECT_GT(obs.area.back(), 0.4 * kCanopyArea);

  // The lines take load: every control line is taut, and together they pull the payload up by
  // at least half the canopy's pressure force p A_z (the rest is the light canopy's damping).
  const double p = std::stod(m.problem->describe().at("pressure"));
  for (double Tk : obs.control_tension) EXPECT_GT(Tk, 0.0);
  EXPECT_GT(obs.vertical_pull, 0.5 * p * obs.area.back());

  // Energy (docs/formulation.md §9): the integrator may dissipate (generalized-α, ρ∞ = 0, damps the
  // mesh-scale modes of the opening) but not create energy, and it dissipates less than 2 % of
  // the largest energy term.
  EXPECT_LE(obs.balance, 1e-9 * obs.scale);
  EXPECT_LT(obs.error, 0.02);
}

TEST(Cross, ParametersAreCheckedNotClamped) {
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, std::string>>{{"mesh_size", "0"},
                                                        {"mesh_size", "0.7"},
                                                        {"eta", "-1"},
                                                        {"lambda", "2"},
                                                        {"pressure", "0"},
                                                        {"payload_mass", "0"},
                                                        {"line_segments", "0"},
                                                        {"control_extension", "-0.1"},
                                                        {"control_duration", "0"},
                                                        {"fold_gap", "0"},
                                                        {"fold_gap", "0.2"},
                                                        {"suspension_line_length", "0.5"},  // cannot reach
                                                        {"smoke", "maybe"},
                                                        {"no_such_parameter", "1"}})
    EXPECT_THROW(problems().make("cross", {{key, value}}), InputError) << key << " = " << value;
  const auto p = problems().make("cross", {{"pressure", "30"}, {"eta", "5"}});
  EXPECT_EQ(p->describe().at("pressure"), "30");
  EXPECT_EQ(p->describe().at("eta"), "5");
  EXPECT_EQ(p->describe().at("problem"), "cross");
  for (const char* key : {"mesh_size", "smoke", "eta", "lambda", "payload_mass", "control_extension"})
    EXPECT_TRUE(p->describe().count(key)) << key;
  // The smoke variant is coarse unless a mesh size is given with it.
  EXPECT_EQ(problems().make("cross", {{"smoke", "true"}})->describe().at("mesh_size"), "0.3");
  EXPECT_EQ(problems().make("cross", {{"smoke", "true"}, {"mesh_size", "0.2"}})->describe().at("mesh_size"),
            "0.2");
  // The default integrator exists with its parameters.
  const IntegratorChoice choice = p->default_integrator();
  EXPECT_FALSE(choice.why.empty());
  EXPECT_NO_THROW(integrators().make(choice.name, choice.params));
}

}  // namespace
}  // namespace para
